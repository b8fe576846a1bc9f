//! `fivebar robustness DESIGN... [--samples N] [--seed S] [--perturb FILE.toml] [--threads N]
//! [--quiet] [--out DIR]`: a Monte Carlo over the differences between the model and a built
//! robot ([`fivebar::robustness`]).

use std::path::{Path, PathBuf};

use super::common;
use fivebar::design::load_named;
use fivebar::error::bad_input;
use fivebar::robustness::outputs::{
    check_samples, run_in, summary_lines, Study, StudyEnd, StudyError,
};
use fivebar::robustness::Uncertainties;
use fivebar::run::RunError;
use fivebar::sim::cost::{CostWeights, Energy};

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
    /// TOML file of uncertainties (the keys of docs/reference.md, "Uncertainty files"; absent keys keep their default).
    #[arg(long, value_name = "FILE.toml")]
    pub perturb: Option<PathBuf>,
    /// Weight of distance in the cost column, λ1.
    #[arg(long, default_value_t = fivebar::sim::cost::LAMBDA_DISTANCE, allow_negative_numbers = true)]
    pub lambda_distance: f64,
    /// The energy of the statistics and the cost column: mechanical or electrical (both are in
    /// robustness.csv).
    #[arg(long, value_enum, default_value_t = Energy::Mechanical)]
    pub energy: Energy,
    /// Threads (default: one per core). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output directory (default results/robustness-DESIGN-SEED, DESIGN the first design's name, numbered if taken).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let weights = CostWeights::new(args.lambda_distance)
        .map_err(common::flag_error)?
        .with_energy(args.energy);
    fivebar::parallel::check_threads(args.threads).map_err(common::flag_error)?;
    check_samples(args.samples).map_err(common::flag_error)?;
    let uncertainties = match &args.perturb {
        Some(p) => Uncertainties::from_file(p).map_err(|e| bad_input(e.to_string()))?,
        None => Uncertainties::default(),
    };
    let table = common::actuator_table_reference()?;
    let paths: Vec<&Path> = args
        .designs
        .iter()
        .chain(&args.design)
        .map(|p| p.as_path())
        .collect();
    let designs = load_named(&paths, table.as_ref()).map_err(|e| bad_input(e.to_string()))?;
    let study = Study {
        designs,
        uncertainties,
        samples: args.samples,
        seed: args.seed,
        weights,
    };
    let total = (study.samples * study.designs.len()) as u64;
    let bar = fivebar::run::progress::items("samples", total, args.quiet);
    // The process's stop flag: raised by a host that delivers interrupts (the Python module);
    // on the command line no handler is installed and Ctrl-C ends the process before anything
    // is written.
    let stop = fivebar::run::interrupt::process_flag();
    let end = run_in(
        args.out.as_deref(),
        &study,
        args.threads,
        &|| bar.inc(1),
        &stop,
    );
    bar.finish_and_clear();
    let (dir, summaries) = match end {
        Ok(StudyEnd::Written { dir, summaries }) => (dir, summaries),
        Ok(StudyEnd::Interrupted { dir }) => {
            return Err(anyhow::Error::new(fivebar::error::Interrupted(format!(
                "robustness study interrupted; nothing was written to {}",
                dir.display()
            ))))
        }
        Err(StudyError::Dir(RunError::Taken { dir })) => {
            return Err(bad_input(format!(
                "--out {}: already holds a robustness study",
                dir.display()
            )))
        }
        Err(StudyError::Dir(e)) => return Err(common::run_error(e)),
        Err(e) => return Err(anyhow::Error::new(e)),
    };
    print!("{}", summary_lines(&summaries));
    println!("results in {}", dir.display());
    Ok(())
}
