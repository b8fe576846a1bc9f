//! Running a co-design optimisation: the executor loop in the run directory, with one observer
//! per record it keeps (the best sample, the samples log, the generations log, the checkpoint,
//! the progress bar), start and resume, and the final outputs.

use std::cell::RefCell;
use std::fs::OpenOptions;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

use anyhow::{bail, Context};
use indicatif::{ProgressBar, ProgressStyle};

use super::config::OptimizeConfig;
use super::problem::{sample_row, samples_header, CodesignProblem, Sample};
use super::rundir::{
    files, insert_elite, load_checkpoint, read_config, truncate_to, BestRecord, Checkpoint,
};
use crate::actuators::ActuatorTable;
use crate::cmaes::Termination;
use crate::cmaes::{Executor, ExecutorConfig, ExecutorState, Observer, ObserverError, Report};
use crate::fsutil::{csv_text, write_atomic};
use crate::sim::audit::Physics;
use crate::stats::median;

/// Columns of `generations.csv`.
const GENERATIONS_HEADER: [&str; 12] = [
    "generation",
    "run",
    "popsize",
    "evaluations",
    "best_cost",
    "median_cost",
    "sigma",
    "best_so_far_cost",
    "best_so_far_distance_m",
    "best_so_far_energy_j",
    "feasible",
    "elapsed_s",
];

/// A lower-cost sample that was not reported as the best, and why.
pub type PassedOver = (BestRecord, String);

/// How a run ended.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Run directory.
    pub dir: PathBuf,
    /// Why the optimiser stopped.
    pub termination: Termination,
    /// Total evaluations.
    pub evaluations: u64,
    /// Total generations.
    pub generations: u64,
    /// The CMA-ES instances of the run (the first and each restart), the last one included.
    pub instances: Vec<crate::cmaes::RunSummary>,
    /// The best feasible sample that passes the physics audit, the time-step re-simulation
    /// included (under reference physics: the lowest-cost feasible sample).
    pub best: Option<BestRecord>,
    /// Lower-cost samples passed over because their re-simulation at a quarter of the time step
    /// disagrees, with the reason.
    pub passed_over: Vec<PassedOver>,
    /// Wall time of this process's part of the run [s].
    pub wall_s: f64,
    /// Wall time over all sessions of the run [s].
    pub total_s: f64,
}

/// Options that do not change results.
pub struct RunOptions {
    /// Evaluation threads.
    pub threads: Option<usize>,
    /// No progress bar.
    pub quiet: bool,
    /// Raised on Ctrl-C: stop after the current generation.
    pub stop: Arc<AtomicBool>,
    /// The Stage-1 actuator table of the run's selection rule and variant.
    pub table: Arc<ActuatorTable>,
}

/// Start a new run in `dir` (which must not hold a run).
pub fn start(cfg: &OptimizeConfig, dir: &Path, opts: &RunOptions) -> anyhow::Result<Outcome> {
    super::rundir::init_run_files(
        dir,
        "optimize",
        &cfg.command_line(),
        cfg,
        &samples_header(),
        &GENERATIONS_HEADER,
    )?;
    let problem = problem(cfg, opts);
    drive(
        cfg,
        dir,
        &problem,
        Start::New(Box::new(cfg.executor_config())),
        Vec::new(),
        0.0,
        opts,
    )
}

/// Continue the run in `dir` from its last checkpoint.
pub fn resume(dir: &Path, opts: &RunOptions) -> anyhow::Result<Outcome> {
    let cfg = read_config(dir)?;
    let cp = load_checkpoint(dir)?;
    if cp.complete {
        bail!("{}: the run is finished", dir.display());
    }
    truncate_to(&dir.join(files::SAMPLES_PARTIAL), cp.samples_bytes)?;
    truncate_to(&dir.join(files::GENERATIONS_PARTIAL), cp.generations_bytes)?;
    let problem = problem(&cfg, opts);
    drive(
        &cfg,
        dir,
        &problem,
        Start::Resume(Box::new(cp.state)),
        cp.elite,
        cp.elapsed_s,
        opts,
    )
}

fn problem(cfg: &OptimizeConfig, opts: &RunOptions) -> CodesignProblem {
    CodesignProblem {
        space: cfg.space(),
        source: opts.table.clone(),
        scoring: cfg.scoring(),
        robust: cfg.robust(),
    }
}

/// Append `text` to `path`; returns the file's new length.
fn append(path: &Path, text: &str) -> std::io::Result<u64> {
    let mut f = OpenOptions::new().append(true).open(path)?;
    f.write_all(text.as_bytes())?;
    Ok(f.metadata()?.len())
}

/// Where the optimiser starts from.
enum Start {
    New(Box<ExecutorConfig>),
    Resume(Box<ExecutorState>),
}

/// What the observers of one run share: the best sample so far and the log lengths the next
/// checkpoint records. Observers run one after the other on the executor's thread.
struct RunRecord {
    /// The lowest-cost feasible samples, lowest first.
    elite: Vec<BestRecord>,
    samples_bytes: u64,
    generations_bytes: u64,
    /// Wall time before this process took the run over [s], and when it did.
    elapsed_before: f64,
    started: Instant,
    /// Wall time over all sessions at the end of the last generation [s] (set by the
    /// generations log, recorded by the checkpoint).
    elapsed_s: f64,
}

impl RunRecord {
    fn elapsed(&self) -> f64 {
        self.elapsed_before + self.started.elapsed().as_secs_f64()
    }

    /// Cost, signed distance and energy of the best sample so far (NaN before the first).
    fn best_figures(&self) -> (f64, f64, f64) {
        self.elite
            .first()
            .map_or((f64::NAN, f64::NAN, f64::NAN), |b| {
                let e = &b.sample.eval;
                (e.cost, e.jump.distance_m, e.jump.energy_j)
            })
    }
}

type Shared = Rc<RefCell<RunRecord>>;

/// Keeps the lowest-cost feasible samples (the first of equal costs first).
struct BestTracker(Shared);

impl Observer<Sample> for BestTracker {
    fn observe(&mut self, r: &Report<'_, Sample>) -> Result<(), ObserverError> {
        let mut rec = self.0.borrow_mut();
        for (i, s) in r.infos.iter().enumerate().filter(|(_, s)| s.eval.feasible) {
            insert_elite(
                &mut rec.elite,
                BestRecord {
                    generation: r.generation,
                    index: i,
                    x: r.xs[i].iter().copied().collect(),
                    sample: s.clone(),
                },
            );
        }
        Ok(())
    }
}

/// Appends one `samples.csv` row per candidate.
struct SampleLog {
    path: PathBuf,
    record: Shared,
}

impl Observer<Sample> for SampleLog {
    fn observe(&mut self, r: &Report<'_, Sample>) -> Result<(), ObserverError> {
        let rows = r
            .infos
            .iter()
            .enumerate()
            .map(|(i, s)| sample_row(r.generation, i, r.run, s));
        let bytes = append(&self.path, &csv_text(rows))
            .map_err(|e| format!("{}: {e}", self.path.display()))?;
        self.record.borrow_mut().samples_bytes = bytes;
        Ok(())
    }
}

/// Appends one `generations.csv` row per generation.
struct GenerationLog {
    path: PathBuf,
    record: Shared,
}

impl Observer<Sample> for GenerationLog {
    fn observe(&mut self, r: &Report<'_, Sample>) -> Result<(), ObserverError> {
        let mut rec = self.record.borrow_mut();
        let elapsed = rec.elapsed();
        rec.elapsed_s = elapsed;
        let feasible = r.infos.iter().filter(|s| s.eval.feasible).count();
        let gen_best = r.costs.iter().copied().fold(f64::INFINITY, f64::min);
        let (bc, bd, be) = rec.best_figures();
        let row = [
            r.generation.to_string(),
            r.run.to_string(),
            r.popsize.to_string(),
            r.evaluations.to_string(),
            gen_best.to_string(),
            median(r.costs).unwrap_or(f64::NAN).to_string(),
            r.sigma.to_string(),
            bc.to_string(),
            bd.to_string(),
            be.to_string(),
            feasible.to_string(),
            format!("{:.3}", elapsed),
        ];
        rec.generations_bytes = append(&self.path, &csv_text([row]))
            .map_err(|e| format!("{}: {e}", self.path.display()))?;
        Ok(())
    }
}

/// Writes `checkpoint.json` atomically after every generation.
struct CheckpointSaver<'a> {
    path: PathBuf,
    config: &'a OptimizeConfig,
    record: Shared,
}

impl Observer<Sample> for CheckpointSaver<'_> {
    fn observe(&mut self, r: &Report<'_, Sample>) -> Result<(), ObserverError> {
        let rec = self.record.borrow();
        let cp = Checkpoint {
            config: self.config.clone(),
            state: r.state.clone(),
            samples_bytes: rec.samples_bytes,
            generations_bytes: rec.generations_bytes,
            best: rec.elite.first().cloned(),
            elite: rec.elite.clone(),
            elapsed_s: rec.elapsed_s,
            complete: false,
        };
        write_atomic(&self.path, &serde_json::to_vec(&cp)?)
            .map_err(|e| format!("{}: {e}", self.path.display()))?;
        Ok(())
    }
}

/// The progress bar: generation, evaluations, best cost, distance and energy, ETA.
struct Progress {
    bar: ProgressBar,
    record: Shared,
}

/// The bar of a run that has done `done` generations (hidden when `quiet`).
fn progress_bar(cfg: &OptimizeConfig, quiet: bool, done: u64) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(cfg.max_generations);
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix} [{bar:25}] gen {pos}/{len} {msg} [{elapsed_precise} < {eta}]",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_prefix(format!("case {}", cfg.case));
    bar.set_position(done);
    bar
}

impl Observer<Sample> for Progress {
    fn observe(&mut self, r: &Report<'_, Sample>) -> Result<(), ObserverError> {
        let rec = self.record.borrow();
        let (bc, bd, be) = rec.best_figures();
        self.bar.set_position(r.generation);
        self.bar.set_message(format!(
            "evals {} best cost {:.4} |x| {:.3} m E {:.2} J",
            r.evaluations,
            bc,
            bd.abs(),
            be
        ));
        Ok(())
    }
}

/// The best sample to report: under strict physics the lowest-cost sample whose re-simulation
/// at a quarter of the time step agrees ([`crate::sim::audit::timestep_verdict`]), scanning the
/// elite in cost order; the ones passed over are returned with the reason. Under reference
/// physics the lowest-cost sample, whatever its re-simulation says. The elite of a checkpoint
/// written before it existed is its best alone.
fn checked_best(
    cfg: &OptimizeConfig,
    cp: &Checkpoint,
) -> anyhow::Result<(Option<BestRecord>, Vec<PassedOver>)> {
    let elite: Vec<BestRecord> = if cp.elite.is_empty() {
        cp.best.iter().cloned().collect()
    } else {
        cp.elite.clone()
    };
    if cfg.physics == Physics::Reference {
        return Ok((elite.into_iter().next(), Vec::new()));
    }
    let mut passed_over = Vec::new();
    for mut rec in elite {
        let Some(resolved) = &rec.sample.resolved else {
            continue;
        };
        let check = crate::sim::timestep_check("best", resolved, &rec.sample.eval.jump)
            .context("cannot re-simulate a best design at a quarter of the time step")?;
        // The check goes with the record (best.json reports it; it is not run again).
        let verdict = crate::sim::audit::timestep_verdict(&check);
        rec.sample.eval.audit.timestep = Some(check);
        match verdict {
            None => return Ok((Some(rec), passed_over)),
            Some(why) => passed_over.push((rec, why)),
        }
    }
    Ok((None, passed_over))
}

fn drive(
    cfg: &OptimizeConfig,
    dir: &Path,
    problem: &CodesignProblem,
    start: Start,
    elite: Vec<BestRecord>,
    elapsed_before: f64,
    opts: &RunOptions,
) -> anyhow::Result<Outcome> {
    let started = Instant::now();
    let samples_path = dir.join(files::SAMPLES_PARTIAL);
    let gens_path = dir.join(files::GENERATIONS_PARTIAL);
    let cp_path = dir.join(files::CHECKPOINT);
    let done = match &start {
        Start::New(_) => 0,
        Start::Resume(state) => state.generations(),
    };
    let bar = progress_bar(cfg, opts.quiet, done);
    let pool = crate::parallel::thread_pool(opts.threads)?;
    // The executor is built inside the pool so that its parallel evaluation uses these threads;
    // the observers and what they share live on the pool thread that runs the loop.
    let result = pool.install(|| -> anyhow::Result<_> {
        let record: Shared = Rc::new(RefCell::new(RunRecord {
            elite,
            samples_bytes: 0,
            generations_bytes: 0,
            elapsed_before,
            started,
            elapsed_s: elapsed_before,
        }));
        let progress = Progress {
            bar: bar.clone(),
            record: record.clone(),
        };
        let executor = match start {
            Start::New(config) => Executor::new(problem, *config)?,
            Start::Resume(state) => Executor::resume(problem, *state),
        };
        // In this order: the logs and the checkpoint see this generation's best.
        let mut executor = executor
            .observer(BestTracker(record.clone()))
            .observer(SampleLog {
                path: samples_path.clone(),
                record: record.clone(),
            })
            .observer(GenerationLog {
                path: gens_path.clone(),
                record: record.clone(),
            })
            .observer(CheckpointSaver {
                path: cp_path.clone(),
                config: cfg,
                record: record.clone(),
            })
            .observer(progress)
            .stop_flag(opts.stop.clone());
        Ok(executor.run()?)
    })?;
    bar.finish_and_clear();
    let cp = load_checkpoint(dir)?;
    let (best, passed_over) = checked_best(cfg, &cp)?;
    let wall = started.elapsed().as_secs_f64();
    let outcome = Outcome {
        dir: dir.to_path_buf(),
        termination: result.termination,
        evaluations: result.evaluations,
        generations: result.generations,
        instances: result.runs,
        best,
        passed_over,
        wall_s: wall,
        total_s: elapsed_before + wall,
    };
    super::outputs::write_all(cfg, dir, problem, &opts.table, &outcome)?;
    if result.termination != Termination::Interrupted {
        let done = Checkpoint {
            complete: true,
            ..cp
        };
        write_atomic(&cp_path, &serde_json::to_vec(&done)?)?;
        let _ = std::fs::remove_file(&samples_path);
        let _ = std::fs::remove_file(&gens_path);
    }
    Ok(outcome)
}
