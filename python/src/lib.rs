//! `fivebar._fivebar`: the Rust half of the Python package `fivebar` (`pysrc/fivebar/`). Every
//! function runs the code the command line runs and hands back what the command prints (the
//! JSON of `evaluate --json`, the Stage-1 table's rows as JSON) or the values it prints (the
//! typed columns `batch` writes as CSV, [`fivebar::batch::results_columns`]), so that the
//! figures are the CLI's bit for bit; the Python side turns them into dicts and numpy arrays.
//! Simulations run with the GIL released. Bad arguments raise `ValueError` with the one-line
//! message the CLI prints after `fivebar: error: `.

use std::path::Path;
use std::sync::{Arc, OnceLock};

use anyhow::Context;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyBytes, PyFloat, PyInt, PyList, PyString};

use fivebar::actuators::{ActuatorTable, Selection, Variant};
use fivebar::batch::{csv_items, evaluate_all, results_columns, Item, Values};
use fivebar::codesign::variables::{BoundsKind, Case, Space};
use fivebar::design::Design;
use fivebar::error::{bad_input, error_line};
use fivebar::front::checkpoint::Front;
use fivebar::front::config::FrontConfig;
use fivebar::motors::Motor;
use fivebar::optimize::checkpoint::Optimize;
use fivebar::optimize::config::OptimizeConfig;
use fivebar::run::{Reproduce, RunError, Search, Start};
use fivebar::sim::audit::Physics;
use fivebar::sim::cost::Energy;
use fivebar::sim::Scoring;

/// The exception of an error: `ValueError` with the CLI's one line.
fn value_error(e: anyhow::Error) -> PyErr {
    PyValueError::new_err(error_line(&e))
}

/// How often the calling thread looks for Python's signals while a call works.
const SIGNAL_POLL: std::time::Duration = std::time::Duration::from_millis(20);

/// Run `work` on a thread of its own with the GIL released, while the calling thread waits for
/// it and, every [`SIGNAL_POLL`], runs Python's signal handlers (`check_signals`: on the main
/// thread, Python's SIGINT handler raises `KeyboardInterrupt`). On an exception from a handler
/// the process's stop flag is raised, and raised again at every poll until `work` ends (a run
/// lowers the flag when it begins, so one raise could come too early): a search stops at its next
/// generation and keeps its checkpoint, a batch or robustness study at its next design. Then the
/// exception is raised, whatever `work` returned: an interrupt is never lost, and an interrupted
/// call returns nothing. The module installs no signal handler of its own
/// ([`fivebar::run::interrupt::host_delivers_interrupts`]), so Python's is the same before and
/// after every call. A panic in `work` becomes a `RuntimeError`; an error, `ValueError` for bad
/// input (exit code 2 on the command line) and `RuntimeError` otherwise.
fn interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce() -> anyhow::Result<T> + Send,
) -> PyResult<T> {
    use fivebar::run::interrupt;
    use std::sync::mpsc::{channel, RecvTimeoutError};
    interrupt::lower();
    let (outcome, signal) = py.detach(|| {
        std::thread::scope(|scope| {
            let (tx, rx) = channel();
            scope.spawn(move || {
                let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(work));
                // The receiver waits until this arrives: it cannot be gone.
                let _ = tx.send(r);
            });
            let mut signal: Option<PyErr> = None;
            loop {
                match rx.recv_timeout(SIGNAL_POLL) {
                    Ok(r) => return (Some(r), signal),
                    Err(RecvTimeoutError::Timeout) if signal.is_some() => interrupt::raise_stop(),
                    Err(RecvTimeoutError::Timeout) => {
                        if let Err(e) = Python::attach(|py| py.check_signals()) {
                            interrupt::raise_stop();
                            signal = Some(e);
                        }
                    }
                    // The worker ended without sending: only if sending itself failed.
                    Err(RecvTimeoutError::Disconnected) => return (None, signal),
                }
            }
        })
    });
    if let Some(e) = signal {
        return Err(e);
    }
    match outcome {
        Some(Ok(Ok(v))) => Ok(v),
        Some(Ok(Err(e))) => Err(call_error(&e)),
        Some(Err(panic)) => Err(pyo3::exceptions::PyRuntimeError::new_err(format!(
            "internal error (a bug of fivebar's; please report it): {}",
            fivebar::batch::panic_message(panic.as_ref())
        ))),
        None => Err(pyo3::exceptions::PyRuntimeError::new_err(
            "internal error: the call's thread ended without a result",
        )),
    }
}

/// The exception of a call's error: `ValueError` for bad input (what exits with code 2 on the
/// command line), `RuntimeError` otherwise, with the CLI's one line.
fn call_error(e: &anyhow::Error) -> PyErr {
    let line = error_line(e);
    if fivebar::error::exit_code(e) == 2 {
        PyValueError::new_err(line)
    } else {
        pyo3::exceptions::PyRuntimeError::new_err(line)
    }
}

/// The reference Stage-1 table, built (or read from the CLI's cache) once per process.
fn table() -> anyhow::Result<Arc<ActuatorTable>> {
    // The library check and MuJoCo's error capture, before any MuJoCo call (as `Cli::run`).
    fivebar::mujoco::init().map_err(|e| bad_input(e.to_string()))?;
    static TABLE: OnceLock<Arc<ActuatorTable>> = OnceLock::new();
    if let Some(t) = TABLE.get() {
        return Ok(t.clone());
    }
    let t = ActuatorTable::cached(Selection::Reference, Variant::Reference)?;
    Ok(TABLE.get_or_init(|| t).clone())
}

fn physics(name: &str) -> anyhow::Result<Physics> {
    [Physics::Strict, Physics::StrictIdeal, Physics::Reference]
        .into_iter()
        .find(|p| p.name() == name)
        .ok_or_else(|| {
            bad_input(format!(
                "invalid value '{name}' for physics: expected strict, strict-ideal or reference"
            ))
        })
}

fn energy(name: &str) -> anyhow::Result<Energy> {
    [Energy::Mechanical, Energy::Electrical]
        .into_iter()
        .find(|e| e.name() == name)
        .ok_or_else(|| {
            bad_input(format!(
                "invalid value '{name}' for energy: expected mechanical or electrical"
            ))
        })
}

/// The scoring of `evaluate` and `batch`, checked as their flags are.
fn scoring(
    physics_name: &str,
    lambda_distance: f64,
    energy_name: &str,
    audit_timestep: bool,
) -> anyhow::Result<Scoring> {
    fivebar::codesign::setup::scoring(
        lambda_distance,
        physics(physics_name)?,
        energy(energy_name)?,
        audit_timestep,
        0.0,
    )
    .map_err(|e| bad_input(e.to_string()))
}

/// Evaluate one design, given as design-file JSON or as a path: (the JSON `evaluate --json`
/// prints, the trajectory CSV `evaluate --trajectory` writes if asked for).
#[pyfunction]
#[pyo3(signature = (*, design_json=None, path=None, physics="strict", lambda_distance=0.55, energy="mechanical", audit_timestep=false, trajectory=false))]
#[allow(clippy::too_many_arguments)]
fn evaluate(
    py: Python<'_>,
    design_json: Option<String>,
    path: Option<String>,
    physics: &str,
    lambda_distance: f64,
    energy: &str,
    audit_timestep: bool,
    trajectory: bool,
) -> PyResult<(String, Option<String>)> {
    let scoring = scoring(physics, lambda_distance, energy, audit_timestep).map_err(value_error)?;
    interruptible(py, move || -> anyhow::Result<(String, Option<String>)> {
        let table = table()?;
        let (name, design) = match (design_json, path) {
            (Some(json), None) => {
                let design = Design::from_keyed_json(&json, "design")
                    .and_then(|d| d.resolve(table.as_ref()))
                    .map_err(|e| bad_input(e.to_string()))?;
                ("design".to_string(), design)
            }
            (None, Some(p)) => {
                let p = Path::new(&p);
                (
                    fivebar::design::design_name(p),
                    fivebar::design::load(p, table.as_ref())
                        .map_err(|e| bad_input(e.to_string()))?,
                )
            }
            _ => return Err(bad_input("give a design or a path, not both")),
        };
        let mut trace = Vec::new();
        let eval =
            fivebar::sim::evaluate(&name, &design, &scoring, trajectory.then_some(&mut trace));
        Ok((
            serde_json::to_string(&eval)?,
            trajectory.then(|| fivebar::sim::trajectory::to_csv(&trace)),
        ))
    })
}

/// A table cell as the designs CSV would hold it: `None` empty, a number as its shortest
/// round-trip decimal (so that it reads back as the same number), a string as it is. A bool is
/// no design value.
fn cell_text(v: &Bound<'_, PyAny>) -> PyResult<String> {
    if v.is_none() {
        return Ok(String::new());
    }
    if v.is_instance_of::<PyBool>() {
        return Err(PyValueError::new_err(format!(
            "a design value cannot be a bool ({})",
            v.repr()?
        )));
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(s.to_cow()?.into_owned());
    }
    // Shortest round-trip decimals (ryu's digits read back as the same double, as `{}`'s do).
    let number = |x: f64| ryu::Buffer::new().format(x).to_string();
    if v.is_instance_of::<PyFloat>() {
        return Ok(number(v.extract::<f64>()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(v.str()?.to_cow()?.into_owned());
    }
    // numpy's integers (by __index__), then its other floats.
    if let Ok(i) = v.extract::<i64>() {
        return Ok(i.to_string());
    }
    if let Ok(x) = v.extract::<f64>() {
        return Ok(number(x));
    }
    Ok(v.str()?.to_cow()?.into_owned())
}

/// Evaluate many designs in parallel, in input order: a table (`header` and `rows` of cells,
/// read as a designs CSV with those cells, [`fivebar::design::csv::read_cells`]) or design-file
/// JSON texts. Returns `batch`'s result columns ([`columns`]). A design that fails is a row
/// with its reason.
#[pyfunction]
#[pyo3(signature = (*, header=None, rows=None, designs_json=None, names=None, invalid=None, origin="designs", threads=None, physics="strict", lambda_distance=0.55, energy="mechanical", audit_timestep=false))]
#[allow(clippy::too_many_arguments)]
fn batch<'py>(
    py: Python<'py>,
    header: Option<Vec<String>>,
    rows: Option<Vec<Vec<Bound<'py, PyAny>>>>,
    designs_json: Option<Vec<String>>,
    names: Option<Vec<String>>,
    invalid: Option<Vec<(usize, String)>>,
    origin: &str,
    threads: Option<usize>,
    physics: &str,
    lambda_distance: f64,
    energy: &str,
    audit_timestep: bool,
) -> PyResult<Vec<Column<'py>>> {
    let scoring = scoring(physics, lambda_distance, energy, audit_timestep).map_err(value_error)?;
    let origin = origin.to_string();
    let cells: Option<Vec<Vec<String>>> = rows
        .map(|rows| {
            rows.iter()
                .map(|r| r.iter().map(cell_text).collect::<PyResult<Vec<_>>>())
                .collect::<PyResult<Vec<_>>>()
        })
        .transpose()?;
    let cols = run_batch(py, threads, scoring, move || {
        Ok(match (header, cells, designs_json) {
            (Some(header), Some(cells), None) => {
                let rows = fivebar::design::csv::read_cells(&header, &cells, &origin)
                    .map_err(|e| bad_input(e.to_string()))?;
                csv_items(rows, &origin)
            }
            (None, None, Some(jsons)) => jsons
                .iter()
                .enumerate()
                .map(|(k, j)| Item {
                    name: names
                        .as_ref()
                        .and_then(|n| n.get(k).cloned())
                        .unwrap_or_else(|| format!("{origin}-{}", k + 1)),
                    source: format!("{origin}[{k}]"),
                    design: match invalid
                        .as_ref()
                        .and_then(|v| v.iter().find(|(i, _)| *i == k))
                    {
                        Some((_, why)) => Err(why.clone()),
                        None => Design::from_keyed_json(j, &format!("{origin}[{k}]"))
                            .map_err(|e| e.to_string()),
                    },
                })
                .collect(),
            _ => {
                return Err(bad_input(
                    "give a table (header and rows) or design JSON texts",
                ))
            }
        })
    })?;
    columns(py, cols)
}

/// A result column handed to Python: its name, kind and values ([`columns`]).
type Column<'py> = (String, &'static str, Bound<'py, PyAny>);

/// Evaluate the items `items` makes (after the GIL is released) in a pool of `threads`
/// (checked as `--threads` is), in input order, and return `batch`'s result columns: the shared
/// end of `batch` and `batch_array`.
fn run_batch(
    py: Python<'_>,
    threads: Option<usize>,
    scoring: Scoring,
    items: impl FnOnce() -> anyhow::Result<Vec<Item>> + Send,
) -> PyResult<Vec<(String, Values)>> {
    fivebar::parallel::check_threads(threads)
        .map_err(|e| PyValueError::new_err(format!("threads: {e}")))?;
    interruptible(py, move || -> anyhow::Result<Vec<(String, Values)>> {
        let items = items()?;
        let table = table()?;
        let pool = fivebar::parallel::thread_pool(threads)?;
        let stop = fivebar::run::interrupt::process_flag();
        let results =
            pool.install(|| evaluate_all(&items, table.as_ref(), &scoring, &|| {}, &stop));
        Ok(results_columns(&items, &results))
    })
}

/// The result columns for Python: (name, kind, values), the values of a `count`, `number` or
/// `flag` column as the bytes of a little-endian int64, float64 (NaN for an empty cell) or bool
/// array (for `numpy.frombuffer`), of a `text` column as a list of str.
fn columns(py: Python<'_>, cols: Vec<(String, Values)>) -> PyResult<Vec<Column<'_>>> {
    cols.into_iter()
        .map(|(name, values)| {
            let v = match values {
                Values::Count(v) => {
                    let b: Vec<u8> = v.iter().flat_map(|&c| (c as i64).to_le_bytes()).collect();
                    ("count", PyBytes::new(py, &b).into_any())
                }
                Values::Number(v) => {
                    let b: Vec<u8> = v
                        .iter()
                        .flat_map(|x| x.unwrap_or(f64::NAN).to_le_bytes())
                        .collect();
                    ("number", PyBytes::new(py, &b).into_any())
                }
                Values::Flag(v) => {
                    let b: Vec<u8> = v.iter().map(|&f| u8::from(f)).collect();
                    ("flag", PyBytes::new(py, &b).into_any())
                }
                Values::Text(v) => ("text", PyList::new(py, v)?.into_any()),
            };
            Ok((name, v.0, v.1))
        })
        .collect()
}

/// The search space of `case` (its free variables searched, the others fixed as the case fixes
/// them) with `bounds`.
fn case_space(case: &str, bounds: &str) -> anyhow::Result<Space> {
    let kind = match bounds {
        "paper" => BoundsKind::Paper,
        "reference" => BoundsKind::Reference,
        other => {
            return Err(bad_input(format!(
                "invalid value '{other}' for bounds: expected paper or reference"
            )))
        }
    };
    let case = [Case::Nominal, Case::A, Case::B, Case::C]
        .into_iter()
        .find(|c| c.name() == case)
        .ok_or_else(|| {
            bad_input(format!(
                "invalid value '{case}' for case: expected nominal, A, B or C"
            ))
        })?;
    Ok(Space::new(case, kind))
}

/// The names of the free variables of `case`'s search space, in the columns' order (Case C:
/// all 13).
#[pyfunction]
#[pyo3(signature = (case="C"))]
fn space_names(case: &str) -> PyResult<Vec<&'static str>> {
    let space = case_space(case, "paper").map_err(value_error)?;
    let names = space.names();
    Ok(space.free.iter().map(|&i| names[i]).collect())
}

/// The design file (as JSON) of the normalised point `x` of `case`'s search space, decoded as
/// the searches decode (`batch_array`'s rows).
#[pyfunction]
#[pyo3(signature = (x, *, case="C", bounds="paper"))]
fn decode_json(x: Vec<f64>, case: &str, bounds: &str) -> PyResult<String> {
    let space = case_space(case, bounds).map_err(value_error)?;
    space
        .check_point(&x)
        .map_err(|why| PyValueError::new_err(format!("x: {why}")))?;
    serde_json::to_string(&space.decode(&x).design)
        .map_err(|e| PyValueError::new_err(e.to_string()))
}

/// Evaluate the rows of a 2-D array of normalised points of `case`'s search space (its free
/// variables; Case C: all 13), decoded as every search decodes its candidates: clipped to
/// [0, 1], scaled to `bounds`, the case's fixed values inserted, z0 clipped to reach, gains
/// rounded to 0.1, motor indices rounded. Returns `batch`'s result columns ([`columns`]); row k
/// is `x-<k+1>`.
#[pyfunction]
#[pyo3(signature = (x, *, case="C", bounds="paper", threads=None, physics="strict", lambda_distance=0.55, energy="mechanical", audit_timestep=false))]
#[allow(clippy::too_many_arguments)]
fn batch_array<'py>(
    py: Python<'py>,
    x: Vec<Vec<f64>>,
    case: &str,
    bounds: &str,
    threads: Option<usize>,
    physics: &str,
    lambda_distance: f64,
    energy: &str,
    audit_timestep: bool,
) -> PyResult<Vec<Column<'py>>> {
    let scoring = scoring(physics, lambda_distance, energy, audit_timestep).map_err(value_error)?;
    let space = case_space(case, bounds).map_err(value_error)?;
    if x.is_empty() {
        return Err(PyValueError::new_err("no designs: the array has no rows"));
    }
    for (k, row) in x.iter().enumerate() {
        space
            .check_point(row)
            .map_err(|why| PyValueError::new_err(format!("row {k}: {why}")))?;
    }
    let cols = run_batch(py, threads, scoring, move || {
        Ok(x.iter()
            .enumerate()
            .map(|(k, row)| Item {
                name: format!("x-{}", k + 1),
                source: format!("array[{k}]"),
                design: Ok(space.decode(row).design),
            })
            .collect())
    })?;
    columns(py, cols)
}

/// The reference Stage-1 table's rows as JSON (`actuator_table.json`'s rows).
#[pyfunction]
fn actuator_table_json(py: Python<'_>) -> PyResult<String> {
    interruptible(py, || -> anyhow::Result<String> {
        Ok(serde_json::to_string(table()?.rows())?)
    })
}

/// The table row a design with `motor` at `gear_ratio` uses (stage2-jump.md §4.3), as JSON.
#[pyfunction]
fn actuator_json(py: Python<'_>, motor: &str, gear_ratio: f64) -> PyResult<String> {
    let name = motor.to_string();
    interruptible(py, move || -> anyhow::Result<String> {
        let m: Motor = name.parse().map_err(|e| bad_input(format!("{e}")))?;
        let table = table()?;
        let row = table
            .lookup(m, gear_ratio)
            .with_context(|| format!("no actuator for {name} at gear ratio {gear_ratio}"))
            .map_err(|e| bad_input(e.to_string()))?;
        Ok(serde_json::to_string(row)?)
    })
}

/// A run-directory error as a call names it: `out=` and `resume=`, the keywords of
/// `fivebar.optimize` and `fivebar.front`.
fn run_dir_error(e: RunError) -> anyhow::Error {
    match e.line_naming(&|arg, dir| format!("{arg}={}", dir.display())) {
        Some(line) => bad_input(line),
        None => anyhow::Error::new(e),
    }
}

/// Run a search of kind `S` to its end in this process, as the command does: the run
/// claimed (new) or taken over (`Start::Resume`), its Stage-1 table, its outputs; the banner
/// on stderr unless `quiet`, the report on stdout. Returns the run directory.
fn search<S: Search>(
    start: Start<S::Config>,
    threads: Option<usize>,
    quiet: bool,
    again: String,
    evaluate: impl Fn(&S::Config) -> String,
) -> anyhow::Result<String> {
    fivebar::parallel::check_threads(threads).map_err(|e| bad_input(format!("threads: {e}")))?;
    fivebar::mujoco::init().map_err(|e| bad_input(e.to_string()))?;
    let stop = fivebar::run::interrupt::process_flag();
    let reproduce = |config: &S::Config| Reproduce {
        run: again,
        evaluate: evaluate(config),
    };
    let (dir, outcome) = fivebar::run::launch::<S>(start, threads, quiet, stop, reproduce)
        .map_err(|e| e.worded(run_dir_error))?;
    let dir = dir.display().to_string();
    if let Some(generations) = S::interrupted(&outcome) {
        return Err(anyhow::Error::new(fivebar::error::Interrupted(format!(
            "interrupted after {generations} generations; continue with resume={dir}"
        ))));
    }
    Ok(dir)
}

/// Start a search run of `kind` (`optimize` or `front`) into `out`, or continue the one in
/// `resume`, in this process. `keys_json` is its configuration as a JSON object of
/// `config.toml`'s keys over the defaults of its case (the published set-up's with
/// `reference`, for `optimize`); a resumed run keeps its own, so it takes none. `again` is
/// the call the outputs name to run it again (each design file's header names the
/// `fivebar.evaluate` call that scores it as the run did). Returns the run directory.
#[pyfunction]
#[pyo3(signature = (kind, keys_json, *, out=None, resume=None, reference=false, threads=None, quiet=false, again=String::new()))]
#[allow(clippy::too_many_arguments)]
fn run_search(
    py: Python<'_>,
    kind: &str,
    keys_json: &str,
    out: Option<String>,
    resume: Option<String>,
    reference: bool,
    threads: Option<usize>,
    quiet: bool,
    again: String,
) -> PyResult<String> {
    let keys: serde_json::Map<String, serde_json::Value> = serde_json::from_str(keys_json)
        .map_err(|e| PyValueError::new_err(format!("the configuration: {e}")))?;
    // Each design file's header: the call that scores it as the run did.
    fn evaluate_call(lambda_distance: f64, physics: Physics, energy: Energy) -> String {
        format!(
            "fivebar.evaluate('{{design}}', lambda_distance={lambda_distance}, physics='{}', \
             energy='{}')",
            physics.name(),
            energy.name()
        )
    }
    fn start<C>(config: C, out: &Option<String>) -> PyResult<Start<C>> {
        match out {
            Some(out) => Ok(Start::New {
                config,
                out: Some(out.into()),
            }),
            None => Err(PyValueError::new_err(
                "give the run directory: out= for a new run, or resume= to continue one",
            )),
        }
    }
    if let Some(dir) = &resume {
        if let Some(key) = keys.keys().next() {
            return Err(PyValueError::new_err(format!(
                "{key} cannot be combined with resume=: the run's configuration is in \
                 {dir}/config.toml"
            )));
        }
        if out.is_some() {
            return Err(PyValueError::new_err("give out= or resume=, not both"));
        }
    }
    match kind {
        "optimize" => {
            let start = match &resume {
                Some(dir) => Start::Resume(dir.into()),
                None => start(
                    OptimizeConfig::from_keys(&keys, reference).map_err(PyValueError::new_err)?,
                    &out,
                )?,
            };
            interruptible(py, move || {
                search::<Optimize>(start, threads, quiet, again, |c: &OptimizeConfig| {
                    evaluate_call(c.lambda_distance, c.physics, c.energy)
                })
            })
        }
        "front" => {
            if reference {
                return Err(PyValueError::new_err(
                    "preset= is a keyword of optimize only",
                ));
            }
            let start = match &resume {
                Some(dir) => Start::Resume(dir.into()),
                None => start(
                    FrontConfig::from_keys(&keys).map_err(PyValueError::new_err)?,
                    &out,
                )?,
            };
            interruptible(py, move || {
                search::<Front>(start, threads, quiet, again, |c: &FrontConfig| {
                    evaluate_call(c.lambda_distance, c.physics, c.energy)
                })
            })
        }
        other => Err(PyValueError::new_err(format!(
            "no search '{other}': expected optimize or front"
        ))),
    }
}

/// Run a robustness study of the design files `designs` in this process into `out` (or the
/// first free default directory), as `fivebar robustness` does: `samples` perturbed models per
/// design from `seed`, the uncertainties of the file `perturb` (the defaults without one), the
/// cost column with `lambda_distance` and `energy`. Returns the study's directory; an
/// interrupted study writes nothing.
#[pyfunction]
#[pyo3(signature = (designs, *, out=None, samples=1000, seed=1, perturb=None, lambda_distance=0.55, energy="mechanical", threads=None, quiet=false))]
#[allow(clippy::too_many_arguments)]
fn robustness_study(
    py: Python<'_>,
    designs: Vec<String>,
    out: Option<String>,
    samples: usize,
    seed: u64,
    perturb: Option<String>,
    lambda_distance: f64,
    energy: &str,
    threads: Option<usize>,
    quiet: bool,
) -> PyResult<String> {
    use fivebar::robustness::outputs::{check_samples, run_in, Study, StudyEnd, StudyError};
    let energy = self::energy(energy).map_err(value_error)?;
    let weights = fivebar::sim::cost::CostWeights::new(lambda_distance)
        .map_err(|e| PyValueError::new_err(e.to_string()))?
        .with_energy(energy);
    check_samples(samples).map_err(|e| PyValueError::new_err(e.to_string()))?;
    fivebar::parallel::check_threads(threads)
        .map_err(|e| PyValueError::new_err(format!("threads: {e}")))?;
    if designs.is_empty() {
        return Err(PyValueError::new_err(
            "designs: give at least one design file",
        ));
    }
    interruptible(py, move || -> anyhow::Result<String> {
        let uncertainties = match &perturb {
            Some(p) => fivebar::robustness::Uncertainties::from_file(Path::new(p))
                .map_err(|e| bad_input(e.to_string()))?,
            None => fivebar::robustness::Uncertainties::default(),
        };
        let table = table()?;
        let paths: Vec<&Path> = designs.iter().map(Path::new).collect();
        let designs = fivebar::design::load_named(&paths, table.as_ref())
            .map_err(|e| bad_input(e.to_string()))?;
        let study = Study {
            designs,
            uncertainties,
            samples,
            seed,
            weights,
        };
        let total = (study.samples * study.designs.len()) as u64;
        let bar = fivebar::run::progress::items("samples", total, quiet);
        let stop = fivebar::run::interrupt::process_flag();
        let end = run_in(
            out.as_deref().map(Path::new),
            &study,
            threads,
            &|| bar.inc(1),
            &stop,
        );
        bar.finish_and_clear();
        match end {
            Ok(StudyEnd::Written { dir, .. }) => Ok(dir.display().to_string()),
            Ok(StudyEnd::Interrupted { dir }) => {
                Err(anyhow::Error::new(fivebar::error::Interrupted(format!(
                    "robustness study interrupted; nothing was written to {}",
                    dir.display()
                ))))
            }
            Err(StudyError::Dir(RunError::Taken { dir })) => Err(bad_input(format!(
                "out={}: already holds a robustness study",
                dir.display()
            ))),
            Err(StudyError::Dir(e)) => Err(run_dir_error(e)),
            Err(e) => Err(anyhow::Error::new(e)),
        }
    })
}

/// A TOML text (a run's config.toml) as JSON.
#[pyfunction]
fn toml_to_json(text: &str) -> PyResult<String> {
    let v: toml::Value = toml::from_str(text).map_err(|e| PyValueError::new_err(e.to_string()))?;
    serde_json::to_string(&v).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// The module.
#[pymodule]
fn _fivebar(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // Python's SIGINT handler stays: the calls deliver its KeyboardInterrupt to the runs.
    fivebar::run::interrupt::host_delivers_interrupts();
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(batch, m)?)?;
    m.add_function(wrap_pyfunction!(batch_array, m)?)?;
    m.add_function(wrap_pyfunction!(space_names, m)?)?;
    m.add_function(wrap_pyfunction!(decode_json, m)?)?;
    m.add_function(wrap_pyfunction!(toml_to_json, m)?)?;
    m.add_function(wrap_pyfunction!(run_search, m)?)?;
    m.add_function(wrap_pyfunction!(robustness_study, m)?)?;
    m.add_function(wrap_pyfunction!(actuator_table_json, m)?)?;
    m.add_function(wrap_pyfunction!(actuator_json, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
