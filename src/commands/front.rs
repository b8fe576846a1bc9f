//! `fivebar front`: the distance–energy front of a case ([`crate::front`]).

use std::path::PathBuf;

use super::common;
use crate::actuators::{Selection, Variant};
use crate::codesign::setup::DiscreteChoice;
use crate::codesign::space::{BoundsKind, Case};
use crate::front::checkpoint::Front;
use crate::front::config::{Algorithm, FrontConfig};
use crate::front::run::{self, RunOptions};

/// Search the whole distance–energy front (default: Case C, MO-CMA-ES, 8000 evaluations).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Which variables are searched: nominal, A, B, C.
    #[arg(long, value_enum, ignore_case = true)]
    pub case: Option<Case>,
    /// Bounds of g and l0: paper (default) or reference.
    #[arg(long, value_enum)]
    pub bounds: Option<BoundsKind>,
    /// λ1 of the cost column of front.csv [default: 0.55] (the search has no weights).
    #[arg(long, allow_negative_numbers = true)]
    pub lambda_distance: Option<f64>,
    /// Random seed (default 5).
    #[arg(long)]
    pub seed: Option<u64>,
    /// mo-cma-es (default) or nsga2.
    #[arg(long, value_enum)]
    pub algorithm: Option<Algorithm>,
    /// μ = λ of the MO-CMA-ES (default 20), or NSGA-II's population (even).
    #[arg(long)]
    pub popsize: Option<usize>,
    /// Initial step size of the MO-CMA-ES as a fraction of the box (default 0.1).
    #[arg(long, allow_negative_numbers = true)]
    pub sigma0: Option<f64>,
    /// Evaluation budget (default 8000): generations run while the next one fits.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub max_evals: Option<u64>,
    /// The largest energy searched [J] (default 60, the hypervolume's reference energy): a jump
    /// that takes more is outside the front's region; `inf` searches every energy.
    #[arg(long, value_name = "J")]
    pub max_energy: Option<f64>,
    /// Motor and gear-ratio coordinates: margin (discrete levels, default) or round.
    #[arg(long, value_enum)]
    pub discrete: Option<DiscreteChoice>,
    /// Stage-1 selection rule of the actuator table (default reference).
    #[arg(long, value_enum)]
    pub selection: Option<Selection>,
    /// Stage-1 model variant (default reference).
    #[arg(long, value_enum)]
    pub variant: Option<Variant>,
    /// strict (default): non-physical jumps are infeasible; reference: nothing rejected.
    #[arg(long, value_enum)]
    pub physics: Option<crate::sim::audit::Physics>,
    /// Robust front: each candidate is evaluated on N perturbed models (the uncertainties of
    /// `fivebar robustness`, common to a generation) and searched by the P10 of |X| and the P50
    /// of the energy over them.
    #[arg(long, value_name = "N")]
    pub robust: Option<usize>,
    /// Evaluation threads (default: one per core). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output directory (default results/front-<case>-<seed>, with a suffix if that holds a run).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Continue the interrupted front run in DIR.
    #[arg(long, value_name = "DIR", conflicts_with = "out")]
    pub resume: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

impl Args {
    fn any_config_flag(&self) -> Option<&'static str> {
        [
            (self.case.is_some(), "--case"),
            (self.bounds.is_some(), "--bounds"),
            (self.lambda_distance.is_some(), "--lambda-distance"),
            (self.seed.is_some(), "--seed"),
            (self.algorithm.is_some(), "--algorithm"),
            (self.popsize.is_some(), "--popsize"),
            (self.sigma0.is_some(), "--sigma0"),
            (self.max_evals.is_some(), "--max-evals"),
            (self.max_energy.is_some(), "--max-energy"),
            (self.discrete.is_some(), "--discrete"),
            (self.selection.is_some(), "--selection"),
            (self.variant.is_some(), "--variant"),
            (self.physics.is_some(), "--physics"),
            (self.robust.is_some(), "--robust"),
        ]
        .into_iter()
        .find(|(set, _)| *set)
        .map(|(_, name)| name)
    }

    fn config(&self) -> FrontConfig {
        let mut c = FrontConfig::defaults(self.case.unwrap_or(Case::C));
        c.bounds = self.bounds.unwrap_or(c.bounds);
        c.lambda_distance = self.lambda_distance.unwrap_or(c.lambda_distance);
        c.seed = self.seed.unwrap_or(c.seed);
        c.algorithm = self.algorithm.unwrap_or(c.algorithm);
        if c.algorithm == Algorithm::Nsga2 {
            // pymoo's default population.
            c.popsize = 100;
        }
        c.popsize = self.popsize.unwrap_or(c.popsize);
        c.sigma0 = self.sigma0.unwrap_or(c.sigma0);
        c.max_evaluations = self.max_evals.unwrap_or(c.max_evaluations);
        c.max_energy_j = self.max_energy.unwrap_or(c.max_energy_j);
        c.discrete = self.discrete.unwrap_or(c.discrete);
        c.variant = self.variant.unwrap_or(c.variant);
        c.physics = self.physics.unwrap_or(c.physics);
        c.robust_samples = self.robust.unwrap_or(c.robust_samples);
        c.selection = self.selection.unwrap_or(match c.variant {
            Variant::Paper => Selection::MinCost,
            Variant::Reference => c.selection,
        });
        c
    }
}

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    crate::parallel::check_threads(args.threads).map_err(common::flag_error)?;
    let new_cfg = || -> anyhow::Result<FrontConfig> {
        let cfg = args.config();
        cfg.validate().map_err(common::flag_error)?;
        Ok(cfg)
    };
    let opened = common::open_run_dir::<Front>(
        args.resume.as_deref(),
        args.out.as_deref(),
        args.any_config_flag(),
        || {
            let cfg = new_cfg()?;
            Ok(format!("front-{}-{}", cfg.case, cfg.seed))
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
        stop: crate::run::interrupt::stop_flag(super::optimize::INTERRUPT_MESSAGE),
        table,
    };
    if !args.quiet {
        eprintln!(
            "fivebar front: case {} ({}), seed {}, {:?} with population {}, at most {} evaluations → {}",
            cfg.case,
            cfg.case.description(),
            cfg.seed,
            cfg.algorithm,
            cfg.popsize,
            cfg.max_evaluations,
            dir.display()
        );
    }
    let o = match checkpoint {
        Some(cp) => run::resume(&cfg, cp, &dir, &opts)?,
        None => run::start(&cfg, &dir, &opts)?,
    };
    println!(
        "{} after {} generations, {} evaluations, {:.1} s ({:.0} evaluations/s)",
        if o.interrupted {
            "interrupted"
        } else {
            "finished"
        },
        o.generations,
        o.evaluations,
        o.wall_s,
        o.evaluations as f64 / o.total_s.max(1e-9)
    );
    println!(
        "front: {} designs, hypervolume {:.2} m·J against (0 m, 60 J){}",
        o.front_size,
        o.hypervolume,
        if o.dropped > 0 {
            format!(
                "; {} archive designs left out (their quarter-step re-simulation disagrees)",
                o.dropped
            )
        } else {
            String::new()
        }
    );
    println!("results in {}", dir.display());
    if o.interrupted {
        return Err(anyhow::Error::new(crate::error::Interrupted(format!(
            "interrupted after {} generations; the outputs so far are in {}; continue with \
             --resume {}",
            o.generations,
            dir.display(),
            dir.display()
        ))));
    }
    Ok(())
}
