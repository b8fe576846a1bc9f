//! `fivebar robustness DESIGN... [--samples N] [--seed S] [--perturb FILE.toml] [--threads N]
//! [--quiet] [--out DIR]`: a Monte Carlo over the differences between the model and a built
//! robot ([`crate::robustness`]).

use std::path::PathBuf;

use indicatif::{ProgressBar, ProgressStyle};

use super::common;
use crate::error::bad_input;
use crate::robustness::outputs::{run as run_study, write, Study};
use crate::robustness::Uncertainties;
use crate::sim::cost::CostWeights;

/// The most samples a study accepts (about an hour per design on two cores).
const MAX_SAMPLES: usize = 1_000_000;

/// How far does a design jump on a real robot?
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Design files (TOML/JSON); several are evaluated on the same perturbations.
    #[arg(required_unless_present = "design")]
    pub designs: Vec<PathBuf>,
    /// A design file, as a flag (repeatable; after the positional ones): what a sweep file can
    /// give (`design = "best.toml"`, or an axis of designs).
    #[arg(long = "design", value_name = "FILE")]
    pub design: Vec<PathBuf>,
    /// Samples (perturbed models) per design.
    #[arg(long, default_value_t = 1000)]
    pub samples: usize,
    /// Seed of the perturbations.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// TOML file of uncertainties (keys of the README's table; absent keys keep their default).
    #[arg(long, value_name = "FILE.toml")]
    pub perturb: Option<PathBuf>,
    /// Weight of distance in the cost column, λ1.
    #[arg(long, default_value_t = crate::sim::cost::LAMBDA_DISTANCE, allow_negative_numbers = true)]
    pub lambda_distance: f64,
    /// Threads (default: one per core). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output directory (default results/robustness-<first design>-<seed>, numbered if taken).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let weights = CostWeights::new(args.lambda_distance).map_err(common::flag_error)?;
    crate::parallel::check_threads(args.threads).map_err(common::flag_error)?;
    if !(1..=MAX_SAMPLES).contains(&args.samples) {
        return Err(bad_input(format!(
            "--samples must be between 1 and {MAX_SAMPLES}, got {}",
            args.samples
        )));
    }
    let uncertainties = match &args.perturb {
        Some(p) => Uncertainties::from_file(p).map_err(|e| bad_input(e.to_string()))?,
        None => Uncertainties::default(),
    };
    let table = common::actuator_table_reference()?;
    let mut designs = Vec::new();
    for p in args.designs.iter().chain(&args.design) {
        let name = common::design_name(p);
        if designs.iter().any(|(n, _)| n == &name) {
            return Err(bad_input(format!(
                "{}: two designs are named {name} (their file stem)",
                p.display()
            )));
        }
        designs.push((name, common::load_design(p, table.as_ref())?));
    }
    let dir = match &args.out {
        Some(d) => {
            if d.join("summary.json").exists() {
                return Err(bad_input(format!(
                    "--out {}: already holds a robustness study",
                    d.display()
                )));
            }
            common::check_output_dir(d, "--out")?;
            d.clone()
        }
        None => {
            let base = format!("results/robustness-{}-{}", designs[0].0, args.seed);
            let dir = (1..)
                .map(|k| match k {
                    1 => PathBuf::from(&base),
                    _ => PathBuf::from(format!("{base}-{k}")),
                })
                .find(|d| !d.exists())
                .expect("the directory numbers are unbounded");
            common::check_output_dir(&dir, "--out")?;
            dir
        }
    };
    let study = Study {
        designs,
        uncertainties,
        samples: args.samples,
        seed: args.seed,
        weights,
    };
    let total = (study.samples * study.designs.len()) as u64;
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::new(total);
        b.set_style(
            ProgressStyle::with_template(
                "{bar:40} {pos}/{len} samples [{elapsed_precise} < {eta}]",
            )
            .expect("valid template"),
        );
        b
    };
    let pool = crate::parallel::thread_pool(args.threads)?;
    let result = pool.install(|| run_study(&study, &|| bar.inc(1)));
    bar.finish_and_clear();
    write(&dir, &study, &result)?;
    for s in &result.summaries {
        let e = s.energy_j.map_or("no physical jump".to_string(), |e| {
            format!("E P50 {:.2} J", e.p50)
        });
        println!(
            "{}: physical in {:.1} % of {} samples, |X| P5 {:.3} P50 {:.3} P95 {:.3} m, {e}",
            s.name,
            100.0 * s.physical_share,
            s.samples,
            s.distance_m.p5,
            s.distance_m.p50,
            s.distance_m.p95
        );
    }
    println!("results in {}", dir.display());
    Ok(())
}
