//! `fivebar batch DESIGNS... [--threads N] [--out FILE.csv] [--quiet] [--lambda-distance L]
//! [--energy mechanical|electrical] [--physics strict|strict-ideal|reference] [--audit timestep]`:
//! headless evaluation of many designs in parallel ([`fivebar::batch`]). Inputs are design files
//! (TOML/JSON) or CSV files with one design per row ([`fivebar::design::csv`]).

use std::path::PathBuf;

use anyhow::Context;

use super::common;
use fivebar::batch::{evaluate_all, read_input, results_csv};
use fivebar::error::bad_input;

/// Evaluate many designs in parallel.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Design files (.toml/.json) and/or CSV files with one design per row.
    #[arg(required = true)]
    pub designs: Vec<PathBuf>,
    /// Number of threads (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Write the results here (CSV) instead of standard output.
    #[arg(long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Cost weight, physics mode and extra audit.
    #[command(flatten)]
    pub scoring: common::ScoringArgs,
}

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let scoring = args.scoring.scoring()?;
    fivebar::parallel::check_threads(args.threads).map_err(common::flag_error)?;
    if let Some(p) = &args.out {
        common::check_output_file(p, "--out")?;
    }
    let mut items = Vec::new();
    for p in &args.designs {
        items.extend(read_input(p).map_err(|e| bad_input(e.to_string()))?);
    }
    let table = common::actuator_table_reference()?;
    let bar = fivebar::run::progress::items("designs", items.len() as u64, args.quiet);
    let pool = fivebar::parallel::thread_pool(args.threads)?;
    // The process's stop flag: raised by a host that delivers interrupts (the Python module);
    // on the command line `batch` installs no handler, so Ctrl-C ends the process at once,
    // before anything is written (the output is written whole at the end).
    let stop = fivebar::run::interrupt::process_flag();
    let results =
        pool.install(|| evaluate_all(&items, table.as_ref(), &scoring, &|| bar.inc(1), &stop));
    bar.finish_and_clear();
    if stop.load(std::sync::atomic::Ordering::SeqCst) {
        return Err(anyhow::Error::new(fivebar::error::Interrupted(
            "batch interrupted; nothing was written".to_string(),
        )));
    }
    let text = results_csv(&items, &results);
    match &args.out {
        Some(p) => fivebar::fsutil::write_atomic_str(p, &text)
            .with_context(|| format!("cannot write {}", p.display()))?,
        None => print!("{text}"),
    }
    if !args.quiet {
        let failed = results.iter().filter(|r| !r.feasible).count();
        let n = results.len();
        eprintln!(
            "{n} designs evaluated, {} feasible, {failed} infeasible",
            n - failed
        );
    }
    Ok(())
}
