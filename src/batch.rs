//! Headless evaluation of many designs (`fivebar batch`): read design files and designs CSVs
//! into items, evaluate them in parallel through the one per-candidate path
//! ([`crate::sim::evaluate_design`]), and write one result row per item in input order. A design
//! that cannot be parsed, resolved, built or simulated is a row with `feasible = false` and the
//! reason; the batch goes on.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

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
    Ok(csv_items(rows, &design_name(path)))
}

/// The items of a designs CSV's rows: named by their `name` cell, or `<stem>-<row>`; their
/// source is the row's (`<file>:<line>`, or `<origin>[k]` for a table of cells).
pub fn csv_items(rows: Vec<crate::design::csv::Row>, stem: &str) -> Vec<Item> {
    rows.into_iter()
        .enumerate()
        .map(|(k, row)| Item {
            name: row.name.unwrap_or_else(|| format!("{stem}-{}", k + 1)),
            source: row.source,
            design: row.design,
        })
        .collect()
}

/// Evaluate every item in the current rayon pool, in input order; `done` is called once per
/// item as it finishes (for a progress bar).
///
/// `stop` is checked before each design: once it is raised the remaining designs are rows
/// `interrupted` without being simulated, so that the pool is free within one design's time (the
/// caller discards such a batch: the Python module raises `KeyboardInterrupt`). A design whose
/// evaluation panics is a row naming the design and the panic; the other designs go on.
pub fn evaluate_all(
    items: &[Item],
    source: &dyn ActuatorSource,
    scoring: &Scoring,
    done: &(dyn Fn() + Sync),
    stop: &AtomicBool,
) -> Vec<Evaluation> {
    items
        .par_iter()
        .map(|it| {
            let e = if stop.load(Ordering::Relaxed) {
                Evaluation::failed(INTERRUPTED.to_string())
            } else {
                match &it.design {
                    Ok(d) => guarded(&it.name, || {
                        evaluate_design(&it.name, d, source, scoring).eval
                    }),
                    Err(e) => Evaluation::failed(e.clone()),
                }
            };
            done();
            e
        })
        .collect()
}

/// The reason of a design a raised stop flag left out of a batch.
pub(crate) const INTERRUPTED: &str = "interrupted before this design was simulated";

/// `eval()`, or, if it panics, an infeasible evaluation whose reason names the design `name`
/// and the panic: a panic is a bug of fivebar's, and one design's bug must not end the batch
/// (the panic's own report still goes to stderr through the panic hook).
pub(crate) fn guarded(name: &str, eval: impl FnOnce() -> Evaluation) -> Evaluation {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(eval)).unwrap_or_else(|p| {
        Evaluation::failed(format!(
            "internal error while evaluating design '{name}' (a bug of fivebar's; please report it): {}",
            panic_message(p.as_ref())
        ))
    })
}

/// The message of a caught panic's payload (`panic!`'s text, literal or formatted).
pub fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".to_string())
}

/// The values of one result column.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// Counts (the index, the steps).
    Count(Vec<u64>),
    /// Figures; `None` where a figure does not exist (an empty CSV cell).
    Number(Vec<Option<f64>>),
    /// `feasible`.
    Flag(Vec<bool>),
    /// `name`, `source`, `reason`.
    Text(Vec<String>),
}

impl Values {
    /// Cell `i` as the CSV writes it (numbers as shortest round-trip decimals).
    fn cell(&self, i: usize) -> String {
        match self {
            Values::Count(v) => v[i].to_string(),
            Values::Number(v) => v[i].map_or(String::new(), |x| x.to_string()),
            Values::Flag(v) => v[i].to_string(),
            Values::Text(v) => v[i].clone(),
        }
    }
}

/// The results as typed columns, named and ordered as the result CSV's ([`HEADER`], then the
/// audit's and the motors' columns): what [`results_csv`] writes, and what the Python module
/// hands over as arrays.
pub fn results_columns(items: &[Item], results: &[Evaluation]) -> Vec<(String, Values)> {
    let count = |f: &dyn Fn(&Evaluation) -> usize| {
        Values::Count(results.iter().map(|r| f(r) as u64).collect())
    };
    let number = |f: &dyn Fn(&Evaluation) -> f64| {
        Values::Number(results.iter().map(|r| Some(f(r))).collect())
    };
    let text = Values::Text;
    let audit_names = crate::sim::audit::Audit::csv_columns();
    let electrical_names = crate::sim::dc_motor::Electrical::csv_columns();
    let mut cols: Vec<Values> = vec![
        Values::Count((0..results.len() as u64).collect()),
        text(items.iter().map(|it| it.name.clone()).collect()),
        text(items.iter().map(|it| it.source.clone()).collect()),
        number(&|r| r.jump.distance_m),
        number(&|r| r.jump.energy_j),
        number(&|r| r.jump.height_m),
        count(&|r| r.jump.steps),
        count(&|r| r.jump.start_step),
        count(&|r| r.jump.takeoff_step),
        count(&|r| r.jump.landing_step),
        count(&|r| r.jump.done_step),
        number(&|r| r.cost),
        Values::Flag(results.iter().map(|r| r.feasible).collect()),
        text(results.iter().map(|r| r.reason.clone()).collect()),
    ];
    let audit: Vec<Vec<Option<f64>>> = results.iter().map(|r| r.audit.values()).collect();
    let electrical: Vec<Vec<f64>> = results.iter().map(|r| r.jump.electrical.values()).collect();
    cols.extend(
        (0..audit_names.len()).map(|c| Values::Number(audit.iter().map(|a| a[c]).collect())),
    );
    cols.extend(
        (0..electrical_names.len())
            .map(|c| Values::Number(electrical.iter().map(|e| Some(e[c])).collect())),
    );
    let names: Vec<String> = HEADER
        .iter()
        .map(|h| h.to_string())
        .chain(audit_names)
        .chain(electrical_names)
        .collect();
    assert_eq!(names.len(), cols.len(), "a result column without its name");
    names.into_iter().zip(cols).collect()
}

/// The result rows as CSV (numbers as shortest round-trip decimals, so that they compare exactly
/// with `evaluate --json`).
pub fn results_csv(items: &[Item], results: &[Evaluation]) -> String {
    let cols = results_columns(items, results);
    let header = std::iter::once(cols.iter().map(|(h, _)| h.clone()).collect::<Vec<_>>());
    let rows = (0..results.len()).map(|i| cols.iter().map(|(_, v)| v.cell(i)).collect::<Vec<_>>());
    crate::fsutil::csv_text(header.chain(rows))
}
