//! `fivebar optimize`: the co-design search (Stage 2), cases Nominal, A, B, C.

use std::path::{Path, PathBuf};

use super::common;
use crate::actuators::{Selection, Variant};
use crate::codesign::setup::DiscreteChoice;
use crate::codesign::space::{BoundsKind, Case};
use crate::optimize::checkpoint::Optimize;
use crate::optimize::config::{OptimizeConfig, RestartChoice};
use crate::optimize::run::{self, RunOptions};

/// A named starting configuration; the other flags change it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Preset {
    /// The published set-up: one CMA-ES run of 1000 generations, the published code's bounds
    /// (g 4–35, l0 0–10) and rounding of the discrete coordinates.
    Reference,
}

/// Run the co-design optimisation (default: Case C).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Start from a named configuration (see the README); the other flags change it.
    #[arg(long, value_enum)]
    pub preset: Option<Preset>,
    /// Which variables are optimised: nominal (controller and z0), A (legs), B (actuators),
    /// C (everything).
    #[arg(long, value_enum, ignore_case = true)]
    pub case: Option<Case>,
    /// Bounds of g and l0: paper (g 4–25, l0 0.2–7) or reference (the published code's: g 4–35,
    /// l0 0–10).
    #[arg(long, value_enum)]
    pub bounds: Option<BoundsKind>,
    /// Weight λ1 of distance in the cost (λ2 = 1 − λ1) [default: 0.55]. The published Nominal
    /// and A runs behave as if λ1 ≈ 0.99 (see the README).
    #[arg(long, allow_negative_numbers = true)]
    pub lambda_distance: Option<f64>,
    /// Random seed (default 5, as the reference).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Population size λ (default 8).
    #[arg(long)]
    pub popsize: Option<usize>,
    /// Initial step size in normalised units (default 0.1).
    #[arg(long, allow_negative_numbers = true)]
    pub sigma0: Option<f64>,
    /// Generation limit (default 1000).
    #[arg(long)]
    pub max_generations: Option<u64>,
    /// Evaluation limit, checked after each generation, so the last generation is completed
    /// (default: none).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub max_evals: Option<u64>,
    /// Motor and gear-ratio coordinates: margin (CMA-ES with margin, default) or round (plain
    /// rounding at decode time, as the reference).
    #[arg(long, value_enum)]
    pub discrete: Option<DiscreteChoice>,
    /// Restart strategy (default none, as the reference).
    #[arg(long, value_enum)]
    pub restarts: Option<RestartChoice>,
    /// Maximum number of restarts for ipop/bipop (default 9).
    #[arg(long)]
    pub max_restarts: Option<u32>,
    /// Stage-1 selection rule of the actuator table (default reference; min-cost with
    /// --variant paper).
    #[arg(long, value_enum)]
    pub selection: Option<Selection>,
    /// Stage-1 model variant (default reference).
    #[arg(long, value_enum)]
    pub variant: Option<Variant>,
    /// strict (default): a jump the physics audit finds non-physical is infeasible; reference:
    /// the published pipeline exactly (nothing rejected).
    #[arg(long, value_enum)]
    pub physics: Option<crate::sim::audit::Physics>,
    /// Robust co-design: each candidate's cost is a statistic of its cost over N perturbed models
    /// (the uncertainties of `fivebar robustness`, common to a generation's candidates).
    #[arg(long, value_name = "N")]
    pub robust: Option<usize>,
    /// The statistic of the perturbed costs: mean, or p10 (the cost of the worst 10 %).
    #[arg(long, value_enum)]
    pub robust_stat: Option<crate::codesign::sample::RobustStat>,
    /// Evaluation threads (default: one per core). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output directory (default results/<case>-<seed>, with a suffix if that holds a run).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Continue the interrupted run in DIR (its configuration is read from DIR/config.toml).
    #[arg(long, value_name = "DIR", conflicts_with = "out")]
    pub resume: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

impl Args {
    fn any_config_flag(&self) -> Option<&'static str> {
        [
            (self.preset.is_some(), "--preset"),
            (self.case.is_some(), "--case"),
            (self.bounds.is_some(), "--bounds"),
            (self.lambda_distance.is_some(), "--lambda-distance"),
            (self.seed.is_some(), "--seed"),
            (self.popsize.is_some(), "--popsize"),
            (self.sigma0.is_some(), "--sigma0"),
            (self.max_generations.is_some(), "--max-generations"),
            (self.max_evals.is_some(), "--max-evals"),
            (self.discrete.is_some(), "--discrete"),
            (self.restarts.is_some(), "--restarts"),
            (self.max_restarts.is_some(), "--max-restarts"),
            (self.selection.is_some(), "--selection"),
            (self.variant.is_some(), "--variant"),
            (self.physics.is_some(), "--physics"),
            (self.robust.is_some(), "--robust"),
            (self.robust_stat.is_some(), "--robust-stat"),
        ]
        .into_iter()
        .find(|(set, _)| *set)
        .map(|(_, name)| name)
    }

    fn config(&self) -> OptimizeConfig {
        let case = self.case.unwrap_or(Case::C);
        let mut c = match self.preset {
            None => OptimizeConfig::defaults(case),
            Some(Preset::Reference) => OptimizeConfig::reference(case),
        };
        c.bounds = self.bounds.unwrap_or(c.bounds);
        c.lambda_distance = self.lambda_distance.unwrap_or(c.lambda_distance);
        c.seed = self.seed.unwrap_or(c.seed);
        c.popsize = self.popsize.unwrap_or(c.popsize);
        c.sigma0 = self.sigma0.unwrap_or(c.sigma0);
        c.max_generations = self.max_generations.unwrap_or(c.max_generations);
        c.max_evaluations = self.max_evals.unwrap_or(c.max_evaluations);
        c.discrete = self.discrete.unwrap_or(c.discrete);
        c.restarts = self.restarts.unwrap_or(c.restarts);
        c.max_restarts = self.max_restarts.unwrap_or(c.max_restarts);
        c.variant = self.variant.unwrap_or(c.variant);
        c.physics = self.physics.unwrap_or(c.physics);
        c.robust_samples = self.robust.unwrap_or(c.robust_samples);
        c.robust_stat = self.robust_stat.unwrap_or(c.robust_stat);
        // As in `fivebar actuators`: the paper variant selects by minimum cost unless told otherwise.
        c.selection = self.selection.unwrap_or(match c.variant {
            Variant::Paper => Selection::MinCost,
            Variant::Reference => c.selection,
        });
        c
    }
}

/// The message of the first Ctrl-C of a run command (`optimize`, `front`).
pub const INTERRUPT_MESSAGE: &str =
    "fivebar: interrupted, stopping after this generation (resume with --resume)";

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    crate::parallel::check_threads(args.threads).map_err(common::flag_error)?;
    let new_cfg = || -> anyhow::Result<OptimizeConfig> {
        let cfg = args.config();
        cfg.validate().map_err(common::flag_error)?;
        Ok(cfg)
    };
    // The lock is held until the run has written its outputs.
    let opened = common::open_run_dir::<Optimize>(
        args.resume.as_deref(),
        args.out.as_deref(),
        args.any_config_flag(),
        || {
            let cfg = new_cfg()?;
            Ok(format!("{}-{}", cfg.case, cfg.seed))
        },
    )?;
    let (cfg, dir, checkpoint, _lock) = match opened {
        common::RunDir::Resume {
            dir,
            config,
            checkpoint,
            lock,
        } => (config, dir, Some(checkpoint), lock),
        common::RunDir::New { dir, lock } => (new_cfg()?, dir, None, lock),
    };
    let table = common::actuator_table(cfg.selection, cfg.variant)?;
    let opts = RunOptions {
        threads: args.threads,
        quiet: args.quiet,
        stop: crate::run::interrupt::stop_flag(INTERRUPT_MESSAGE),
        table,
    };
    if !args.quiet {
        eprintln!(
            "fivebar optimize: case {} ({}), seed {}, λ = {}, σ0 = {}, at most {} generations, discrete: {:?}, restarts: {:?} → {}",
            cfg.case,
            cfg.case.description(),
            cfg.seed,
            cfg.popsize,
            cfg.sigma0,
            cfg.max_generations,
            cfg.discrete,
            cfg.restarts,
            dir.display()
        );
    }
    let outcome = match checkpoint {
        Some(cp) => run::resume(&cfg, cp, &dir, &opts)?,
        None => run::start(&cfg, &dir, &opts)?,
    };
    print_outcome(&outcome, &dir);
    if outcome.termination == crate::cmaes::Termination::Interrupted {
        return Err(anyhow::Error::new(crate::error::Interrupted(format!(
            "interrupted after {} generations; the outputs so far are in {}; continue with \
             --resume {}",
            outcome.generations,
            dir.display(),
            dir.display()
        ))));
    }
    if outcome.best.is_none() {
        anyhow::bail!(
            "no feasible candidate in {} evaluations (see {})",
            outcome.evaluations,
            dir.join(crate::run::files::SAMPLES).display()
        );
    }
    Ok(())
}

fn print_outcome(o: &crate::optimize::outcome::Outcome, dir: &Path) {
    println!(
        "stopped: {} after {} generations, {} evaluations, {:.1} s ({:.0} evaluations/s)",
        o.termination,
        o.generations,
        o.evaluations,
        o.wall_s,
        o.evaluations as f64 / o.total_s.max(1e-9)
    );
    if !o.passed_over.is_empty() {
        println!(
            "{} lower-cost design(s) passed over: their re-simulation at a quarter of the time step disagrees (see summary.md)",
            o.passed_over.len()
        );
    }
    if let Some(b) = &o.best {
        let e = &b.sample.eval;
        let d = &b.sample.design;
        println!(
            "best (generation {}, candidate {}): distance {:+.4} m, energy {:.3} J, height {:.3} m, cost {:.5}",
            b.generation, b.index, e.jump.distance_m, e.jump.energy_j, e.jump.height_m, e.cost
        );
        println!("  {d}");
    }
    println!("results in {}", dir.display());
}
