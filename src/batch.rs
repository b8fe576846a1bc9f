//! Headless evaluation of many designs (`fivebar batch`): read design files and designs CSVs
//! into items, evaluate them in parallel through the one per-candidate path
//! ([`crate::sim::evaluate_design`]), and write one result row per item in input order. A design
//! that cannot be parsed, resolved, built or simulated is a row with `feasible = false` and the
//! reason; the batch goes on.

use std::path::Path;

use rayon::prelude::*;

use crate::design::csv::CsvError;
use crate::design::{design_name, ActuatorSource, Design};
use crate::sim::{evaluate_design, Evaluation, Scoring};

/// One input design: its name, where it came from, and the parsed design or why it failed.
#[derive(Debug, Clone, PartialEq)]
pub struct Item {
    /// Design name: the file stem, or the CSV row's `name` (`<stem>-<row>` without one).
    pub name: String,
    /// `file` or `file:line`.
    pub source: String,
    /// The design, or the parse error.
    pub design: Result<Design, String>,
}

/// Columns of the result CSV (followed by the audit's, [`crate::sim::audit::Audit::csv_columns`]).
pub const HEADER: [&str; 14] = [
    "index",
    "name",
    "source",
    "distance_m",
    "energy_j",
    "height_m",
    "steps",
    "start_step",
    "takeoff_step",
    "landing_step",
    "done_step",
    "cost",
    "feasible",
    "reason",
];

/// An input that cannot be read as a whole (bad input).
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    /// The file does not exist.
    #[error("{}: no such file", .0.display())]
    NoSuchFile(std::path::PathBuf),
    /// A designs CSV that cannot be read as a whole.
    #[error(transparent)]
    Csv(#[from] CsvError),
}

/// Read one input: a design file, or a CSV of designs (by its `.csv` extension). A missing file
/// or a CSV that cannot be read as a whole is a [`BatchError`]; a design that does not parse
/// becomes an item with its error.
pub fn read_input(path: &Path) -> Result<Vec<Item>, BatchError> {
    if !path.is_file() {
        return Err(BatchError::NoSuchFile(path.to_path_buf()));
    }
    let is_csv = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    if !is_csv {
        return Ok(vec![Item {
            name: design_name(path),
            source: path.display().to_string(),
            design: Design::from_file(path).map_err(|e| e.to_string()),
        }]);
    }
    let rows = crate::design::csv::read(path)?;
    Ok(csv_items(
        rows,
        &design_name(path),
        &path.display().to_string(),
    ))
}

/// The items of a designs CSV's rows: named by their `name` cell, or `<stem>-<row>`; their
/// source is `<origin>:<line>`.
pub fn csv_items(rows: Vec<crate::design::csv::Row>, stem: &str, origin: &str) -> Vec<Item> {
    rows.into_iter()
        .enumerate()
        .map(|(k, row)| Item {
            name: row.name.unwrap_or_else(|| format!("{stem}-{}", k + 1)),
            source: format!("{origin}:{}", row.line),
            design: row.design,
        })
        .collect()
}

/// Evaluate every item in the current rayon pool, in input order; `done` is called once per
/// item as it finishes (for a progress bar).
pub fn evaluate_all(
    items: &[Item],
    source: &dyn ActuatorSource,
    scoring: &Scoring,
    done: &(dyn Fn() + Sync),
) -> Vec<Evaluation> {
    items
        .par_iter()
        .map(|it| {
            let e = match &it.design {
                Ok(d) => evaluate_design(&it.name, d, source, scoring).eval,
                Err(e) => Evaluation::failed(e.clone()),
            };
            done();
            e
        })
        .collect()
}

/// The result rows as CSV (numbers as shortest round-trip decimals, so that they compare exactly
/// with `evaluate --json`).
pub fn results_csv(items: &[Item], results: &[Evaluation]) -> String {
    let header = std::iter::once(
        HEADER
            .iter()
            .map(|h| h.to_string())
            .chain(crate::sim::audit::Audit::csv_columns())
            .chain(crate::sim::motor::Electrical::csv_columns())
            .collect::<Vec<_>>(),
    );
    let rows = items.iter().zip(results).enumerate().map(|(i, (it, r))| {
        let j = &r.jump;
        let mut row = vec![
            i.to_string(),
            it.name.clone(),
            it.source.clone(),
            j.distance_m.to_string(),
            j.energy_j.to_string(),
            j.height_m.to_string(),
            j.steps.to_string(),
            j.start_step.to_string(),
            j.takeoff_step.to_string(),
            j.landing_step.to_string(),
            j.done_step.to_string(),
            r.cost.to_string(),
            r.feasible.to_string(),
            r.reason.clone(),
        ];
        row.extend(r.audit.csv_fields());
        row.extend(r.jump.electrical.csv_fields());
        row
    });
    crate::fsutil::csv_text(header.chain(rows))
}
