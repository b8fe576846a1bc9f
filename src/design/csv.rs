//! Designs as CSV rows (`fivebar batch`): one design per row, the columns named by the design
//! keys: `l1 l2 l3 z0 K C T l0 alpha0 left.motor left.gear_ratio right.motor right.gear_ratio`,
//! optionally `left.mass_kg left.efficiency left.torque_limit_nm left.supply_voltage_v
//! left.resistance_ohm left.current_limit_a left.rotor_inertia_kgm2
//! left.reflected_inertia_kgm2` (the same for `right.`) and
//! `name`. The full dotted forms (`legs.l1`, `controller.K`, `actuator.left.motor`) are accepted
//! too, with the key's own section only; `_` may replace the `.` after `left`/`right`. An empty
//! cell is an absent value.
//!
//! The header is checked once: an unknown column, two columns for the same value, a missing
//! required column, a missing header or no data row is an error of the whole file
//! ([`CsvError`]). A row that does not give a valid design is a [`Row`] with its reason, named by
//! its line in the file, so that a batch can record it and go on.

use std::path::Path;

use std::sync::OnceLock;

use super::{ActuatorSpec, Actuators, ControllerParams, Design, Legs};
use crate::controller::{controller_named, default_controller, CONTROLLERS};
use crate::motors::{Motor, UnknownMotor};

/// A designs CSV that cannot be read as a whole.
#[derive(Debug, thiserror::Error)]
pub enum CsvError {
    /// The file cannot be opened or its header read.
    #[error("{path}: {message}")]
    Read { path: String, message: String },
    /// The header does not name the design's columns.
    #[error("{path}: {message}")]
    Header { path: String, message: String },
    /// The header is not followed by any row.
    #[error("{path}: no designs: the header is not followed by any data row")]
    NoRows { path: String },
}

/// One data row.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The line of the file the record starts on (a quoted field may span lines).
    pub line: u64,
    /// Where the row came from, as messages name it: `file:line`, or `origin[k]` for a table of
    /// cells (k from 0, as the caller's list or DataFrame counts).
    pub source: String,
    /// The `name` cell, if given (kept for rows that fail to parse, too).
    pub name: Option<String>,
    /// The design, or why the row gives none (the reason starts with `file:line: `).
    pub design: Result<Design, String>,
}

/// Read every row of a designs CSV.
pub(crate) fn read(path: &Path) -> Result<Vec<Row>, CsvError> {
    let display = path.display().to_string();
    let reader = ::csv::ReaderBuilder::new()
        .trim(::csv::Trim::All)
        .from_path(path)
        .map_err(|e| CsvError::Read {
            path: display.clone(),
            message: e.to_string(),
        })?;
    read_rows(reader, display)
}

/// Read designs given as a header and rows of cells (the Python module's tables), as a CSV file
/// with those cells would be read: the cells trimmed, the header checked once; row k is
/// `origin[k]` in its messages (never a line of a file the caller did not write).
pub fn read_cells(
    header: &[String],
    cells: &[Vec<String>],
    origin: &str,
) -> Result<Vec<Row>, CsvError> {
    let trimmed = |v: &[String]| v.iter().map(|c| c.trim()).collect::<::csv::StringRecord>();
    let records = cells.iter().enumerate().map(|(k, r)| {
        let line = k as u64 + 2;
        let rec = if r.len() == header.len() {
            Ok(trimmed(r))
        } else {
            Err(format!(
                "{} fields, but the header has {}",
                r.len(),
                header.len()
            ))
        };
        (line, rec)
    });
    rows_of(&trimmed(header), records, origin.to_string(), &|_, k| {
        format!("{origin}[{k}]")
    })
}

fn read_rows<R: std::io::Read>(
    mut reader: ::csv::Reader<R>,
    display: String,
) -> Result<Vec<Row>, CsvError> {
    let headers = reader
        .headers()
        .map_err(|e| CsvError::Read {
            path: display.clone(),
            message: e.to_string(),
        })?
        .clone();
    let records = reader.into_records().enumerate().map(|(k, rec)| {
        // The record's own line; k + 2 (header, 1-based) only if the reader gives none.
        let line = match &rec {
            Ok(r) => r.position(),
            Err(e) => e.position(),
        }
        .map_or(k as u64 + 2, ::csv::Position::line);
        (line, rec.map_err(|e| record_error(&e)))
    });
    let file = display.clone();
    rows_of(&headers, records, display, &|line, _| {
        format!("{file}:{line}")
    })
}

/// The rows of `records` (each with its line) under `headers`, checked once; `source` names
/// the row of a line and index.
fn rows_of(
    headers: &::csv::StringRecord,
    records: impl Iterator<Item = (u64, Result<::csv::StringRecord, String>)>,
    display: String,
    source: &dyn Fn(u64, usize) -> String,
) -> Result<Vec<Row>, CsvError> {
    let columns = check_header(headers).map_err(|message| CsvError::Header {
        path: display.clone(),
        message,
    })?;
    let rows: Vec<Row> = records
        .enumerate()
        .map(|(k, (line, rec))| {
            let (name, design) = match rec {
                Ok(rec) => (row_name(&columns, &rec), design_from_row(&columns, &rec)),
                Err(e) => (None, Err(e)),
            };
            let source = source(line, k);
            Row {
                line,
                name,
                design: design.map_err(|e| format!("{source}: {e}")),
                source,
            }
        })
        .collect();
    if rows.is_empty() {
        return Err(CsvError::NoRows { path: display });
    }
    Ok(rows)
}

/// The design values a CSV column can hold, by full dotted name (the design file's keys): the
/// legs, `controller.kind` and every registered controller's parameters
/// ([`crate::controller::CONTROLLERS`]), and the actuators.
fn fields() -> &'static [String] {
    static FIELDS: OnceLock<Vec<String>> = OnceLock::new();
    FIELDS.get_or_init(|| {
        let mut f: Vec<String> = ["legs.l1", "legs.l2", "legs.l3", "legs.z0"]
            .map(String::from)
            .to_vec();
        f.push(KIND.to_string());
        for c in CONTROLLERS {
            for p in c.params() {
                let k = format!("controller.{}", p.key);
                if !f.contains(&k) {
                    f.push(k);
                }
            }
        }
        for side in ["left", "right"] {
            for key in ACTUATOR_KEYS {
                f.push(format!("actuator.{side}.{key}"));
            }
        }
        f
    })
}

/// The field naming a row's controller (optional: the default controller without it).
const KIND: &str = "controller.kind";

/// The keys of an actuator.
const ACTUATOR_KEYS: [&str; 10] = [
    "motor",
    "gear_ratio",
    "mass_kg",
    "efficiency",
    "torque_limit_nm",
    "supply_voltage_v",
    "resistance_ohm",
    "current_limit_a",
    "rotor_inertia_kgm2",
    "reflected_inertia_kgm2",
];

/// Whether a field must have a column: the legs, the default controller's parameters (unless a
/// `controller.kind` column names each row's controller) and each actuator's motor and gear
/// ratio.
fn required_field(f: &str, has_kind: bool) -> bool {
    if let Some(key) = f.strip_prefix("controller.") {
        return !has_kind && default_controller().params().iter().any(|p| p.key == key);
    }
    match f.strip_prefix("actuator.") {
        Some(key) => key.ends_with(".motor") || key.ends_with(".gear_ratio"),
        None => f != KIND,
    }
}

/// The short column names, for messages: `l1, l2, l3, z0, K, C, T, l0, alpha0`.
fn short_names() -> String {
    fields()
        .iter()
        .filter(|f| !f.starts_with("actuator.") && f.as_str() != KIND)
        .map(|f| {
            f.split_once('.')
                .expect("every design field is named section.key")
                .1
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The column name `name`, or the field a header names: the full dotted name (`legs.l1`,
/// `actuator.left.motor`), the key without its section (`l1`, `left.motor`), and for the
/// actuators either with `_` after the side (`left_motor`, `actuator.left_motor`). A key under
/// the wrong section (`legs.K`, `controller.l1`) names nothing.
fn column_field(h: &str) -> Option<&'static str> {
    if h == "name" {
        return Some("name");
    }
    fields().iter().map(String::as_str).find(|f| {
        let (section, short) = f
            .split_once('.')
            .expect("every design field is named section.key");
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
fn check_header(headers: &::csv::StringRecord) -> Result<Vec<Column>, String> {
    if headers.iter().all(str::is_empty) {
        return Err(format!("no header row: the first line must name the columns ({}, left.motor, left.gear_ratio, right.motor, right.gear_ratio, ...)", short_names()));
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
                "unknown column '{h}' (columns are name, {} and left./right. motor, gear_ratio, mass_kg, efficiency, torque_limit_nm, supply_voltage_v, resistance_ohm, current_limit_a, rotor_inertia_kgm2, reflected_inertia_kgm2{hint})",
                short_names()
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
    let has_kind = columns.iter().any(|c| c.field == KIND);
    if let Some(f) = fields()
        .iter()
        .find(|f| required_field(f, has_kind) && columns.iter().all(|c| c.field != f.as_str()))
    {
        return Err(format!("no column for {f}"));
    }
    Ok(columns)
}

/// A record the CSV reader could not read, in one line without the reader's own position.
fn record_error(e: &::csv::Error) -> String {
    match e.kind() {
        ::csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => format!("{len} fields, but the header has {expected_len}"),
        ::csv::ErrorKind::Utf8 { .. } => "not valid UTF-8".into(),
        _ => e.to_string(),
    }
}

/// The design of one row; an empty cell is an absent value.
fn design_from_row(columns: &[Column], rec: &::csv::StringRecord) -> Result<Design, String> {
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
            supply_voltage_v: number(&format!("actuator.{side}.supply_voltage_v"))?,
            resistance_ohm: number(&format!("actuator.{side}.resistance_ohm"))?,
            current_limit_a: number(&format!("actuator.{side}.current_limit_a"))?,
            rotor_inertia_kgm2: number(&format!("actuator.{side}.rotor_inertia_kgm2"))?,
            reflected_inertia_kgm2: number(&format!("actuator.{side}.reflected_inertia_kgm2"))?,
        })
    };
    let design = Design {
        legs: Legs {
            l1: required("legs.l1")?,
            l2: required("legs.l2")?,
            l3: required("legs.l3")?,
            z0: required("legs.z0")?,
        },
        controller: {
            let kind = match cell(KIND) {
                None => default_controller(),
                Some((h, name)) => controller_named(name, CONTROLLERS).ok_or_else(|| {
                    format!(
                        "column '{h}': unknown controller `{name}` (expected one of {})",
                        CONTROLLERS
                            .iter()
                            .map(|c| c.name())
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                })?,
            };
            // A value for another controller's parameter is a mistake, not a default.
            if let Some((c, _)) = columns.iter().zip(rec.iter()).find(|(c, v)| {
                c.field.strip_prefix("controller.").is_some_and(|k| {
                    c.field != KIND && !v.is_empty() && kind.params().iter().all(|p| p.key != k)
                })
            }) {
                return Err(format!(
                    "column '{}' is not a parameter of the {} controller",
                    c.header,
                    kind.name()
                ));
            }
            let values = kind
                .params()
                .iter()
                .map(|p| required(&format!("controller.{}", p.key)))
                .collect::<Result<Vec<f64>, String>>()?;
            ControllerParams::new(kind, values)
        },
        actuator: Actuators {
            left: actuator("left")?,
            right: actuator("right")?,
        },
    };
    design.validate().map_err(|e| e.to_string())?;
    Ok(design)
}

/// The `name` cell of a row, if the file has that column and the cell is not empty.
fn row_name(columns: &[Column], rec: &::csv::StringRecord) -> Option<String> {
    columns
        .iter()
        .zip(rec.iter())
        .find(|(c, v)| c.field == "name" && !v.is_empty())
        .map(|(_, v)| v.to_string())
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
        let check = |cols: &[&str]| check_header(&::csv::StringRecord::from(cols.to_vec()));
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

    #[test]
    fn cells_read_as_the_file_with_those_cells() {
        let header = "name,l1,l2,l3,z0,K,C,T,l0,alpha0,left.motor,left.gear_ratio,right.motor,right.gear_ratio";
        let good = "a,0.12,0.2,0.12,0.25,300,5,0.1,0.2,0.5, U8 ,6,U10,7";
        let bad = "b,0.12,0.2,x,0.25,300,5,0.1,0.2,0.5,U8,6,U10,7";
        let short = "c,0.12";
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("d.csv");
        std::fs::write(&path, format!("{header}\n{good}\n{bad}\n{short}\n")).unwrap();
        let from_file = read(&path).unwrap();
        let split = |l: &str| l.split(',').map(String::from).collect::<Vec<_>>();
        let cells = [good, bad, short].map(split).to_vec();
        let got = read_cells(&split(header), &cells, "designs").unwrap();
        // The same rows, named by their index in the caller's table rather than a file's line.
        let file = path.display().to_string();
        for (k, (a, b)) in got.iter().zip(&from_file).enumerate() {
            assert_eq!((a.line, &a.name), (b.line, &b.name));
            assert_eq!(a.source, format!("designs[{k}]"));
            assert_eq!(b.source, format!("{file}:{}", k + 2));
            match (&a.design, &b.design) {
                (Ok(x), Ok(y)) => assert_eq!(x, y),
                (Err(x), Err(y)) => assert_eq!(
                    x.strip_prefix(&format!("designs[{k}]: ")),
                    y.strip_prefix(&format!("{file}:{}: ", k + 2))
                ),
                other => panic!("row {k}: {other:?}"),
            }
        }
        assert!(got[0].design.is_ok());
        assert_eq!(
            got[1].design.as_ref().unwrap_err(),
            "designs[1]: column 'l3': 'x' is not a number"
        );
        assert_eq!(
            got[2].design.as_ref().unwrap_err(),
            "designs[2]: 2 fields, but the header has 14"
        );
        assert!(matches!(
            read_cells(&split(header), &[], "t"),
            Err(CsvError::NoRows { .. })
        ));
    }
}
