//! `fivebar front`: the distance–energy front of a case ([`fivebar::front`]).

use super::common;
use fivebar::actuators::{Selection, Variant};
use fivebar::codesign::setup::{value_name as kebab, DiscreteChoice};
use fivebar::codesign::variables::{BoundsKind, Case};
use fivebar::front::checkpoint::Front;
use fivebar::front::config::{Algorithm, FrontConfig};
use fivebar::run::Reproduce;
use fivebar::sim::audit::Physics;
use fivebar::sim::cost::Energy;

/// Search the whole distance–energy front (default: Case C, MO-CMA-ES, 8000 evaluations).
#[derive(Debug, clap::Args)]
pub struct Args {
    #[arg(long, value_enum, ignore_case = true, help = help("case"))]
    pub case: Option<Case>,
    #[arg(long, value_enum, help = help("bounds"))]
    pub bounds: Option<BoundsKind>,
    #[arg(long, allow_negative_numbers = true, help = help("lambda_distance"))]
    pub lambda_distance: Option<f64>,
    #[arg(long, help = help("seed"))]
    pub seed: Option<u64>,
    #[arg(long, value_enum, help = help("algorithm"))]
    pub algorithm: Option<Algorithm>,
    #[arg(long, help = help("popsize"))]
    pub popsize: Option<usize>,
    #[arg(long, allow_negative_numbers = true, help = help("sigma0"))]
    pub sigma0: Option<f64>,
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..), help = help("max_evaluations"))]
    pub max_evals: Option<u64>,
    #[arg(long, value_name = "J", help = help("max_energy_j"))]
    pub max_energy: Option<f64>,
    #[arg(long, value_enum, help = help("discrete"))]
    pub discrete: Option<DiscreteChoice>,
    #[arg(long, value_enum, help = help("selection"))]
    pub selection: Option<Selection>,
    #[arg(long, value_enum, help = help("variant"))]
    pub variant: Option<Variant>,
    #[arg(long, value_enum, help = help("physics"))]
    pub physics: Option<Physics>,
    #[arg(long, value_name = "N", help = help("robust_samples"))]
    pub robust: Option<usize>,
    #[arg(long, value_enum, help = help("energy"))]
    pub energy: Option<Energy>,
    #[arg(long, value_name = "M", help = help("rise_margin_m"))]
    pub rise_margin: Option<f64>,
    #[command(flatten)]
    pub run: common::RunFlags,
}

/// The help text of a configuration key, its other keys named as flags.
fn help(key: &str) -> String {
    common::key_help(&fivebar::front::config::help(key))
}

impl Args {
    /// The configuration the flags give, and the first configuration flag given.
    fn config(&self) -> (FrontConfig, Option<String>) {
        let mut c = FrontConfig::defaults(self.case.unwrap_or(Case::C));
        let mut first = self.case.map(|_| "case");
        if let Some(a) = self.algorithm {
            c.algorithm = a;
            first = first.or(Some("algorithm"));
        }
        if let Some(e) = self.energy {
            c.energy = e;
            first = first.or(Some("energy"));
        }
        common::apply_flags!(self, c, first;
            bounds => bounds, lambda_distance => lambda_distance, seed => seed,
            popsize => popsize, sigma0 => sigma0, max_evals => max_evaluations,
            max_energy => max_energy_j, discrete => discrete, selection => selection,
            variant => variant, physics => physics, robust => robust_samples,
            rise_margin => rise_margin_m);
        c.imply(&|key| match key {
            "popsize" => self.popsize.is_some(),
            "max_energy_j" => self.max_energy.is_some(),
            "selection" => self.selection.is_some(),
            _ => true,
        });
        (c, first.map(|f| format!("--{}", f.replace('_', "-"))))
    }
}

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let (config, flag) = args.config();
    common::run_search::<Front>(
        &args.run,
        config,
        flag.as_deref(),
        |c| c.validate(),
        reproduce,
    )?;
    Ok(())
}

/// What a front run's outputs say to run it, or one of its designs, again.
fn reproduce(cfg: &FrontConfig) -> Reproduce {
    Reproduce {
        run: command_line(cfg),
        evaluate: format!(
            "fivebar evaluate {{design}} --lambda-distance {} --physics {}{}",
            cfg.lambda_distance,
            cfg.physics.name(),
            match cfg.energy {
                Energy::Mechanical => "",
                Energy::Electrical => " --energy electrical",
            }
        ),
    }
}

/// The `fivebar front` command line that runs this configuration.
pub(crate) fn command_line(cfg: &FrontConfig) -> String {
    let mut robust = if cfg.robust_samples > 0 {
        format!(" --robust {}", cfg.robust_samples)
    } else {
        String::new()
    };
    if cfg.energy != Energy::Mechanical {
        robust.push_str(&format!(" --energy {}", cfg.energy.name()));
    }
    robust.push_str(&format!(" --rise-margin {}", cfg.rise_margin_m));
    format!(
        "fivebar front --case {} --bounds {} --lambda-distance {} --seed {} --algorithm {} --popsize {} --sigma0 {} --max-evals {} --max-energy {} --discrete {} --selection {} --variant {} --physics {}{robust}",
        cfg.case,
        kebab(&cfg.bounds),
        cfg.lambda_distance,
        cfg.seed,
        kebab(&cfg.algorithm),
        cfg.popsize,
        cfg.sigma0,
        cfg.max_evaluations,
        cfg.max_energy_j,
        kebab(&cfg.discrete),
        kebab(&cfg.selection),
        kebab(&cfg.variant),
        kebab(&cfg.physics)
    )
}
