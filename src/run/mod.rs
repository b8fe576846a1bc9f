//! The run layer every search shares (`optimize`, `front`, and `robustness` for its directory,
//! lock and progress): the run directory ([`dir`]: claiming a new one, [`lock`]: the lock that
//! keeps a second process out), its `config.toml` ([`config`]), the checkpoint and the resume
//! check ([`checkpoint`], with the search's [`RunKind`]), the append-only logs ([`log`]), the
//! progress bar ([`progress`]) and Ctrl-C ([`interrupt`]). A search is a solver and its outputs
//! on top: it starts or resumes a [`Run`], appends to its logs and checkpoints from its
//! observers, and publishes when the solver stops.
//!
//! Files of a run directory ([`files`]):
//! * `config.toml`: the resolved configuration (enough to rerun);
//! * `.lock`: locked (`flock`) by the process working on the run;
//! * `checkpoint.json`: the complete state, written atomically after every generation;
//! * `samples.csv`, `generations.csv`: while the run goes on, rows are appended to
//!   `.samples.partial.csv` / `.generations.partial.csv` (the checkpoint records their lengths,
//!   so a resume cuts off rows written after the last checkpoint); the published files are
//!   written atomically when the run ends or is interrupted;
//! * the search's own outputs.

pub mod checkpoint;
pub mod config;
pub mod dir;
pub mod error;
pub mod files;
pub mod interrupt;
pub mod lock;
pub mod log;
pub mod progress;

use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::ProgressBar;
use serde::Serialize;

pub use checkpoint::{check_resumable, is_run_dir, RunKind};
pub use error::{LaunchError, RunError, SearchError};
pub use lock::RunLock;
pub use log::AppendLog;

/// A run in progress: its directory, its two logs and its wall time.
#[derive(Debug)]
pub struct Run {
    /// The run directory.
    pub dir: PathBuf,
    /// `.samples.partial.csv`.
    pub samples: AppendLog,
    /// `.generations.partial.csv`.
    pub generations: AppendLog,
    /// Wall time before this process took the run over \[s\].
    pub elapsed_before: f64,
    started: Instant,
}

impl Run {
    /// Start a new run in `dir` (claimed and locked): `config.toml` under a header naming
    /// `again`, the line that runs it again, and the two logs with their headers.
    pub(crate) fn start<C: Serialize, S: AsRef<str>>(
        dir: &Path,
        command: &str,
        again: &str,
        config: &C,
        samples_header: &[S],
        generations_header: &[&str],
    ) -> Result<Run, RunError> {
        config::write_config(dir, command, again, config)?;
        Ok(Run {
            dir: dir.to_path_buf(),
            samples: AppendLog::create(dir.join(files::SAMPLES_PARTIAL), samples_header)?,
            generations: AppendLog::create(
                dir.join(files::GENERATIONS_PARTIAL),
                generations_header,
            )?,
            elapsed_before: 0.0,
            started: Instant::now(),
        })
    }

    /// Take up the run in `dir` from its checkpoint: the logs cut back to the lengths it records
    /// (`log_bytes`), the wall time so far `elapsed_s`.
    pub fn resume(dir: &Path, log_bytes: [u64; 2], elapsed_s: f64) -> Result<Run, RunError> {
        Ok(Run {
            dir: dir.to_path_buf(),
            samples: AppendLog::resume(dir.join(files::SAMPLES_PARTIAL), log_bytes[0])?,
            generations: AppendLog::resume(dir.join(files::GENERATIONS_PARTIAL), log_bytes[1])?,
            elapsed_before: elapsed_s,
            started: Instant::now(),
        })
    }

    /// Wall time of this process's part of the run \[s\].
    pub(crate) fn wall_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// Wall time over all sessions of the run \[s\].
    pub(crate) fn elapsed_s(&self) -> f64 {
        self.elapsed_before + self.wall_s()
    }

    /// The lengths of the two logs \[bytes\], as a checkpoint records them.
    pub(crate) fn log_bytes(&self) -> [u64; 2] {
        [self.samples.bytes(), self.generations.bytes()]
    }

    /// Publish `samples.csv` and `generations.csv` from the logs.
    pub(crate) fn publish_logs(&self) -> Result<(), RunError> {
        self.samples.publish(&self.dir.join(files::SAMPLES))?;
        self.generations.publish(&self.dir.join(files::GENERATIONS))
    }

    /// The run is final (its complete checkpoint written): remove the partial logs.
    pub(crate) fn finish(self) {
        self.samples.remove();
        self.generations.remove();
    }
}

/// Take over the run in `dir` to resume it: checked resumable before the lock (which writes
/// `.lock`, so a directory that is not a run is left untouched), locked, and checked again under
/// the lock (another process may have finished it meanwhile). Returns its configuration, its
/// checkpoint and the lock.
pub fn open_resumable<K: RunKind>(
    dir: &Path,
) -> Result<(K::Config, K::Checkpoint, RunLock), RunError> {
    check_resumable::<K>(dir)?;
    let held = lock::lock(dir, K::WRITTEN)?;
    let (cfg, cp) = check_resumable::<K>(dir)?;
    Ok((cfg, cp, held))
}

/// Claim the directory of a new run of kind `K` (see [`dir::claim`]): `out`, or the first free
/// `results/<default_name>`; a directory that holds a run of any kind is taken.
pub fn claim_new<K: RunKind>(
    out: Option<&Path>,
    default_name: &str,
) -> Result<(PathBuf, RunLock), RunError> {
    dir::claim(out, default_name, &is_run_dir, K::WRITTEN)
}

/// Run a search of kind `S` to its end in this process, as a front end does: claim the run
/// (`start`: a new one, or the one to resume), build or load its Stage-1 table
/// ([`ActuatorTable::cached`](crate::actuators::ActuatorTable::cached)), print the banner on
/// stderr unless `quiet`, run it, print its report on stdout. `reproduce` writes, from the
/// run's configuration (a resumed run's own), the lines its outputs name to run it again.
/// Returns the run directory and the outcome; [`Search::interrupted`] tells whether `stop`
/// ended it early.
pub fn launch<S: Search>(
    start: Start<S::Config>,
    threads: Option<usize>,
    quiet: bool,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    reproduce: impl FnOnce(&S::Config) -> Reproduce,
) -> Result<(PathBuf, S::Outcome), LaunchError> {
    let run = Claimed::<S>::claim(start).map_err(LaunchError::Claim)?;
    let (selection, variant) = S::rules(&run.config);
    let opts = RunOptions {
        threads,
        quiet,
        stop,
        table: crate::actuators::ActuatorTable::cached(selection, variant)
            .map_err(LaunchError::Table)?,
        reproduce: reproduce(&run.config),
    };
    if !quiet {
        eprintln!("{}", S::banner(&run.config, &run.dir));
    }
    let dir = run.dir.clone();
    let outcome = run.run(&opts).map_err(LaunchError::Search)?;
    print!("{}", S::report(&outcome));
    Ok((dir, outcome))
}

/// Options of a run that do not change its results.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Evaluation threads (`None`: one per core).
    pub threads: Option<usize>,
    /// No progress bar.
    pub quiet: bool,
    /// Raised on Ctrl-C: stop after the current generation.
    pub stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    /// The Stage-1 actuator table of the run's selection rule and variant.
    pub table: std::sync::Arc<crate::actuators::ActuatorTable>,
    /// What the outputs say to run it, or one of its designs, again.
    pub reproduce: Reproduce,
}

/// What a run's outputs say to do again, in the terms of whoever started the run: the command
/// line writes its commands, a program its calls. The library writes these lines where they
/// belong (`config.toml`'s header, `summary.md`, the header of each design file) and never
/// composes one itself, so that it names no front end's syntax. An empty line is left out.
#[derive(Debug, Clone, Default)]
pub struct Reproduce {
    /// The whole run again, from nothing.
    pub run: String,
    /// One design file of the run evaluated again as the run scored it, `{design}` standing for
    /// the file's path from the run directory.
    pub evaluate: String,
}

impl Reproduce {
    /// The line that evaluates the design file `design` (a path from the run directory) again.
    pub(crate) fn evaluate(&self, design: &str) -> String {
        self.evaluate.replace("{design}", design)
    }
}

/// A search on the run layer: a kind of run with its solver and outputs (`optimize`, `front`).
/// The run layer drives every search the same way ([`Claimed::run`]): the state of a new run
/// ([`Search::fresh`], before anything is written) or of the checkpoint ([`Search::restored`]),
/// the run directory's `config.toml` and logs, the progress bar, the solvers on the run's
/// thread pool with the search's observers ([`Search::search`]), the published logs, then the
/// search's outputs and its final checkpoint ([`Search::conclude`]); what differs between the
/// searches is these steps' data.
pub trait Search: RunKind {
    /// How a run ended.
    type Outcome: Send;
    /// The problem the run's solvers search.
    type Problem: Sync;
    /// What a run carries into its search: its solvers' state and its records so far.
    type State: Send;
    /// What the search hands to the outputs when its solvers stop.
    type Searched: Send;
    /// The columns of the run's `generations.csv`.
    const GENERATIONS_HEADER: &'static [&'static str];
    /// The name of a new run's default directory (`results/<name>`).
    fn default_name(config: &Self::Config) -> String;
    /// The Stage-1 rules of the run's actuator table.
    fn rules(config: &Self::Config) -> (crate::actuators::Selection, crate::actuators::Variant);
    /// One line on what the run is about to do (the command prints it on stderr).
    fn banner(config: &Self::Config, dir: &Path) -> String;
    /// The problem of `config` on the run's Stage-1 table.
    fn problem(config: &Self::Config, opts: &RunOptions) -> Self::Problem;
    /// The columns of the run's `samples.csv`.
    fn samples_header(problem: &Self::Problem) -> Vec<String>;
    /// The state of a new run.
    fn fresh(config: &Self::Config, problem: &Self::Problem) -> Result<Self::State, SearchError>;
    /// The state a checkpoint holds.
    fn restored(checkpoint: Self::Checkpoint) -> Self::State;
    /// The run's progress bar, at the state's position.
    fn progress(config: &Self::Config, state: &Self::State, quiet: bool) -> ProgressBar;
    /// Run the solvers from `state` until they stop (the budget, or the stop flag), logging and
    /// checkpointing every generation; on the run's thread pool.
    fn search(
        config: &Self::Config,
        run: Run,
        problem: &Self::Problem,
        state: Self::State,
        bar: &ProgressBar,
        opts: &RunOptions,
    ) -> Result<(Run, Self::Searched), SearchError>;
    /// After the logs are published: write the outputs and, unless the run was interrupted,
    /// the final checkpoint. Returns the outcome and whether the run is complete.
    fn conclude(
        config: &Self::Config,
        run: &Run,
        problem: &Self::Problem,
        searched: Self::Searched,
        opts: &RunOptions,
    ) -> Result<(Self::Outcome, bool), SearchError>;
    /// The outcome in a few lines (the command prints them).
    fn report(outcome: &Self::Outcome) -> String;
    /// The generations done, if Ctrl-C stopped the run.
    fn interrupted(outcome: &Self::Outcome) -> Option<u64>;
}

/// Where a search run starts.
#[derive(Debug, Clone)]
pub enum Start<C> {
    /// A new run with this (validated) configuration, in `out` or the first free default
    /// directory.
    New {
        /// The configuration.
        config: C,
        /// The directory asked for.
        out: Option<PathBuf>,
    },
    /// The interrupted run in this directory, with its own configuration.
    Resume(PathBuf),
}

/// A run of `S` claimed (new) or taken over (to resume) and locked, ready to go: the lock is
/// held until [`Claimed::run`] has written the outputs.
#[derive(Debug)]
pub struct Claimed<S: Search> {
    /// The run's configuration (a resumed run's own).
    pub config: S::Config,
    /// The run directory.
    pub dir: PathBuf,
    checkpoint: Option<S::Checkpoint>,
    _lock: RunLock,
}

impl<S: Search> Claimed<S> {
    /// Claim the directory of a new run ([`claim_new`]) or take over the run to resume
    /// ([`open_resumable`]).
    pub fn claim(start: Start<S::Config>) -> Result<Self, RunError> {
        Ok(match start {
            Start::New { config, out } => {
                let (dir, lock) = claim_new::<S>(out.as_deref(), &S::default_name(&config))?;
                Claimed {
                    config,
                    dir,
                    checkpoint: None,
                    _lock: lock,
                }
            }
            Start::Resume(dir) => {
                let (config, checkpoint, lock) = open_resumable::<S>(&dir)?;
                Claimed {
                    config,
                    dir,
                    checkpoint: Some(checkpoint),
                    _lock: lock,
                }
            }
        })
    }

    /// Run the search to its end (or to Ctrl-C) and write its outputs: the one driver of every
    /// search ([`Search`]).
    pub fn run(self, opts: &RunOptions) -> Result<S::Outcome, SearchError> {
        let config = &self.config;
        let problem = S::problem(config, opts);
        let (run, state) = match self.checkpoint {
            Some(cp) => {
                let run = Run::resume(&self.dir, S::log_bytes(&cp), S::elapsed_s(&cp))?;
                (run, S::restored(cp))
            }
            None => {
                // The state first: a configuration its solver refuses leaves nothing written.
                let state = S::fresh(config, &problem)?;
                let run = Run::start(
                    &self.dir,
                    S::COMMAND,
                    &opts.reproduce.run,
                    config,
                    &S::samples_header(&problem),
                    S::GENERATIONS_HEADER,
                )?;
                (run, state)
            }
        };
        let bar = S::progress(config, &state, opts.quiet);
        let pool = crate::parallel::thread_pool(opts.threads)?;
        let (run, searched) =
            pool.install(|| S::search(config, run, &problem, state, &bar, opts))?;
        bar.finish_and_clear();
        run.publish_logs()?;
        let (outcome, complete) =
            pool.install(|| S::conclude(config, &run, &problem, searched, opts))?;
        if complete {
            run.finish();
        }
        Ok(outcome)
    }
}
