//! `fivebar optimize`: the co-design search (Stage 2), cases Nominal, A, B, C.

use super::common;
use fivebar::actuators::{Selection, Variant};
use fivebar::codesign::sample::RobustStat;
use fivebar::codesign::setup::{value_name as kebab, DiscreteChoice};
use fivebar::codesign::variables::{BoundsKind, Case};
use fivebar::optimize::checkpoint::Optimize;
use fivebar::optimize::config::{OptimizeConfig, RestartChoice, ScanChoice, ScheduleChoice};
use fivebar::run::Reproduce;
use fivebar::sim::audit::Physics;
use fivebar::sim::cost::Energy;

/// A named starting configuration; the other flags change it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Preset {
    /// The published set-up: one CMA-ES run of 1000 generations, the published code's bounds
    /// (g 4–35, l0 0–10) and rounding of the discrete coordinates.
    Reference,
}

/// Run the co-design optimisation (default: Case C). The defaults shown are the configuration's
/// own ([`OptimizeConfig::defaults`]), as `config.toml` and docs/reference.md give them.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Start from a named configuration; the other flags change it.
    #[arg(long, value_enum)]
    pub preset: Option<Preset>,
    #[arg(long, value_enum, ignore_case = true, help = help("case"))]
    pub case: Option<Case>,
    #[arg(long, value_enum, help = help("bounds"))]
    pub bounds: Option<BoundsKind>,
    #[arg(long, allow_negative_numbers = true, help = help("lambda_distance"))]
    pub lambda_distance: Option<f64>,
    #[arg(long, help = help("seed"))]
    pub seed: Option<u64>,
    #[arg(long, help = help("popsize"))]
    pub popsize: Option<usize>,
    #[arg(long, allow_negative_numbers = true, help = help("sigma0"))]
    pub sigma0: Option<f64>,
    #[arg(long, help = help("max_generations"))]
    pub max_generations: Option<u64>,
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..), help = help("max_evaluations"))]
    pub max_evals: Option<u64>,
    #[arg(long, value_enum, help = help("discrete"))]
    pub discrete: Option<DiscreteChoice>,
    #[arg(long, value_enum, help = help("restarts"))]
    pub restarts: Option<RestartChoice>,
    #[arg(long, help = help("max_restarts"))]
    pub max_restarts: Option<u32>,
    #[arg(long, value_enum, help = help("selection"))]
    pub selection: Option<Selection>,
    #[arg(long, value_enum, help = help("variant"))]
    pub variant: Option<Variant>,
    #[arg(long, value_enum, help = help("physics"))]
    pub physics: Option<Physics>,
    #[arg(long, value_name = "N", help = help("robust_samples"))]
    pub robust: Option<usize>,
    #[arg(long, value_enum, help = help("robust_stat"))]
    pub robust_stat: Option<RobustStat>,
    #[arg(long, value_enum, help = help("energy"))]
    pub energy: Option<Energy>,
    #[arg(long, value_name = "BOOL", action = clap::ArgAction::Set, help = help("confirm_timestep"))]
    pub confirm_timestep: Option<bool>,
    #[arg(long, value_name = "M", help = help("rise_margin_m"))]
    pub rise_margin: Option<f64>,
    #[arg(long, help = help("explore_share"))]
    pub explore_share: Option<f64>,
    #[arg(long, help = help("explore_tol"))]
    pub explore_tol: Option<f64>,
    #[arg(long, value_name = "BOOL", action = clap::ArgAction::Set, help = help("explore_random"))]
    pub explore_random: Option<bool>,
    #[arg(long, help = help("refine_starts"))]
    pub refine_starts: Option<usize>,
    #[arg(long, help = help("refine_sigma"))]
    pub refine_sigma: Option<f64>,
    #[arg(long, help = help("refine_tol"))]
    pub refine_tol: Option<f64>,
    #[arg(long, help = help("refine_evals"))]
    pub refine_evals: Option<u64>,
    #[arg(long, help = help("front_share"))]
    pub front_share: Option<f64>,
    #[arg(long, help = help("front_starts"))]
    pub front_starts: Option<usize>,
    #[arg(long, value_enum, help = help("schedule"))]
    pub schedule: Option<ScheduleChoice>,
    #[arg(long, value_enum, help = help("scan"))]
    pub scan: Option<ScanChoice>,
    #[arg(long, help = help("ladder_evals"))]
    pub ladder_evals: Option<u64>,
    #[arg(long, help = help("draws"))]
    pub draws: Option<usize>,
    #[arg(long, help = help("draw_evals"))]
    pub draw_evals: Option<u64>,
    #[command(flatten)]
    pub run: common::RunFlags,
}

/// The help text of a configuration key, its other keys named as flags.
fn help(key: &str) -> String {
    common::key_help(&fivebar::optimize::config::help(key))
}

impl Args {
    /// The configuration the flags give, and the first configuration flag given (a resumed run
    /// refuses any: its configuration is its own).
    fn config(&self) -> (OptimizeConfig, Option<String>) {
        let case = self.case.unwrap_or(Case::C);
        let mut c = match self.preset {
            None => OptimizeConfig::defaults(case),
            Some(Preset::Reference) => OptimizeConfig::reference(case),
        };
        let mut first = self.preset.map(|_| "preset").or(self.case.map(|_| "case"));
        common::apply_flags!(self, c, first;
            bounds => bounds, lambda_distance => lambda_distance, seed => seed,
            popsize => popsize, sigma0 => sigma0, max_generations => max_generations,
            max_evals => max_evaluations, discrete => discrete, restarts => restarts,
            max_restarts => max_restarts, selection => selection, variant => variant,
            physics => physics, robust => robust_samples, robust_stat => robust_stat,
            energy => energy, confirm_timestep => confirm_timestep, rise_margin => rise_margin_m, explore_share => explore_share, explore_tol => explore_tol,
            explore_random => explore_random, refine_starts => refine_starts, refine_sigma => refine_sigma,
            refine_tol => refine_tol, refine_evals => refine_evals, front_share => front_share,
            front_starts => front_starts, schedule => schedule,
            scan => scan, ladder_evals => ladder_evals, draws => draws, draw_evals => draw_evals);
        c.imply(&|key| match key {
            "front_share" => self.front_share.is_some(),
            "selection" => self.selection.is_some(),
            _ => true,
        });
        (c, first.map(|f| format!("--{}", f.replace('_', "-"))))
    }
}

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let (config, flag) = args.config();
    let (dir, outcome) = common::run_search::<Optimize>(
        &args.run,
        config,
        flag.as_deref(),
        |c| c.validate(),
        reproduce,
    )?;
    if outcome.best.is_none() {
        anyhow::bail!(
            "no feasible candidate in {} evaluations (see {})",
            outcome.evaluations,
            dir.join(fivebar::run::files::SAMPLES).display()
        );
    }
    Ok(())
}

/// What an optimize run's outputs say to run it, or its best design, again.
fn reproduce(cfg: &OptimizeConfig) -> Reproduce {
    Reproduce {
        run: command_line(cfg),
        evaluate: format!(
            "fivebar evaluate {{design}} --lambda-distance {}{}",
            cfg.lambda_distance,
            common::evaluate_flags(cfg.physics, cfg.energy)
        ),
    }
}

/// The `fivebar optimize` command line that runs this configuration.
pub(crate) fn command_line(cfg: &OptimizeConfig) -> String {
    let mut c = format!(
        "fivebar optimize --case {} --bounds {} --lambda-distance {} --seed {} --popsize {} --sigma0 {} --max-generations {} --discrete {} --restarts {} --max-restarts {} --selection {} --variant {} --physics {}",
        cfg.case,
        kebab(&cfg.bounds),
        cfg.lambda_distance,
        cfg.seed,
        cfg.popsize,
        cfg.sigma0,
        cfg.max_generations,
        kebab(&cfg.discrete),
        kebab(&cfg.restarts),
        cfg.max_restarts,
        kebab(&cfg.selection),
        kebab(&cfg.variant),
        kebab(&cfg.physics)
    );
    if cfg.max_evaluations > 0 {
        c.push_str(&format!(" --max-evals {}", cfg.max_evaluations));
    }
    if cfg.robust_samples > 0 {
        c.push_str(&format!(
            " --robust {} --robust-stat {}",
            cfg.robust_samples,
            kebab(&cfg.robust_stat)
        ));
    }
    if cfg.energy != Energy::Mechanical {
        c.push_str(&format!(" --energy {}", cfg.energy.name()));
    }
    // Always written: the default (on) is not the value of runs made before it (off).
    c.push_str(&format!(" --confirm-timestep {}", cfg.confirm_timestep));
    // Always written: the default is not the value of runs made before it (0).
    c.push_str(&format!(" --rise-margin {}", cfg.rise_margin_m));
    if cfg.restarts == RestartChoice::ExploreRefine {
        c.push_str(&format!(
             " --explore-share {} --explore-tol {} --explore-random {} --refine-starts {} --refine-sigma {} --refine-tol {} --refine-evals {}",
            cfg.explore_share, cfg.explore_tol, cfg.explore_random, cfg.refine_starts, cfg.refine_sigma, cfg.refine_tol, cfg.refine_evals
        ));
        c.push_str(&format!(
            " --front-share {} --front-starts {} --schedule {} --scan {} --ladder-evals {} --draws {} --draw-evals {}",
            cfg.front_share,
            cfg.front_starts,
            kebab(&cfg.schedule),
            kebab(&cfg.scan),
            cfg.ladder_evals,
            cfg.draws,
            cfg.draw_evals
        ));
    }
    c
}
