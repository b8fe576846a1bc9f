//! `fivebar batch DESIGNS... [--threads N] [--out FILE.csv] [--quiet]`: headless evaluation of
//! many designs in parallel. One result row per design, in input order; a design that cannot be
//! parsed, resolved, built or simulated gets a row with `feasible = false` and the reason, and the
//! batch goes on.
//!
//! Inputs are design files (TOML/JSON) or CSV files with one design per row. CSV columns are the
//! design keys: `l1 l2 l3 z0 K C T l0 alpha0 left.motor left.gear_ratio right.motor
//! right.gear_ratio`, optionally `left.mass_kg left.efficiency left.torque_limit_nm` (same for
//! `right.`) and `name`. The full dotted forms (`legs.l1`, `controller.K`,
//! `actuator.left.motor`) are accepted too; `_` may replace the `.` after `left`/`right`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde_json::{Map, Value};

use super::common;
use crate::design::{ActuatorSource, Design};
use crate::episode::CostWeights;
use crate::error::bad_input;
use crate::evaluate::{evaluate, Evaluation};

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
    /// Weight of distance in the cost, λ1 (λ2 = 1 − λ1).
    #[arg(long, default_value_t = crate::episode::LAMBDA_DISTANCE, allow_negative_numbers = true)]
    pub lambda_distance: f64,
}

/// One input design: its name, where it came from, and the parsed design or why it failed.
#[derive(Debug)]
pub struct Item {
    /// Design name.
    pub name: String,
    /// `file` or `file:row`.
    pub source: String,
    /// The design, or the parse error.
    pub design: Result<Design, String>,
}

/// Result CSV header.
pub const HEADER: &str = "index,name,source,distance_m,energy_j,height_m,steps,start_step,takeoff_step,landing_step,done_step,cost,feasible,reason";

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    if !(0.0..=1.0).contains(&args.lambda_distance) {
        return Err(bad_input(format!(
            "--lambda-distance {} must be in [0, 1]",
            args.lambda_distance
        )));
    }
    if args.threads == Some(0) {
        return Err(bad_input("--threads must be at least 1"));
    }
    if let Some(p) = &args.out {
        common::check_output_file(p, "--out")?;
    }
    let mut items = Vec::new();
    for p in &args.designs {
        items.extend(read_input(p)?);
    }
    let source = common::actuator_source()?;
    let weights = CostWeights {
        lambda_distance: args.lambda_distance,
        ..CostWeights::default()
    };
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::new(items.len() as u64);
        b.set_style(
            ProgressStyle::with_template(
                "{bar:40} {pos}/{len} designs [{elapsed_precise} < {eta}]",
            )
            .expect("valid template"),
        );
        b
    };
    let pool = common::thread_pool(args.threads)?;
    let results: Vec<Evaluation> = pool.install(|| {
        items
            .par_iter()
            .map(|it| {
                let e = evaluate_item(it, source.as_ref(), &weights);
                bar.inc(1);
                e
            })
            .collect()
    });
    bar.finish_and_clear();
    let text = to_csv(&items, &results);
    match &args.out {
        Some(p) => crate::fsutil::write_atomic_str(p, &text)
            .with_context(|| format!("cannot write {}", p.display()))?,
        None => print!("{text}"),
    }
    let failed = results.iter().filter(|r| !r.feasible).count();
    if !args.quiet {
        eprintln!(
            "{} designs evaluated, {} feasible, {} infeasible",
            results.len(),
            results.len() - failed,
            failed
        );
    }
    Ok(())
}

fn evaluate_item(it: &Item, source: &dyn ActuatorSource, weights: &CostWeights) -> Evaluation {
    let design = match &it.design {
        Ok(d) => d,
        Err(e) => return Evaluation::failed(e.clone()),
    };
    match design.resolve(source) {
        Ok(r) => evaluate(&it.name, &r, weights, None),
        Err(e) => Evaluation::failed(e.to_string()),
    }
}

/// The result rows as CSV (full-precision numbers, so they compare exactly with `evaluate --json`).
pub fn to_csv(items: &[Item], results: &[Evaluation]) -> String {
    let mut s = String::new();
    s.push_str(HEADER);
    s.push('\n');
    for (i, (it, r)) in items.iter().zip(results).enumerate() {
        let _ = writeln!(
            s,
            "{i},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            csv_field(&it.name),
            csv_field(&it.source),
            r.distance_m,
            r.energy_j,
            r.height_m,
            r.steps,
            r.start_step,
            r.takeoff_step,
            r.landing_step,
            r.done_step,
            r.cost,
            r.feasible,
            csv_field(&r.reason)
        );
    }
    s
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Read one input: a design file, or a CSV of designs. A missing or unreadable file is bad
/// input; a design that does not parse becomes an item with its error.
pub fn read_input(path: &Path) -> anyhow::Result<Vec<Item>> {
    if !path.is_file() {
        return Err(bad_input(format!("{}: no such file", path.display())));
    }
    let is_csv = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    if !is_csv {
        return Ok(vec![Item {
            name: common::design_name(path),
            source: path.display().to_string(),
            design: Design::from_file(path).map_err(|e| e.to_string()),
        }]);
    }
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| bad_input(format!("{}: {e}", path.display())))?;
    let headers: Vec<String> = reader
        .headers()
        .map_err(|e| bad_input(format!("{}: {e}", path.display())))?
        .iter()
        .map(str::to_string)
        .collect();
    let stem = common::design_name(path);
    let mut items = Vec::new();
    for (row, rec) in reader.records().enumerate() {
        let line = row + 2;
        let source = format!("{}:{line}", path.display());
        let parsed = rec
            .map_err(|e| e.to_string())
            .and_then(|rec| design_from_row(&headers, &rec));
        let (name, design) = match parsed {
            Ok((name, d)) => (name.unwrap_or_else(|| format!("{stem}-{}", row + 1)), Ok(d)),
            Err(e) => (format!("{stem}-{}", row + 1), Err(format!("{source}: {e}"))),
        };
        items.push(Item {
            name,
            source,
            design,
        });
    }
    Ok(items)
}

/// Map a CSV header to (section path, key).
fn column_key(h: &str) -> Option<(Vec<&'static str>, String)> {
    let h = h.trim();
    let h = h
        .strip_prefix("legs.")
        .or_else(|| h.strip_prefix("controller."))
        .or_else(|| h.strip_prefix("actuator."))
        .unwrap_or(h);
    match h {
        "l1" | "l2" | "l3" | "z0" => Some((vec!["legs"], h.to_string())),
        "K" | "C" | "T" | "l0" | "alpha0" => Some((vec!["controller"], h.to_string())),
        _ => {
            for side in ["left", "right"] {
                let rest = h
                    .strip_prefix(side)
                    .and_then(|r| r.strip_prefix('.').or_else(|| r.strip_prefix('_')));
                if let Some(k) = rest {
                    let s: &'static str = if side == "left" { "left" } else { "right" };
                    return Some((vec!["actuator", s], k.to_string()));
                }
            }
            None
        }
    }
}

fn design_from_row(
    headers: &[String],
    rec: &csv::StringRecord,
) -> Result<(Option<String>, Design), String> {
    let mut root = Map::new();
    let mut name = None;
    for (h, v) in headers.iter().zip(rec.iter()) {
        if h == "name" {
            if !v.is_empty() {
                name = Some(v.to_string());
            }
            continue;
        }
        if v.is_empty() {
            continue;
        }
        let (path, key) = column_key(h).ok_or_else(|| format!("unknown column '{h}'"))?;
        let value = if key == "motor" {
            Value::String(v.to_string())
        } else {
            let x: f64 = v
                .parse()
                .map_err(|_| format!("column '{h}': '{v}' is not a number"))?;
            // JSON has no NaN/inf: reject them here with the column named.
            if !x.is_finite() {
                return Err(format!("column '{h}': {v} is not a finite number"));
            }
            Value::from(x)
        };
        let mut table = &mut root;
        for p in path {
            table = table
                .entry(p)
                .or_insert_with(|| Value::Object(Map::new()))
                .as_object_mut()
                .expect("sections are objects");
        }
        table.insert(key, value);
    }
    let design =
        Design::from_json_str(&Value::Object(root).to_string()).map_err(|e| e.to_string())?;
    Ok((name, design))
}
