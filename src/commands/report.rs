//! `fivebar report DIR... [--out report.md]`: the comparison table of optimisation runs
//! ([`crate::optimize::report`]) on stdout and in a Markdown file; one warning line per
//! interrupted run on stderr. A single sweep directory (one with a `sweep.json` manifest) is
//! reported by configuration instead ([`crate::sweep::report`]).

use std::path::PathBuf;

use anyhow::Context;

use super::common;
use crate::error::bad_input;
use crate::optimize::report::{read_run, table, warnings, Run};

/// Compare runs, or aggregate a sweep.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Run directories (written by `fivebar optimize`), or one sweep directory (written by
    /// `fivebar sweep run`).
    #[arg(required = true)]
    pub runs: Vec<PathBuf>,
    /// Also write the table here.
    #[arg(long, value_name = "FILE", default_value = "report.md")]
    pub out: PathBuf,
}

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    super::common::check_output_file(&args.out, "--out")?;
    let s = match args.runs.iter().find(|d| crate::sweep::is_sweep_dir(d)) {
        Some(sweep) if args.runs.len() == 1 => {
            let r = crate::sweep::report::read(sweep)?;
            if !r.left_out.is_empty() {
                eprintln!(
                    "fivebar: warning: {} of {} tasks of the sweep are not done and are left out (see fivebar sweep status {})",
                    r.left_out.len(),
                    r.manifest.tasks.len(),
                    sweep.display()
                );
            }
            crate::sweep::report::table(&r)
        }
        Some(sweep) => {
            return Err(bad_input(format!(
                "{} is a sweep directory: report it alone",
                sweep.display()
            )))
        }
        None if args
            .runs
            .iter()
            .any(|d| crate::front::checkpoint::is_front_dir(d)) =>
        {
            // Fronts, and optimisation runs compared by their archives; the optimisation runs
            // also in the paper's layout.
            let fronts: Vec<crate::front::report::FrontRun> = args
                .runs
                .iter()
                .map(|d| crate::front::report::read(d))
                .collect::<Result<_, _>>()
                .map_err(common::run_error)?;
            let stem = args.out.with_extension("");
            let stem = stem.with_file_name(format!(
                "{}-fronts",
                stem.file_name()
                    .map_or("report".into(), |n| n.to_string_lossy())
            ));
            crate::front::report::plot(&fronts, &stem)?;
            let mut s = crate::front::report::table(&fronts);
            s.push_str(&format!(
                "\nThe fronts drawn together: {}.svg / .png\n",
                stem.display()
            ));
            let optimize: Vec<Run> = args
                .runs
                .iter()
                .filter(|d| !crate::front::checkpoint::is_front_dir(d))
                .map(|d| read_run(d))
                .collect::<Result<_, _>>()
                .map_err(common::run_error)?;
            if !optimize.is_empty() {
                for w in warnings(&optimize) {
                    eprintln!("fivebar: warning: {w}");
                }
                s.push('\n');
                s.push_str(&table(&optimize));
            }
            s
        }
        None => {
            let runs: Vec<Run> = args
                .runs
                .iter()
                .map(|d| read_run(d))
                .collect::<Result<_, _>>()
                .map_err(common::run_error)?;
            for w in warnings(&runs) {
                eprintln!("fivebar: warning: {w}");
            }
            table(&runs)
        }
    };
    print!("{s}");
    crate::fsutil::write_atomic_str(&args.out, &s)
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    Ok(())
}
