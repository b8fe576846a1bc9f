//! `fivebar report DIR... [--out report.md]`: the report of [`fivebar::report`] (runs compared,
//! fronts drawn together, or one sweep by configuration) on stdout and in a Markdown file; one
//! warning line per interrupted run or unfinished sweep on stderr.

use std::path::PathBuf;

use anyhow::Context;

use super::common;
use fivebar::error::bad_input;
use fivebar::report::{ReportError, Warning};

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

/// A warning as one line, with the command that finishes what it names.
fn warning(w: &Warning) -> String {
    match w {
        Warning::Interrupted { dir, evaluations } => format!(
            "{} was interrupted after {evaluations} evaluations: its best design is provisional \
             (continue it with fivebar optimize --resume {})",
            dir.display(),
            dir.display()
        ),
        Warning::Unfinished {
            dir,
            left_out,
            tasks,
        } => format!(
            "{left_out} of {tasks} tasks of the sweep are not done and are left out (see fivebar \
             sweep status {})",
            dir.display()
        ),
    }
}

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    common::check_output_file(&args.out, "--out")?;
    let r = fivebar::report::report(&args.runs, &args.out).map_err(|e| match e {
        ReportError::SweepNotAlone(_) | ReportError::MixedEnergies { .. } => {
            bad_input(e.to_string())
        }
        ReportError::Run(e) => common::run_error(e),
        e => anyhow::Error::new(e),
    })?;
    for w in &r.warnings {
        eprintln!("fivebar: warning: {}", warning(w));
    }
    print!("{}", r.text);
    fivebar::fsutil::write_atomic_str(&args.out, &r.text)
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    Ok(())
}
