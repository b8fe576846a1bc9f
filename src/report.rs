//! Reports over finished work (`fivebar report`): the comparison table of optimisation runs
//! ([`crate::optimize::report`]); fronts drawn together with the optimisation runs next to them
//! ([`crate::front::report`]); or one sweep's aggregate by configuration
//! ([`crate::sweep::report`]). What to report is read from the directories themselves.

use std::path::{Path, PathBuf};

use crate::error::OutputError;
use crate::front::checkpoint::is_front_dir;
use crate::optimize::report::{read_run, Run};
use crate::run::RunError;
use crate::sweep::SweepError;

/// A report: the Markdown text (printed and written) and the warnings about what it leaves out
/// or what is unfinished, one line each.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// The report's Markdown.
    pub text: String,
    /// What the report leaves provisional or out.
    pub warnings: Vec<Warning>,
}

/// Something a report leaves provisional or out; the caller says how to finish it.
#[derive(Debug, Clone, PartialEq)]
pub enum Warning {
    /// A run that was interrupted: its best design is provisional until it is resumed.
    Interrupted {
        /// The run directory.
        dir: PathBuf,
        /// The evaluations it had done, as its report's table writes them.
        evaluations: String,
    },
    /// Tasks of a sweep that are not done, left out of its table.
    Unfinished {
        /// The sweep directory.
        dir: PathBuf,
        /// The tasks left out.
        left_out: usize,
        /// The sweep's tasks.
        tasks: usize,
    },
}

/// Why a report cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A sweep directory among other directories (a sweep is reported alone).
    #[error("{} is a sweep directory: report it alone", .0.display())]
    SweepNotAlone(PathBuf),
    /// Fronts of different energies (they are not drawn or compared together).
    #[error("{first} counts the {} energy and {other} the {}: report fronts of one energy together", .first_energy.name(), .other_energy.name())]
    MixedEnergies {
        first: String,
        first_energy: crate::sim::cost::Energy,
        other: String,
        other_energy: crate::sim::cost::Energy,
    },
    /// A run directory that cannot be read.
    #[error(transparent)]
    Run(#[from] RunError),
    /// A sweep directory that cannot be read.
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// The fronts' figure cannot be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// The report over `dirs`, whose Markdown goes to `out` (the fronts' figure, if any, goes next
/// to it: `<out stem>-fronts.svg` / `.png`, written here). One directory holding a sweep is
/// reported by configuration; any front makes a report of fronts (the optimisation runs among
/// `dirs` are compared by their archives on the same figure, and in their own table after it);
/// otherwise the runs are compared as the paper's table.
pub fn report(dirs: &[PathBuf], out: &Path) -> Result<Report, ReportError> {
    if let Some(sweep) = dirs.iter().find(|d| crate::sweep::is_sweep_dir(d)) {
        if dirs.len() > 1 {
            return Err(ReportError::SweepNotAlone(sweep.clone()));
        }
        return sweep_report(sweep);
    }
    let mut warnings = Vec::new();
    let mut text = String::new();
    if dirs.iter().any(|d| is_front_dir(d)) {
        let fronts = dirs
            .iter()
            .map(|d| crate::front::report::read(d))
            .collect::<Result<Vec<_>, _>>()?;
        if let Err((a, b)) = crate::front::report::common_energy(&fronts) {
            return Err(ReportError::MixedEnergies {
                first: a.name.clone(),
                first_energy: a.energy,
                other: b.name.clone(),
                other_energy: b.energy,
            });
        }
        let stem = out.with_extension("");
        let stem = stem.with_file_name(format!(
            "{}-fronts",
            stem.file_name()
                .map_or("report".into(), |n| n.to_string_lossy())
        ));
        crate::front::report::plot(&fronts, &stem)?;
        text = crate::front::report::table(&fronts);
        text.push_str(&format!(
            "\nThe fronts drawn together: {}.svg / .png\n",
            stem.display()
        ));
    }
    let runs: Vec<Run> = dirs
        .iter()
        .filter(|d| !is_front_dir(d))
        .map(|d| read_run(d))
        .collect::<Result<_, _>>()?;
    if !runs.is_empty() {
        let interrupted = crate::optimize::report::interrupted(&runs);
        warnings.extend(
            interrupted
                .into_iter()
                .map(|(dir, evaluations)| Warning::Interrupted { dir, evaluations }),
        );
        if !text.is_empty() {
            text.push('\n');
        }
        text.push_str(&crate::optimize::report::table(&runs));
    }
    Ok(Report { text, warnings })
}

fn sweep_report(dir: &Path) -> Result<Report, ReportError> {
    let r = crate::sweep::report::read(dir)?;
    let mut warnings = Vec::new();
    if !r.left_out.is_empty() {
        warnings.push(Warning::Unfinished {
            dir: dir.to_path_buf(),
            left_out: r.left_out.len(),
            tasks: r.manifest.tasks.len(),
        });
    }
    Ok(Report {
        text: crate::sweep::report::table(&r),
        warnings,
    })
}
