//! The outputs of a Stage-1 run (`fivebar actuators`): the per-type CSVs, the selection table
//! as CSV and JSON, the resolved configuration, the per-motor summary, and the mass and
//! efficiency plots drawn from the CSV files as written.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::brute_force::{per_type_csv, TypeSweep};
use super::gearbox::GearboxType;
use super::table::selected_segments;
use super::table::{ActuatorTable, BuildConfig, TableRow};
use crate::error::OutputError;
use crate::fsutil::{write_atomic, write_output};
use crate::plot::Figure;

/// The resolved configuration of one run, as `config.json` records it.
#[derive(Debug, Clone, Serialize)]
pub struct Config {
    /// What to build.
    pub build: BuildConfig,
    /// Output directory.
    pub out: PathBuf,
    /// Suppress progress and timing output.
    pub quiet: bool,
}

/// The items of `all` that `names` name (parsed with `FromStr`; duplicates dropped), in the order
/// of `all` whatever the order of `names` (motor index; SSPG, CPG, WPG); no names: all of them.
/// The error is the parser's message for the first name it refuses.
pub fn pick<T>(names: &[String], all: &[T]) -> Result<Vec<T>, String>
where
    T: std::str::FromStr + Copy + PartialEq,
    T::Err: std::fmt::Display,
{
    if names.is_empty() {
        return Ok(all.to_vec());
    }
    let chosen = names
        .iter()
        .map(|s| s.parse::<T>().map_err(|e| e.to_string()))
        .collect::<Result<Vec<T>, String>>()?;
    Ok(all.iter().copied().filter(|a| chosen.contains(a)).collect())
}

/// What a run did: the sweeps, the selection and the compute time.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    /// Every (motor, type) sweep.
    pub sweeps: Vec<TypeSweep>,
    /// The selection over the grid.
    pub rows: Vec<TableRow>,
    /// Wall time of the sweeps and the selection \[s\].
    pub compute_s: f64,
}

/// Run Stage 1 as `cfg` says (`progress` is called after each sweep) and write every output
/// into `cfg.out` (checked writable beforehand).
pub fn run(
    cfg: &Config,
    progress: &(dyn Fn(&TypeSweep) + Sync),
) -> Result<RunOutcome, OutputError> {
    let start = std::time::Instant::now();
    let sweeps = super::table::run_sweeps(&cfg.build, progress);
    let rows = super::table::select_all(&cfg.build, &sweeps);
    let compute_s = start.elapsed().as_secs_f64();
    write_outputs(&cfg.out, cfg, &sweeps, &rows)?;
    write_plots(&cfg.out, &cfg.build)?;
    Ok(RunOutcome {
        sweeps,
        rows,
        compute_s,
    })
}

/// The timing line of a run on `threads` threads that took `total_s` with its outputs: the
/// compute time, and per gearbox type the sweep times summed over motors.
pub fn timing(build: &BuildConfig, outcome: &RunOutcome, threads: usize, total_s: f64) -> String {
    let per_type: Vec<String> = build
        .gearboxes
        .iter()
        .map(|&g| {
            let t: f64 = outcome
                .sweeps
                .iter()
                .filter(|s| s.gearbox == g)
                .map(|s| s.elapsed_s)
                .sum();
            format!("{g} {t:.2} s")
        })
        .collect();
    format!(
        "timing: sweeps + selection {:.2} s wall on {threads} threads (per type, summed over \
         motors: {}); total {total_s:.2} s with output",
        outcome.compute_s,
        per_type.join(", ")
    )
}

fn write(path: &Path, text: &str) -> Result<(), OutputError> {
    write_output(path, text)
}

fn format_error(e: impl std::fmt::Display) -> OutputError {
    OutputError::Model(format!("cannot format the actuator table: {e}"))
}

/// Write the per-type CSVs, `actuator_table.csv`/`.json` and `config.json` (the resolved
/// configuration `config`) into `out`.
pub(crate) fn write_outputs(
    out: &Path,
    config: &impl Serialize,
    sweeps: &[TypeSweep],
    rows: &[TableRow],
) -> Result<(), OutputError> {
    for s in sweeps {
        let path = out.join(format!("{}_{}.csv", s.gearbox, s.motor));
        write(&path, &per_type_csv(s))?;
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(format_error)?;
    }
    let bytes = w.into_inner().map_err(format_error)?;
    let path = out.join("actuator_table.csv");
    write_atomic(&path, &bytes).map_err(|source| OutputError::Write {
        path: path.clone(),
        source,
    })?;
    let json = serde_json::to_string_pretty(rows).map_err(format_error)?;
    write(&out.join("actuator_table.json"), &json)?;
    let config = serde_json::to_string_pretty(config).map_err(format_error)?;
    write(&out.join("config.json"), &config)?;
    Ok(())
}

fn fmt_range(lo: f64, hi: f64) -> String {
    if lo == hi {
        format!("{lo:.1}")
    } else {
        format!("{lo:.1}–{hi:.1}")
    }
}

/// The per-motor summary: each type's feasible range and sweep, the selected segments, and the
/// targets without a design.
pub fn summary(build: &BuildConfig, sweeps: &[TypeSweep], rows: &[TableRow]) -> String {
    let mut out = String::new();
    let table = ActuatorTable::from_rows(rows.to_vec());
    for &m in &build.motors {
        let _ = writeln!(out, "{m}:");
        for s in sweeps.iter().filter(|s| s.motor == m) {
            let feasible = match s.feasible_ratio_range {
                Some((lo, hi)) => format!("GR {lo:.3}–{hi:.3}"),
                None => "none".into(),
            };
            let swept = match (s.rows.first(), s.rows.last()) {
                (Some(a), Some(b)) => format!(
                    "{} rows for targets {}",
                    s.rows.len(),
                    fmt_range(a.target, b.target)
                ),
                _ => "no rows".into(),
            };
            let _ = writeln!(
                out,
                "  {:<4} feasible {feasible} ({} designs); sweep: {swept}",
                s.gearbox.code(),
                s.feasible_count
            );
        }
        let mine: Vec<&TableRow> = table.motor_rows(m).collect();
        let segs = selected_segments(&mine, build.grid.step);
        for &g in &build.gearboxes {
            let list: Vec<String> = segs
                .iter()
                .filter(|s| s.0 == g)
                .map(|&(_, a, b)| fmt_range(a, b))
                .collect();
            if !list.is_empty() {
                let _ = writeln!(out, "  selected {:<4} at {}", g.code(), list.join(", "));
            }
        }
        let have: Vec<f64> = mine.iter().map(|r| r.target_ratio).collect();
        let missing: Vec<String> = build
            .grid
            .targets()
            .into_iter()
            .filter(|t| !have.contains(t))
            .map(|t| format!("{t:.1}"))
            .collect();
        if !missing.is_empty() {
            let _ = writeln!(out, "  no design within 0.1 at {}", missing.join(", "));
        }
    }
    out
}

/// The plots of [`figures`], each written as `<name>.svg` and `<name>.png` in `out`.
pub(crate) fn write_plots(out: &Path, build: &BuildConfig) -> Result<(), OutputError> {
    for (stem, fig) in figures(out, build)? {
        let (name, m) = stem.split_once('_').unwrap_or((&stem, ""));
        crate::plot::write_svg_and_png(&fig, &out.join(&stem))
            .map_err(OutputError::plot(&format!("the {name} plot of {m}")))?;
    }
    Ok(())
}

/// Per-motor plots of actuator mass and efficiency against gear ratio (one curve per gearbox
/// type, the selection drawn on top), read back from the CSV files `build` wrote in `out`, each
/// with its file name without extension (`mass_<motor>`, `efficiency_<motor>`).
pub fn figures(out: &Path, build: &BuildConfig) -> Result<Vec<(String, Figure)>, OutputError> {
    use crate::plot::{Panel, Series, Style};
    let mut figures = Vec::new();
    let (th, trows) = read_back(&out.join("actuator_table.csv"))?;
    for &m in &build.motors {
        // Per type: (gear ratio, mass, efficiency) points.
        type Points = Vec<(f64, f64, f64)>;
        let mut per_type: Vec<(GearboxType, Points)> = Vec::new();
        for &g in &build.gearboxes {
            let (h, rows) = read_back(&out.join(format!("{g}_{m}.csv")))?;
            let mut pts: Vec<(f64, f64, f64)> = rows
                .iter()
                .map(|r| {
                    Ok((
                        col(&h, r, "gearRatio")?,
                        col(&h, r, "mass")?,
                        col(&h, r, "eff")?,
                    ))
                })
                .collect::<Result<_, OutputError>>()?;
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            pts.dedup_by(|a, b| a.0 == b.0);
            per_type.push((g, pts));
        }
        let mut selected: Vec<(f64, f64, f64)> = Vec::new();
        for r in &trows {
            if r[idx(&th, "motor")?] == m.code() {
                selected.push((
                    col(&th, r, "actual_ratio")?,
                    col(&th, r, "mass_kg")?,
                    col(&th, r, "efficiency")?,
                ));
            }
        }
        for (name, what, pick) in [
            ("mass", "actuator mass (kg)", 1usize),
            ("efficiency", "gearbox efficiency (-)", 2usize),
        ] {
            let get = |p: &(f64, f64, f64)| (p.0, if pick == 1 { p.1 } else { p.2 });
            let mut panel = Panel::new(
                format!("{m}: {what} of the best design per type"),
                "gear ratio (-)",
                what,
            );
            for (g, pts) in &per_type {
                panel = panel.with(Series::new(
                    g.code(),
                    Style::LineAndMarkers,
                    pts.iter().map(get).collect(),
                ));
            }
            panel = panel.with(Series::new(
                format!("selected ({} rule)", build.selection),
                Style::Highlight,
                selected.iter().map(get).collect(),
            ));
            let fig = Figure::new(
                format!("Stage 1, {m}: {name} against gear ratio"),
                1,
                vec![panel],
            );
            figures.push((format!("{name}_{m}"), fig));
        }
    }
    Ok(figures)
}

type Csv = (Vec<String>, Vec<Vec<String>>);

fn read_back(path: &Path) -> Result<Csv, OutputError> {
    let err = |e: csv::Error| OutputError::read(path, e);
    let mut r = csv::Reader::from_path(path).map_err(err)?;
    let header = r.headers().map_err(err)?.iter().map(String::from).collect();
    let mut rows = Vec::new();
    for rec in r.records() {
        rows.push(rec.map_err(err)?.iter().map(String::from).collect());
    }
    Ok((header, rows))
}

fn idx(header: &[String], name: &str) -> Result<usize, OutputError> {
    header
        .iter()
        .position(|h| h == name)
        .ok_or_else(|| OutputError::Model(format!("column {name} missing")))
}

fn col(header: &[String], row: &[String], name: &str) -> Result<f64, OutputError> {
    let s = &row[idx(header, name)?];
    s.parse()
        .map_err(|_| OutputError::Model(format!("column {name}: not a number: {s}")))
}
