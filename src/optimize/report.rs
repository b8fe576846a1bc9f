//! The comparison of optimisation runs (`fivebar report`): one table in the layout of the
//! paper's Table I, with the change in distance and energy against the Nominal run (the first
//! run of case `nominal` among those given).
//!
//! A run stopped before it finished (Ctrl-C: its checkpoint says `complete: false`) still has a
//! best design, but a provisional one: its run column says `interrupted after N evals`, and
//! [`interrupted`] names it.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::checkpoint::names;
use super::config::OptimizeConfig;
use super::outputs::BestFile;
use crate::codesign::variables::Case;
use crate::run::RunError;

/// What the report reads from `checkpoint.json`: whether the run finished (the optimizer sets
/// `complete` once every output of a run that was not interrupted is written).
#[derive(Debug, Deserialize)]
struct CheckpointStatus {
    complete: bool,
}

/// One run directory as the report sees it.
#[derive(Debug, Clone)]
pub struct Run {
    /// The directory.
    pub dir: PathBuf,
    /// Its configuration.
    pub cfg: OptimizeConfig,
    /// Its best design.
    pub best: BestFile,
    /// Evaluations done (from the last row of generations.csv), if known.
    pub evaluations: Option<u64>,
    /// Whether the run finished (false: interrupted, its best is provisional).
    pub complete: bool,
}

impl Run {
    /// The evaluation count for the table and messages (`?` if generations.csv has none).
    fn evaluations(&self) -> String {
        self.evaluations.map_or("?".to_string(), |e| e.to_string())
    }
}

/// Read a run directory for the report; anything missing or malformed is
/// [`RunError::Unreadable`] (the user's: a directory that is not a finished run).
pub(crate) fn read_run(dir: &Path) -> Result<Run, RunError> {
    let refuse = |why: String| RunError::Unreadable {
        dir: dir.to_path_buf(),
        why,
    };
    if !crate::run::is_run_dir(dir) {
        return Err(refuse("not a run directory".into()));
    }
    let cfg: OptimizeConfig = crate::run::config::read_config(dir, "run configuration")
        .map_err(|e| refuse(e.to_string()))?;
    let path = dir.join(names::BEST_JSON);
    let text = std::fs::read_to_string(&path).map_err(|_| {
        refuse(format!(
            "no {} (the run found no feasible design or is not finished)",
            names::BEST_JSON
        ))
    })?;
    let best: BestFile =
        serde_json::from_str(&text).map_err(|e| refuse(format!("{}: {e}", names::BEST_JSON)))?;
    let cp_path = dir.join(crate::run::files::CHECKPOINT);
    let status: CheckpointStatus = std::fs::read(&cp_path)
        .map_err(|e| e.to_string())
        .and_then(|b| serde_json::from_slice(&b).map_err(|e| e.to_string()))
        .map_err(|e| {
            refuse(format!(
                "{}: cannot tell whether the run finished: {e}",
                crate::run::files::CHECKPOINT
            ))
        })?;
    let evaluations = std::fs::read_to_string(dir.join(crate::run::files::GENERATIONS))
        .ok()
        .and_then(|t| t.lines().last().map(str::to_string))
        .and_then(|l| l.split(',').nth(3).and_then(|v| v.parse().ok()));
    Ok(Run {
        dir: dir.to_path_buf(),
        cfg,
        best,
        evaluations,
        complete: status.complete,
    })
}

/// The change from `old` to `new` in percent of `old`, signed, one decimal.
pub(crate) fn pct(new: f64, old: f64) -> String {
    format!("{:+.1}%", 100.0 * (new - old) / old)
}

/// The runs that were interrupted (their best designs are provisional): each directory, and its
/// evaluations as the table writes them.
pub fn interrupted(runs: &[Run]) -> Vec<(PathBuf, String)> {
    runs.iter()
        .filter(|r| !r.complete)
        .map(|r| (r.dir.clone(), r.evaluations()))
        .collect()
}

/// The comparison table (Markdown) of `runs`, with ΔX and ΔE against the first run of case
/// `nominal` among them.
pub(crate) fn table(runs: &[Run]) -> String {
    let nominal = runs.iter().find(|r| r.cfg.case == Case::Nominal);
    let mut s = String::new();
    // The default controller's columns (K, C, T, l0, α0); a run of another controller shows
    // "–" in those it does not have.
    let params = crate::controller::default_controller().params();
    let heads: String = params
        .iter()
        .map(|p| format!(" {} |", p.table_head))
        .collect();
    let _ = writeln!(
        s,
        "| case | l1 (m) | l2 (m) | l3 (m) | z0 (m) | M_l / M_r | g_l / g_r | gearboxes |{heads} X (m) | E (J) | ΔX | ΔE | cost | run |"
    );
    let _ = writeln!(s, "|{}", "---|".repeat(14 + params.len()));
    for r in runs {
        let b = &r.best;
        let l = &b.design.legs;
        let c = &b.design.controller;
        let cells: String = params
            .iter()
            .map(|p| match c.get(p.key) {
                Some(v) => format!(" {v:.*} |", p.digits),
                None => " – |".to_string(),
            })
            .collect();
        let (dx, de) = match nominal {
            Some(n) => (
                pct(
                    b.eval.jump.distance_m.abs(),
                    n.best.eval.jump.distance_m.abs(),
                ),
                pct(b.eval.jump.energy_j, n.best.eval.jump.energy_j),
            ),
            None => ("–".into(), "–".into()),
        };
        let _ = writeln!(
            s,
            "| {} | {:.3} | {:.3} | {:.3} | {:.3} | {} / {} | {:.1} / {:.1} | {} / {} |{cells} {:.3} | {:.2} | {dx} | {de} | {:.4} | {} (seed {}, λ1 {}, {}) |",
            r.cfg.case,
            l.l1,
            l.l2,
            l.l3,
            b.z0_m,
            b.left.motor,
            b.right.motor,
            b.left.gear_ratio,
            b.right.gear_ratio,
            b.left.gearbox,
            b.right.gearbox,
            b.eval.jump.distance_m.abs(),
            b.eval.jump.energy_j,
            b.eval.cost,
            r.dir.display(),
            r.cfg.seed,
            r.cfg.lambda_distance,
            if r.complete {
                format!("{} evals", r.evaluations())
            } else {
                format!("interrupted after {} evals", r.evaluations())
            }
        );
    }
    match nominal {
        Some(n) => {
            let _ = writeln!(
                s,
                "\nΔX and ΔE: change of |X| and E against the nominal run ({}).",
                n.dir.display()
            );
        }
        None => s.push_str("\nNo nominal run among the arguments: ΔX and ΔE are not computed.\n"),
    }
    s
}
