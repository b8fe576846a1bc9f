//! Running a co-design optimisation: configuration, the executor loop with its observers
//! (sample and generation logs, best-so-far, checkpoint, progress), resume, and the final
//! outputs.
//!
//! Files in the run directory:
//! * `config.toml`: the resolved configuration (enough to rerun);
//! * `.lock`: locked (`flock`) by the process working on the run, so that a second process
//!   refuses the directory instead of interleaving its logs;
//! * `checkpoint.json`: the complete optimiser state, written atomically after every generation;
//! * `samples.csv`, `generations.csv`: while the run goes on, rows are appended to
//!   `.samples.partial.csv` / `.generations.partial.csv` (the checkpoint records their lengths, so
//!   a resume cuts off rows written after the last checkpoint); the published files are written
//!   atomically when the run ends or is interrupted;
//! * `best.toml`, `best.json`, `best.xml`, `best.mjb`, `best_trajectory.csv`, `convergence.svg/png`,
//!   `trajectory.svg/png`, `summary.md`.

use std::fs::{self, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

use anyhow::{bail, Context};
use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};

use super::problem::{sample_row, samples_header, CodesignProblem, Sample};
use super::space::{BoundsKind, Case, Space};
use crate::cmaes::{
    Discrete, DiscreteMode, Executor, ExecutorConfig, ExecutorState, Report, Restarts,
    SolverConfig, StepSizeDamping, StopCriteria, Termination,
};
use crate::design::ActuatorSource;
use crate::episode::CostWeights;
use crate::error::bad_input;
use crate::fsutil::{write_atomic, write_atomic_str};

/// How the motor and gear-ratio coordinates are searched.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum DiscreteChoice {
    /// Plain CMA-ES; motors and ratios are rounded when decoded (the reference).
    Round,
    /// CMA-ES with margin on the motor and gear-ratio grids (Hamano et al. 2022).
    Margin,
}

/// Restart strategy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum RestartChoice {
    /// A single CMA-ES run (the reference).
    None,
    /// IPOP: restart with doubled population.
    Ipop,
    /// BIPOP: alternate large and small populations.
    Bipop,
}

/// The resolved configuration of a run (written as `config.toml`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OptimizeConfig {
    /// Program version that made the run.
    pub version: String,
    /// Which variables are searched.
    pub case: Case,
    /// Bounds of g and l0.
    pub bounds: BoundsKind,
    /// λ1, the weight of distance (λ2 = 1 − λ1).
    pub lambda_distance: f64,
    /// K_d, the distance scale of the cost.
    pub k_distance: f64,
    /// Random seed.
    pub seed: u64,
    /// Population size λ.
    pub popsize: usize,
    /// Initial step size in normalised units.
    pub sigma0: f64,
    /// Generation limit (summed over restarts).
    pub max_generations: u64,
    /// Evaluation limit (0: none).
    pub max_evaluations: u64,
    /// Motor/gear-ratio handling.
    pub discrete: DiscreteChoice,
    /// Restart strategy.
    pub restarts: RestartChoice,
    /// Maximum number of restarts (IPOP/BIPOP).
    pub max_restarts: u32,
    /// Stage-1 selection rule of the actuator table.
    pub selection: crate::actuators::Selection,
    /// Stage-1 model variant of the actuator table.
    pub variant: crate::actuators::Variant,
}

impl OptimizeConfig {
    /// The default set-up for `case`: the published one of stage2-jump.md §8.3 (the reference's
    /// x0 in physical units, σ0 0.1, λ 8, 1000 generations, seed 5, λ1 0.55, K_d 20, pycma's termination
    /// defaults) except for two deliberate departures: the paper's bounds and CMA-ES with
    /// margin for the discrete coordinates (the reference: its code's bounds and rounding).
    pub fn defaults(case: Case) -> OptimizeConfig {
        OptimizeConfig {
            version: env!("CARGO_PKG_VERSION").to_string(),
            case,
            bounds: BoundsKind::Paper,
            lambda_distance: crate::episode::LAMBDA_DISTANCE,
            k_distance: crate::episode::K_DISTANCE,
            seed: 5,
            popsize: 8,
            sigma0: 0.1,
            max_generations: 1000,
            max_evaluations: 0,
            discrete: DiscreteChoice::Margin,
            restarts: RestartChoice::None,
            max_restarts: 9,
            selection: crate::actuators::Selection::Reference,
            variant: crate::actuators::Variant::Reference,
        }
    }

    /// The `fivebar optimize` command line that runs this configuration.
    pub fn command_line(&self) -> String {
        let mut c = format!(
            "fivebar optimize --case {} --bounds {} --lambda-distance {} --seed {} --popsize {} --sigma0 {} --max-generations {} --discrete {} --restarts {} --max-restarts {} --selection {} --variant {}",
            self.case,
            kebab(&self.bounds),
            self.lambda_distance,
            self.seed,
            self.popsize,
            self.sigma0,
            self.max_generations,
            kebab(&self.discrete),
            kebab(&self.restarts),
            self.max_restarts,
            kebab(&self.selection),
            kebab(&self.variant)
        );
        if self.max_evaluations > 0 {
            c.push_str(&format!(" --max-evals {}", self.max_evaluations));
        }
        c
    }

    /// Check the values (bad input otherwise).
    pub fn validate(&self) -> Result<(), String> {
        if !(0.0..=1.0).contains(&self.lambda_distance) {
            return Err(format!(
                "--lambda-distance {} must be in [0, 1]",
                self.lambda_distance
            ));
        }
        if !(self.sigma0 > 0.0 && self.sigma0 <= 1.0) {
            return Err(format!(
                "--sigma0 {} must be in (0, 1] (the search space is normalised to [0, 1])",
                self.sigma0
            ));
        }
        if !(2..=crate::commands::common::MAX_POPSIZE).contains(&self.popsize) {
            return Err(format!(
                "--popsize {} must be between 2 and {}",
                self.popsize,
                crate::commands::common::MAX_POPSIZE
            ));
        }
        if self.max_generations == 0 {
            return Err("--max-generations must be at least 1".into());
        }
        Ok(())
    }

    /// The search space.
    pub fn space(&self) -> Space {
        Space::new(self.case, self.bounds)
    }

    /// Cost weights.
    pub fn weights(&self) -> CostWeights {
        CostWeights {
            lambda_distance: self.lambda_distance,
            k_distance: self.k_distance,
        }
    }

    /// The CMA-ES configuration.
    pub fn executor_config(&self) -> ExecutorConfig {
        let space = self.space();
        let n = space.dim();
        let discrete = match self.discrete {
            DiscreteChoice::Round => Vec::new(),
            DiscreteChoice::Margin => space
                .discrete_levels()
                .into_iter()
                .map(|(index, levels)| Discrete { index, levels })
                .collect(),
        };
        ExecutorConfig {
            solver: SolverConfig {
                x0: space.x0(),
                sigma0: self.sigma0,
                popsize: Some(self.popsize),
                seed: self.seed,
                bounds: Some((vec![0.0; n], vec![1.0; n])),
                discrete,
                discrete_mode: match self.discrete {
                    DiscreteChoice::Round => DiscreteMode::Round,
                    DiscreteChoice::Margin => DiscreteMode::Margin { alpha: None },
                },
                damping: StepSizeDamping::Tutorial,
            },
            stop: StopCriteria {
                max_generations: Some(self.max_generations),
                max_evaluations: (self.max_evaluations > 0).then_some(self.max_evaluations),
                ..StopCriteria::default()
            },
            restarts: match self.restarts {
                RestartChoice::None => Restarts::None,
                RestartChoice::Ipop => Restarts::Ipop {
                    max_restarts: self.max_restarts,
                },
                RestartChoice::Bipop => Restarts::Bipop {
                    max_restarts: self.max_restarts,
                },
            },
        }
    }
}

/// The command-line spelling of a clap value.
fn kebab<T: clap::ValueEnum>(v: &T) -> String {
    v.to_possible_value()
        .map(|p| p.get_name().to_string())
        .unwrap_or_default()
}

/// The best feasible sample so far.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BestRecord {
    /// Generation in which it was evaluated (1-based).
    pub generation: u64,
    /// Index in its population.
    pub index: usize,
    /// The normalised point.
    pub x: Vec<f64>,
    /// The sample.
    pub sample: Sample,
}

/// Everything needed to resume a run.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Checkpoint {
    /// The configuration the run was started with; a resume refuses a `config.toml` that no
    /// longer matches it.
    config: OptimizeConfig,
    state: ExecutorState,
    samples_bytes: u64,
    generations_bytes: u64,
    best: Option<BestRecord>,
    elapsed_s: f64,
    /// All outputs written: the run is final and cannot be resumed.
    complete: bool,
}

/// Names of the files of a run directory.
pub mod files {
    pub const CONFIG: &str = "config.toml";
    pub const CHECKPOINT: &str = "checkpoint.json";
    pub const LOCK: &str = ".lock";
    pub const SAMPLES: &str = "samples.csv";
    pub const GENERATIONS: &str = "generations.csv";
    pub const SAMPLES_PARTIAL: &str = ".samples.partial.csv";
    pub const GENERATIONS_PARTIAL: &str = ".generations.partial.csv";
    pub const BEST_TOML: &str = "best.toml";
    pub const BEST_JSON: &str = "best.json";
    pub const BEST_TRAJECTORY: &str = "best_trajectory.csv";
    pub const SUMMARY: &str = "summary.md";

    /// Every file a run writes (atomically, through `.<name>.tmp-<pid>` temporaries).
    pub const WRITTEN: &[&str] = &[
        CONFIG,
        CHECKPOINT,
        SAMPLES,
        GENERATIONS,
        SAMPLES_PARTIAL,
        GENERATIONS_PARTIAL,
        BEST_TOML,
        BEST_JSON,
        BEST_TRAJECTORY,
        SUMMARY,
        "best.xml",
        "best.mjb",
        "convergence.svg",
        "convergence.png",
        "trajectory.svg",
        "trajectory.png",
    ];
}

const GENERATIONS_HEADER: &str = "generation,run,popsize,evaluations,best_cost,median_cost,sigma,best_so_far_cost,best_so_far_distance_m,best_so_far_energy_j,feasible,elapsed_s";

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
    /// Best feasible sample.
    pub best: Option<BestRecord>,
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
    /// Stage-1 actuator data.
    pub source: Arc<dyn ActuatorSource + Send>,
}

/// Whether `dir` holds a run: a checkpoint, written after the first generation. A directory with
/// only a `config.toml` and partial logs (a process that died before its first generation ended)
/// holds no result and may be reused.
pub fn is_run_dir(dir: &Path) -> bool {
    dir.join(files::CHECKPOINT).is_file()
}

/// An exclusive advisory lock (`flock`) on a run directory, held while a process works on the
/// run. The operating system releases it when the process ends, however it ends, so a killed
/// run never leaves a stale lock.
#[derive(Debug)]
pub struct RunLock {
    _file: fs::File,
}

/// Lock the run directory `dir` (which must exist), or say which problem prevents it: another
/// process holding the lock is bad input (exit 2), as two processes on one run would interleave
/// their logs.
pub fn lock_run_dir(dir: &Path) -> anyhow::Result<RunLock> {
    try_lock_run_dir(dir)?.ok_or_else(|| {
        bad_input(format!(
            "{}: another fivebar process is working on this run",
            dir.display()
        ))
    })
}

/// As [`lock_run_dir`], with `None` when another process holds the lock.
pub fn try_lock_run_dir(dir: &Path) -> anyhow::Result<Option<RunLock>> {
    use fs4::fs_std::FileExt;
    let path = dir.join(files::LOCK);
    let file = OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .with_context(|| format!("cannot create {}", path.display()))?;
    let locked = FileExt::try_lock_exclusive(&file)
        .with_context(|| format!("cannot lock {}", path.display()))?;
    if !locked {
        return Ok(None);
    }
    remove_stale_temporaries(dir);
    Ok(Some(RunLock { _file: file }))
}

/// Remove the `.<name>.tmp-<pid>` temporaries of the run's own files ([`files::WRITTEN`]) that a
/// process which no longer runs left behind (it was killed between writing and renaming). Other
/// files, and temporaries of live processes, are left alone: `--out` may be a shared directory.
fn remove_stale_temporaries(dir: &Path) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let name = name.to_string_lossy();
        let stale = files::WRITTEN.iter().any(|f| {
            name.strip_prefix(&format!(".{f}.tmp-"))
                .and_then(|pid| pid.parse::<u32>().ok())
                .is_some_and(|pid| !process_alive(pid))
        });
        if stale {
            let _ = fs::remove_file(entry.path());
        }
    }
}

/// Whether a process with this id runs (Linux: `/proc/<pid>` exists).
fn process_alive(pid: u32) -> bool {
    Path::new(&format!("/proc/{pid}")).exists()
}

/// Start a new run in `dir` (which must not hold a run).
pub fn start(cfg: &OptimizeConfig, dir: &Path, opts: &RunOptions) -> anyhow::Result<Outcome> {
    let config_text = format!(
        "# fivebar optimize run configuration. The same run again:\n#   {}\n\n{}",
        cfg.command_line(),
        toml::to_string(cfg).context("cannot serialise the configuration")?
    );
    write_atomic_str(&dir.join(files::CONFIG), &config_text)
        .with_context(|| format!("cannot write {}", dir.join(files::CONFIG).display()))?;
    let mut samples = samples_header();
    samples.push('\n');
    write_atomic_str(&dir.join(files::SAMPLES_PARTIAL), &samples)?;
    write_atomic_str(
        &dir.join(files::GENERATIONS_PARTIAL),
        &format!("{GENERATIONS_HEADER}\n"),
    )?;
    let problem = problem(cfg, opts);
    drive(
        cfg,
        dir,
        &problem,
        Start::New(Box::new(cfg.executor_config())),
        None,
        0.0,
        opts,
    )
}

/// Read the configuration of a run directory.
pub fn read_config(dir: &Path) -> anyhow::Result<OptimizeConfig> {
    let path = dir.join(files::CONFIG);
    let text = fs::read_to_string(&path).with_context(|| {
        format!(
            "{} is not a run directory (no {})",
            dir.display(),
            files::CONFIG
        )
    })?;
    toml::from_str(&text)
        .with_context(|| format!("{}: not a valid run configuration", path.display()))
}

/// Why a directory cannot be resumed, if it cannot.
pub fn check_resumable(dir: &Path) -> Result<(), String> {
    if !dir.is_dir() {
        return Err(format!("--resume {}: no such directory", dir.display()));
    }
    if !is_run_dir(dir) {
        return Err(format!(
            "--resume {}: not a run directory, or a run that never finished a generation (no {})",
            dir.display(),
            files::CHECKPOINT
        ));
    }
    let cp = load_checkpoint(dir).map_err(|e| format!("--resume {}: {e:#}", dir.display()))?;
    if cp.complete {
        return Err(format!(
            "--resume {}: this run is finished; its results are final (start a new run with --out)",
            dir.display()
        ));
    }
    let cfg = read_config(dir).map_err(|e| format!("--resume {}: {e:#}", dir.display()))?;
    if cfg != cp.config {
        return Err(format!(
            "--resume {}: {} differs from the configuration the run was started with; restore it \
             or start a new run",
            dir.display(),
            files::CONFIG
        ));
    }
    cfg.validate()
        .map_err(|e| format!("--resume {}: {}: {e}", dir.display(), files::CONFIG))?;
    if cp.state.config() != &cfg.executor_config() {
        return Err(format!(
            "--resume {}: {}: its optimiser configuration does not follow from {}",
            dir.display(),
            files::CHECKPOINT,
            files::CONFIG
        ));
    }
    cp.state
        .check()
        .map_err(|e| format!("--resume {}: {}: {e}", dir.display(), files::CHECKPOINT))?;
    for (name, len) in [
        (files::SAMPLES_PARTIAL, cp.samples_bytes),
        (files::GENERATIONS_PARTIAL, cp.generations_bytes),
    ] {
        let path = dir.join(name);
        let have = fs::metadata(&path)
            .map_err(|_| format!("--resume {}: {name} is missing", dir.display()))?
            .len();
        if have < len {
            return Err(format!(
                "--resume {}: {name} is shorter ({have} bytes) than the checkpoint records ({len} \
                 bytes)",
                dir.display()
            ));
        }
    }
    Ok(())
}

fn load_checkpoint(dir: &Path) -> anyhow::Result<Checkpoint> {
    let path = dir.join(files::CHECKPOINT);
    let bytes = fs::read(&path).with_context(|| format!("cannot read {}", path.display()))?;
    serde_json::from_slice(&bytes)
        .with_context(|| format!("{}: not a valid checkpoint", path.display()))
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
        cp.best,
        cp.elapsed_s,
        opts,
    )
}

fn truncate_to(path: &Path, len: u64) -> anyhow::Result<()> {
    let f = OpenOptions::new()
        .write(true)
        .open(path)
        .with_context(|| format!("cannot open {} to resume", path.display()))?;
    let have = f.metadata()?.len();
    if have < len {
        bail!(
            "{} is shorter ({have} bytes) than the checkpoint records ({len} bytes): cannot resume",
            path.display()
        );
    }
    f.set_len(len)?;
    Ok(())
}

fn problem(cfg: &OptimizeConfig, opts: &RunOptions) -> CodesignProblem {
    CodesignProblem {
        space: cfg.space(),
        source: opts.source.clone(),
        weights: cfg.weights(),
    }
}

fn append(path: &Path, text: &str) -> std::io::Result<u64> {
    let mut f = OpenOptions::new().append(true).open(path)?;
    f.write_all(text.as_bytes())?;
    Ok(f.metadata()?.len())
}

fn median(v: &[f64]) -> f64 {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| !x.is_nan()).collect();
    if s.is_empty() {
        return f64::NAN;
    }
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

fn progress(cfg: &OptimizeConfig, quiet: bool, done: u64) -> ProgressBar {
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

/// Where the optimiser starts from.
enum Start {
    New(Box<ExecutorConfig>),
    Resume(Box<ExecutorState>),
}

fn drive(
    cfg: &OptimizeConfig,
    dir: &Path,
    problem: &CodesignProblem,
    start: Start,
    best: Option<BestRecord>,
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
    let bar = progress(cfg, opts.quiet, done);
    let mut best = best;
    let observer = |r: &Report<'_, Sample>| -> Result<(), crate::cmaes::ObserverError> {
        let mut rows = String::new();
        for (i, s) in r.infos.iter().enumerate() {
            rows.push_str(&sample_row(r.generation, i, r.run, s));
            rows.push('\n');
            let better = s.eval.feasible
                && best
                    .as_ref()
                    .is_none_or(|b| s.eval.cost < b.sample.eval.cost);
            if better {
                best = Some(BestRecord {
                    generation: r.generation,
                    index: i,
                    x: r.xs[i].iter().copied().collect(),
                    sample: s.clone(),
                });
            }
        }
        let samples_bytes =
            append(&samples_path, &rows).map_err(|e| format!("{}: {e}", samples_path.display()))?;
        let feasible = r.infos.iter().filter(|s| s.eval.feasible).count();
        let gen_best = r.costs.iter().copied().fold(f64::INFINITY, f64::min);
        let elapsed = elapsed_before + started.elapsed().as_secs_f64();
        let (bc, bd, be) = best.as_ref().map_or((f64::NAN, f64::NAN, f64::NAN), |b| {
            (
                b.sample.eval.cost,
                b.sample.eval.distance_m,
                b.sample.eval.energy_j,
            )
        });
        let line = format!(
            "{},{},{},{},{},{},{},{},{},{},{},{:.3}\n",
            r.generation,
            r.run,
            r.popsize,
            r.evaluations,
            gen_best,
            median(r.costs),
            r.sigma,
            bc,
            bd,
            be,
            feasible,
            elapsed
        );
        let generations_bytes =
            append(&gens_path, &line).map_err(|e| format!("{}: {e}", gens_path.display()))?;
        let cp = Checkpoint {
            config: cfg.clone(),
            state: r.state.clone(),
            samples_bytes,
            generations_bytes,
            best: best.clone(),
            elapsed_s: elapsed,
            complete: false,
        };
        write_atomic(&cp_path, &serde_json::to_vec(&cp)?)
            .map_err(|e| format!("{}: {e}", cp_path.display()))?;
        bar.set_position(r.generation);
        bar.set_message(format!(
            "evals {} best cost {:.4} |x| {:.3} m E {:.2} J",
            r.evaluations,
            bc,
            bd.abs(),
            be
        ));
        Ok(())
    };
    let pool = crate::commands::common::thread_pool(opts.threads)?;
    // The executor is built inside the pool so that its parallel evaluation uses these threads.
    let result = pool.install(|| -> anyhow::Result<_> {
        let executor = match start {
            Start::New(config) => Executor::new(problem, *config)?,
            Start::Resume(state) => Executor::resume(problem, *state),
        };
        let mut executor = executor.observe_with(observer).stop_flag(opts.stop.clone());
        Ok(executor.run()?)
    })?;
    bar.finish_and_clear();
    let cp = load_checkpoint(dir)?;
    let best = cp.best.clone();
    let wall = started.elapsed().as_secs_f64();
    let outcome = Outcome {
        dir: dir.to_path_buf(),
        termination: result.termination,
        evaluations: result.evaluations,
        generations: result.generations,
        best,
        wall_s: wall,
        total_s: elapsed_before + wall,
    };
    super::outputs::write_all(cfg, dir, problem, &outcome)?;
    if result.termination != Termination::Interrupted {
        let done = Checkpoint {
            complete: true,
            ..cp
        };
        write_atomic(&cp_path, &serde_json::to_vec(&done)?)?;
        let _ = fs::remove_file(&samples_path);
        let _ = fs::remove_file(&gens_path);
    }
    Ok(outcome)
}
