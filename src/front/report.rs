//! Comparing fronts (`fivebar report` with front runs among its directories): a hypervolume
//! table and the fronts drawn together. An optimisation run given alongside is compared by the
//! non-dominated set of its feasible samples (its archive), and several of them also by the
//! union of their archives.

use std::fmt::Write as _;
use std::path::Path;

use super::checkpoint::names;
use crate::codesign::objectives::hypervolume_points;
use crate::plot::{Figure, Panel, Series, Style};
use crate::run::{files, RunError};
use crate::sim::cost::Energy;

/// One run as a set of (|X|, E) points.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontRun {
    /// The directory as given.
    pub name: String,
    /// `front` or `optimize`.
    pub kind: &'static str,
    /// Case, seed and how it searched.
    pub case: String,
    pub seed: u64,
    pub method: String,
    /// Evaluations the run made.
    pub evaluations: u64,
    /// Its non-dominated (|X|, E) points, by increasing |X|.
    pub points: Vec<(f64, f64)>,
    /// The energy E of its points (the run's own).
    pub energy: Energy,
}

/// The non-dominated points of `pts` (max |X|, min E), by increasing |X|; equal points once.
pub(crate) fn non_dominated(mut pts: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    pts.retain(|p| p.0.is_finite() && p.1.is_finite());
    // By decreasing |X|, then increasing E: a point is kept if it uses less energy than every
    // point before it.
    pts.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.total_cmp(&b.1)));
    let mut out: Vec<(f64, f64)> = Vec::new();
    for p in pts {
        if out.last().is_none_or(|q| p.1 < q.1) {
            out.push(p);
        }
    }
    out.reverse();
    out
}

fn unreadable(path: &Path, why: impl std::fmt::Display) -> RunError {
    RunError::Unreadable {
        dir: path.parent().unwrap_or(Path::new(".")).to_path_buf(),
        why: format!(
            "{}: {why}",
            path.file_name().unwrap_or_default().to_string_lossy()
        ),
    }
}

fn column(header: &::csv::StringRecord, name: &str, path: &Path) -> Result<usize, RunError> {
    header
        .iter()
        .position(|h| h == name)
        .ok_or_else(|| unreadable(path, format!("no column {name}")))
}

/// (|X|, E) of the rows of a samples-style CSV, only the feasible ones, E the `energy`.
fn feasible_points(path: &Path, energy: Energy) -> Result<(Vec<(f64, f64)>, u64), RunError> {
    let mut r = ::csv::Reader::from_path(path).map_err(|e| unreadable(path, e))?;
    let h = r.headers().map_err(|e| unreadable(path, e))?.clone();
    let energy_column = match energy {
        Energy::Mechanical => "energy_j",
        Energy::Electrical => "electrical_energy_j",
    };
    let (cd, ce, cf) = (
        column(&h, "distance_m", path)?,
        column(&h, energy_column, path)?,
        column(&h, "feasible", path)?,
    );
    let mut pts = Vec::new();
    let mut rows = 0;
    for rec in r.records() {
        let rec = rec.map_err(|e| unreadable(path, format!("unreadable row: {e}")))?;
        rows += 1;
        if &rec[cf] == "true" {
            let d: f64 = rec[cd].parse().unwrap_or(f64::NAN);
            let e: f64 = rec[ce].parse().unwrap_or(f64::NAN);
            pts.push((d.abs(), e));
        }
    }
    Ok((pts, rows))
}

/// Read a front run (its `front.csv`) or an optimisation run (the feasible rows of its
/// `samples.csv`).
pub fn read(dir: &Path) -> Result<FrontRun, RunError> {
    let name = dir.display().to_string();
    if super::checkpoint::is_front_dir(dir) {
        let cfg: super::config::FrontConfig =
            crate::run::config::read_config(dir, "front configuration")?;
        let (points, _) =
            feasible_points(&dir.join(names::FRONT_CSV), cfg.energy).map_err(|_| {
                RunError::Unreadable {
                    dir: dir.to_path_buf(),
                    why: "no front (the run has not written its outputs)".into(),
                }
            })?;
        let (_, evaluations) = feasible_points(&dir.join(files::SAMPLES), cfg.energy)?;
        Ok(FrontRun {
            name,
            kind: "front",
            case: cfg.case.to_string(),
            seed: cfg.seed,
            method: format!("{:?} ({})", cfg.algorithm, cfg.popsize),
            evaluations,
            points: non_dominated(points),
            energy: cfg.energy,
        })
    } else {
        let cfg: crate::optimize::config::OptimizeConfig =
            crate::run::config::read_config(dir, "run configuration")?;
        let (points, evaluations) = feasible_points(&dir.join(files::SAMPLES), cfg.energy)?;
        Ok(FrontRun {
            name,
            kind: "optimize",
            case: cfg.case.to_string(),
            seed: cfg.seed,
            method: format!("CMA-ES, restarts {:?}", cfg.restarts),
            evaluations,
            points: non_dominated(points),
            energy: cfg.energy,
        })
    }
}

/// The energy every run of `runs` counts, or the first two that differ (fronts of different
/// energies are not drawn or compared together).
pub(crate) fn common_energy(runs: &[FrontRun]) -> Result<Energy, (&FrontRun, &FrontRun)> {
    let first = &runs[0];
    match runs.iter().find(|r| r.energy != first.energy) {
        Some(other) => Err((first, other)),
        None => Ok(first.energy),
    }
}

/// The hypervolume table: one row per run, and the union of the optimisation runs' archives
/// when there are several (the runs count one energy, [`common_energy`]).
pub(crate) fn table(runs: &[FrontRun]) -> String {
    let energy = runs.first().map_or(Energy::Mechanical, |r| r.energy);
    let mut s = String::new();
    let which = match energy {
        Energy::Mechanical => "",
        Energy::Electrical => " (E: the electrical energy the motors draw)",
    };
    let _ = writeln!(
        s,
        "## Distance–energy fronts\n\nHypervolume in the (|X|, E) plane{which} against (0 m, {} J), larger is better. A front run \
         counts its reported front; an optimisation run the non-dominated set of its feasible samples.\n",
        energy.reference_j()
    );
    let _ = writeln!(
        s,
        "| run | kind | case | seed | search | evaluations | points | max \\|X\\| (m) | hypervolume (m·J) |\n|---|---|---|---|---|---|---|---|---|"
    );
    for r in runs {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {:.3} | {:.2} |",
            r.name,
            r.kind,
            r.case,
            r.seed,
            r.method,
            r.evaluations,
            r.points.len(),
            r.points.iter().map(|p| p.0).fold(0.0, f64::max),
            hypervolume_points(&r.points, energy)
        );
    }
    let opt: Vec<&FrontRun> = runs.iter().filter(|r| r.kind == "optimize").collect();
    if opt.len() > 1 {
        let union = non_dominated(opt.iter().flat_map(|r| r.points.clone()).collect());
        let _ = writeln!(
            s,
            "| union of the {} optimisation runs | optimize | | | | {} | {} | {:.3} | {:.2} |",
            opt.len(),
            opt.iter().map(|r| r.evaluations).sum::<u64>(),
            union.len(),
            union.iter().map(|p| p.0).fold(0.0, f64::max),
            hypervolume_points(&union, energy)
        );
    }
    s
}

/// The fronts drawn together ([`figure`]) as `<stem>.svg` and `.png`.
pub(crate) fn plot(runs: &[FrontRun], stem: &Path) -> Result<(), crate::error::OutputError> {
    crate::plot::write_svg_and_png(&figure(runs), stem)
        .map_err(crate::error::OutputError::plot("the fronts"))?;
    Ok(())
}

/// The fronts of `runs` in one (|X|, E) panel: a front run's as a line with markers, an
/// optimisation run's archive as markers.
pub fn figure(runs: &[FrontRun]) -> Figure {
    let mut panel = Panel::new("non-dominated designs of each run", "|X| (m)", "E (J)");
    for r in runs {
        let style = match r.kind {
            "front" => Style::LineAndMarkers,
            _ => Style::Markers,
        };
        panel = panel.with(Series::new(
            format!("{} ({})", r.name, r.kind),
            style,
            r.points.clone(),
        ));
    }
    Figure::new("distance–energy fronts", 1, vec![panel])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_dominated_keeps_the_trade_off_once() {
        let pts = vec![
            (1.0, 20.0),
            (0.5, 10.0),
            (0.8, 25.0),
            (1.0, 20.0),
            (1.2, 30.0),
        ];
        assert_eq!(
            non_dominated(pts),
            vec![(0.5, 10.0), (1.0, 20.0), (1.2, 30.0)]
        );
    }
}
