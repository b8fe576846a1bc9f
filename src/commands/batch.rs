//! `fivebar batch DESIGNS... [--threads N] [--out FILE.csv] [--quiet]`: headless evaluation of
//! many designs in parallel. One result row per design, in input order; a design that cannot be
//! parsed, resolved, built or simulated gets a row with `feasible = false` and the reason, and the
//! batch goes on.
//!
//! Inputs are design files (TOML/JSON) or CSV files with one design per row. CSV columns are the
//! design keys: `l1 l2 l3 z0 K C T l0 alpha0 left.motor left.gear_ratio right.motor
//! right.gear_ratio`, optionally `left.mass_kg left.efficiency left.torque_limit_nm` (same for
//! `right.`) and `name`. The full dotted forms (`legs.l1`, `controller.K`,
//! `actuator.left.motor`) are accepted too, with the key's own section only; `_` may replace
//! the `.` after `left`/`right`. An empty cell is an absent value. The header is checked once:
//! an unknown column, two columns for the same value, a missing required column, a missing
//! header or no data row is bad input (exit code 2); a bad row is a failed row, named by its
//! line in the file.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use super::common;
use crate::design::{ActuatorSource, ActuatorSpec, Actuators, ControllerGains, Design, Legs};
use crate::episode::CostWeights;
use crate::error::bad_input;
use crate::evaluate::{evaluate, Evaluation};
use crate::motors::{Motor, UnknownMotor};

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
    let display = path.display();
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| bad_input(format!("{display}: {e}")))?;
    let headers = reader
        .headers()
        .map_err(|e| bad_input(format!("{display}: {e}")))?
        .clone();
    let columns = check_header(&headers).map_err(|e| bad_input(format!("{display}: {e}")))?;
    let stem = common::design_name(path);
    let mut items = Vec::new();
    for (row, rec) in reader.records().enumerate() {
        // The record's own line (a quoted field may span lines); row + 2 only if it has none.
        let line = match &rec {
            Ok(r) => r.position(),
            Err(e) => e.position(),
        }
        .map_or(row as u64 + 2, csv::Position::line);
        let source = format!("{display}:{line}");
        let parsed = rec
            .map_err(|e| record_error(&e))
            .and_then(|rec| design_from_row(&columns, &rec));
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
    if items.is_empty() {
        return Err(bad_input(format!(
            "{display}: no designs: the header is not followed by any data row"
        )));
    }
    Ok(items)
}

/// The design values a CSV column can hold, by full dotted name (the design file's keys).
const FIELDS: [&str; 19] = [
    "legs.l1",
    "legs.l2",
    "legs.l3",
    "legs.z0",
    "controller.K",
    "controller.C",
    "controller.T",
    "controller.l0",
    "controller.alpha0",
    "actuator.left.motor",
    "actuator.left.gear_ratio",
    "actuator.left.mass_kg",
    "actuator.left.efficiency",
    "actuator.left.torque_limit_nm",
    "actuator.right.motor",
    "actuator.right.gear_ratio",
    "actuator.right.mass_kg",
    "actuator.right.efficiency",
    "actuator.right.torque_limit_nm",
];

/// The optional fields: a column may be missing or a cell empty.
const OPTIONAL: [&str; 6] = [
    "actuator.left.mass_kg",
    "actuator.left.efficiency",
    "actuator.left.torque_limit_nm",
    "actuator.right.mass_kg",
    "actuator.right.efficiency",
    "actuator.right.torque_limit_nm",
];

/// The column name `name`, or the field a header names: the full dotted name (`legs.l1`,
/// `actuator.left.motor`), the key without its section (`l1`, `left.motor`), and for the
/// actuators either with `_` after the side (`left_motor`, `actuator.left_motor`). A key under
/// the wrong section (`legs.K`, `controller.l1`) names nothing.
fn column_field(h: &str) -> Option<&'static str> {
    if h == "name" {
        return Some("name");
    }
    FIELDS.into_iter().find(|f| {
        let (section, short) = f.split_once('.').expect("dotted");
        if h == *f || h == short {
            return true;
        }
        let underscored = short.replacen('.', "_", 1);
        section == "actuator" && (h == underscored || h == format!("actuator.{underscored}"))
    })
}

/// One CSV column: the header as written and the field it holds.
struct Column {
    header: String,
    field: &'static str,
}

/// Check the header once: every column names a field (or `name`), no field twice, and every
/// required field has a column.
fn check_header(headers: &csv::StringRecord) -> Result<Vec<Column>, String> {
    if headers.iter().all(str::is_empty) {
        return Err("no header row: the first line must name the columns (l1, l2, l3, z0, K, C, T, l0, alpha0, left.motor, left.gear_ratio, right.motor, right.gear_ratio, ...)".into());
    }
    let mut columns: Vec<Column> = Vec::new();
    for h in headers {
        let field = column_field(h).ok_or_else(|| {
            let hint = if h.parse::<f64>().is_ok() {
                "; is the header row missing? The first line must name the columns"
            } else {
                ""
            };
            format!(
                "unknown column '{h}' (columns are name, l1, l2, l3, z0, K, C, T, l0, alpha0 and left./right. motor, gear_ratio, mass_kg, efficiency, torque_limit_nm{hint})"
            )
        })?;
        if let Some(c) = columns.iter().find(|c| c.field == field) {
            return Err(format!(
                "columns '{}' and '{h}' both give {field}",
                c.header
            ));
        }
        columns.push(Column {
            header: h.to_string(),
            field,
        });
    }
    if let Some(f) = FIELDS
        .iter()
        .find(|f| !OPTIONAL.contains(f) && columns.iter().all(|c| c.field != **f))
    {
        return Err(format!("no column for {f}"));
    }
    Ok(columns)
}

/// A record the CSV reader could not read, in one line without the reader's own position.
fn record_error(e: &csv::Error) -> String {
    match e.kind() {
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => format!("{len} fields, but the header has {expected_len}"),
        csv::ErrorKind::Utf8 { .. } => "not valid UTF-8".into(),
        _ => e.to_string(),
    }
}

/// The design of one row; an empty cell is an absent value.
fn design_from_row(
    columns: &[Column],
    rec: &csv::StringRecord,
) -> Result<(Option<String>, Design), String> {
    let cell = |field: &str| {
        columns
            .iter()
            .zip(rec.iter())
            .find(|(c, v)| c.field == field && !v.is_empty())
            .map(|(c, v)| (c.header.as_str(), v))
    };
    let number = |field: &str| -> Result<Option<f64>, String> {
        cell(field)
            .map(|(h, v)| {
                v.parse::<f64>()
                    .map_err(|_| format!("column '{h}': '{v}' is not a number"))
            })
            .transpose()
    };
    let required = |field: &str| number(field)?.ok_or_else(|| format!("no value for {field}"));
    let actuator = |side: &str| -> Result<ActuatorSpec, String> {
        let field = format!("actuator.{side}.motor");
        let (h, code) = cell(&field).ok_or_else(|| format!("no value for {field}"))?;
        let motor: Motor = code
            .parse()
            .map_err(|e: UnknownMotor| format!("column '{h}': {e}"))?;
        Ok(ActuatorSpec {
            motor,
            gear_ratio: required(&format!("actuator.{side}.gear_ratio"))?,
            mass_kg: number(&format!("actuator.{side}.mass_kg"))?,
            efficiency: number(&format!("actuator.{side}.efficiency"))?,
            torque_limit_nm: number(&format!("actuator.{side}.torque_limit_nm"))?,
        })
    };
    let design = Design {
        legs: Legs {
            l1: required("legs.l1")?,
            l2: required("legs.l2")?,
            l3: required("legs.l3")?,
            z0: required("legs.z0")?,
        },
        controller: ControllerGains {
            k: required("controller.K")?,
            c: required("controller.C")?,
            t: required("controller.T")?,
            l0: required("controller.l0")?,
            alpha0: required("controller.alpha0")?,
        },
        actuator: Actuators {
            left: actuator("left")?,
            right: actuator("right")?,
        },
    };
    design.validate().map_err(|e| e.to_string())?;
    Ok((cell("name").map(|(_, v)| v.to_string()), design))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_name_fields_in_their_own_section_only() {
        for (h, f) in [
            ("l1", "legs.l1"),
            ("legs.l1", "legs.l1"),
            ("K", "controller.K"),
            ("controller.K", "controller.K"),
            ("left.motor", "actuator.left.motor"),
            ("left_motor", "actuator.left.motor"),
            ("actuator.right.gear_ratio", "actuator.right.gear_ratio"),
            ("actuator.right_mass_kg", "actuator.right.mass_kg"),
            ("name", "name"),
        ] {
            assert_eq!(column_field(h), Some(f), "{h}");
        }
        for h in [
            "legs.K",
            "controller.l1",
            "actuator.l1",
            "legs.left.motor",
            "left.l1",
            "left.foo",
            "right",
            "",
        ] {
            assert_eq!(column_field(h), None, "{h}");
        }
    }

    #[test]
    fn header_errors_name_the_column() {
        let check = |cols: &[&str]| check_header(&csv::StringRecord::from(cols.to_vec()));
        let full = [
            "l1",
            "l2",
            "l3",
            "z0",
            "K",
            "C",
            "T",
            "l0",
            "alpha0",
            "left.motor",
            "left.gear_ratio",
            "right.motor",
            "right.gear_ratio",
        ];
        assert_eq!(check(&full).unwrap().len(), 13);
        let mut dup = full.to_vec();
        dup.push("legs.l2");
        assert_eq!(
            check(&dup).err().unwrap(),
            "columns 'l2' and 'legs.l2' both give legs.l2"
        );
        assert_eq!(check(&full[1..]).err().unwrap(), "no column for legs.l1");
        assert!(check(&[]).err().unwrap().starts_with("no header row"));
    }
}
