//! The report of an `optimize` sweep (`fivebar report SWEEP_DIR`): the tasks grouped by
//! configuration (their axis values other than `seed`), and for each configuration the best,
//! median and worst cost, distance |X| and energy E over its seeds; then one row per task.
//!
//! Only done tasks count (a complete checkpoint and a `best.json`); the others are listed
//! under the tables with their state. Each figure is ranked on its own: the lowest cost, the
//! longest jump and the lowest energy may come from different seeds.

use std::fmt::Write as _;
use std::path::Path;

use super::error::SweepError;
use super::status::{local_status, State};
use super::{read_manifest, Manifest, SweepCommand, Task};
use crate::optimize::report::{read_run, Run};
use crate::stats::median;

/// The axis whose values are a configuration's repetitions.
pub(crate) const SEED_AXIS: &str = "seed";

/// A configuration: the axis values other than `seed`, and its tasks.
#[derive(Debug, Clone)]
pub(crate) struct Group {
    /// `(flag, value)` pairs, in axis order (empty: the sweep's only axis is `seed`).
    pub config: Vec<(String, String)>,
    /// Its tasks that are done, with their runs.
    pub runs: Vec<(Task, Run)>,
    /// Its tasks in all.
    pub tasks: usize,
}

impl Group {
    /// `lambda-distance=0.55, case=C`, or `all` for no axis but the seed.
    pub(crate) fn label(&self) -> String {
        if self.config.is_empty() {
            "all".into()
        } else {
            self.config
                .iter()
                .map(|(f, v)| format!("{f}={v}"))
                .collect::<Vec<_>>()
                .join(", ")
        }
    }
}

/// Best, median and worst of `v` where lower is better (`lower_better`) or higher is.
pub(crate) fn best_median_worst(v: &[f64], lower_better: bool) -> Option<(f64, f64, f64)> {
    let med = median(v)?;
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Some(if lower_better {
        (lo, med, hi)
    } else {
        (hi, med, lo)
    })
}

/// The report's inputs: the manifest, the groups, and the tasks left out (name, why).
#[derive(Debug, Clone)]
pub(crate) struct SweepReport {
    /// The sweep.
    pub manifest: Manifest,
    /// The configurations in the order their first task comes.
    pub groups: Vec<Group>,
    /// Tasks that are not done, with their state and reason.
    pub left_out: Vec<(String, String)>,
}

/// Read the sweep in `dir` for the report; only `optimize` sweeps can be reported.
pub(crate) fn read(dir: &Path) -> Result<SweepReport, SweepError> {
    let manifest = read_manifest(dir)?;
    if manifest.command != SweepCommand::Optimize {
        return Err(SweepError::NotASweep {
            dir: dir.to_path_buf(),
            why: format!(
                "a sweep of fivebar {} (the report aggregates optimize sweeps)",
                manifest.command
            ),
        });
    }
    let mut groups: Vec<Group> = Vec::new();
    let mut left_out = Vec::new();
    for task in &manifest.tasks {
        let config: Vec<(String, String)> = task
            .values
            .iter()
            .filter(|(f, _)| f != SEED_AXIS)
            .cloned()
            .collect();
        let gi = match groups.iter().position(|g| g.config == config) {
            Some(i) => i,
            None => {
                groups.push(Group {
                    config,
                    runs: Vec::new(),
                    tasks: 0,
                });
                groups.len() - 1
            }
        };
        groups[gi].tasks += 1;
        let st = local_status(dir, task);
        if st.state != State::Done {
            let why = match st.reason {
                Some(r) => format!("{}: {r}", st.state.name()),
                None => st.state.name().to_string(),
            };
            left_out.push((task.name.clone(), why));
            continue;
        }
        match read_run(&dir.join(&task.name)) {
            Ok(run) => groups[gi].runs.push((task.clone(), run)),
            Err(e) => left_out.push((task.name.clone(), crate::error::one_line(&e.to_string()))),
        }
    }
    Ok(SweepReport {
        manifest,
        groups,
        left_out,
    })
}

fn triple(v: Option<(f64, f64, f64)>, decimals: usize) -> String {
    match v {
        Some((b, m, w)) => format!("{b:.decimals$} / {m:.decimals$} / {w:.decimals$}"),
        None => "–".into(),
    }
}

/// The report as Markdown.
pub(crate) fn table(r: &SweepReport) -> String {
    let m = &r.manifest;
    let mut s = String::new();
    let fixed = if m.fixed.is_empty() {
        String::new()
    } else {
        format!(" {}", super::file::shell_line(&m.fixed))
    };
    let _ = writeln!(
        s,
        "Sweep {}: fivebar {}{fixed}, axes {} ({}).\n",
        m.name,
        m.command,
        m.axes.join(" × "),
        super::plural(m.tasks.len(), "task")
    );
    s.push_str(
        "| configuration | runs | cost: best / median / worst | X (m): best / median / worst | E (J): best / median / worst |\n",
    );
    s.push_str("|---|---|---|---|---|\n");
    for g in &r.groups {
        let cost: Vec<f64> = g.runs.iter().map(|(_, r)| r.best.eval.cost).collect();
        let x: Vec<f64> = g
            .runs
            .iter()
            .map(|(_, r)| r.best.eval.jump.distance_m.abs())
            .collect();
        let e: Vec<f64> = g
            .runs
            .iter()
            .map(|(_, r)| r.best.eval.jump.energy_j)
            .collect();
        let _ = writeln!(
            s,
            "| {} | {} of {} | {} | {} | {} |",
            g.label(),
            g.runs.len(),
            g.tasks,
            triple(best_median_worst(&cost, true), 4),
            triple(best_median_worst(&x, false), 3),
            triple(best_median_worst(&e, true), 2),
        );
    }
    s.push_str(
        "\nEach figure is ranked on its own over the configuration's seeds (best cost: lowest; \
         best X: longest; best E: lowest), so one row's best X and best E may come from \
         different seeds.\n\n",
    );
    s.push_str("| task | configuration | seed | X (m) | E (J) | cost | evaluations |\n");
    s.push_str("|---|---|---|---|---|---|---|\n");
    for g in &r.groups {
        for (t, run) in &g.runs {
            let b = &run.best.eval;
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.3} | {:.2} | {:.4} | {} |",
                t.name,
                g.label(),
                run.cfg.seed,
                b.jump.distance_m.abs(),
                b.jump.energy_j,
                b.cost,
                run.evaluations.map_or("?".into(), |e| e.to_string())
            );
        }
    }
    if !r.left_out.is_empty() {
        let _ = writeln!(
            s,
            "\nLeft out ({} of {} tasks not done):",
            r.left_out.len(),
            m.tasks.len()
        );
        for (name, why) in &r.left_out {
            let _ = writeln!(s, "- {name}: {why}");
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn best_median_worst_follow_the_direction() {
        assert_eq!(
            best_median_worst(&[3.0, 1.0, 2.0], true),
            Some((1.0, 2.0, 3.0))
        );
        assert_eq!(
            best_median_worst(&[3.0, 1.0, 2.0, 10.0], false),
            Some((10.0, 2.5, 1.0))
        );
        assert_eq!(best_median_worst(&[], true), None);
        assert_eq!(triple(None, 2), "–");
        assert_eq!(triple(Some((1.0, 2.5, 3.25)), 2), "1.00 / 2.50 / 3.25");
    }
}
