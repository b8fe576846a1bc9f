//! Running a sweep: reading and checking the sweep file, the tasks on this machine or as a
//! Slurm job array, one task by index (what each array task runs), and how the sweep ended.
//! The command line (`fivebar sweep`) parses the arguments and prints what these return.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use super::error::SweepError;
use super::file::{Sweep, SweepCommand};
use super::launcher::Launcher;
use super::local::{self, Event};
use super::slurm::{self, SlurmOptions};
use super::status::{self, State};
use super::task::{self, run_state, Outcome, RunState, TaskEnv};
use super::{default_dir, prepare, Manifest};

/// Read and check the sweep file `file`: the file itself, then each task's arguments (after the
/// command's name) with the launcher's check, the command's own argument parser. Returns the
/// sweep and the file's text.
pub fn load(file: &Path, launcher: &dyn Launcher) -> Result<(Sweep, String), SweepError> {
    let text = std::fs::read_to_string(file).map_err(|e| SweepError::Unreadable {
        path: file.to_path_buf(),
        message: e.to_string(),
    })?;
    let sweep = Sweep::parse(&text, &file.display().to_string())?;
    for t in sweep.tasks() {
        let args = launcher
            .start(sweep.command, t, Path::new("x"), 1)
            .into_iter()
            .skip(1)
            .collect();
        launcher
            .check(sweep.command, args)
            .map_err(|why| SweepError::Task {
                file: file.to_path_buf(),
                index: t.index,
                name: t.name.clone(),
                why,
            })?;
    }
    Ok((sweep, text))
}

/// The plan of a sweep: a header line, then one line per task (index, name, the command line it
/// runs in `dir` with `threads` threads).
pub fn plan(sweep: &Sweep, dir: &Path, threads: usize, launcher: &dyn Launcher) -> String {
    use std::fmt::Write as _;
    let mut s = format!(
        "sweep {}: {} of fivebar {} ({}), in {}\n",
        sweep.name,
        super::plural(sweep.tasks().len(), "task"),
        sweep.command,
        sweep
            .axes
            .iter()
            .map(|x| format!("{} ×{}", x.flag, x.values.len()))
            .collect::<Vec<_>>()
            .join(", "),
        dir.display()
    );
    let width = sweep
        .tasks()
        .iter()
        .map(|t| t.name.len())
        .fold(4, usize::max);
    let _ = writeln!(s, "{:>5}  {:width$}  command", "index", "task");
    for t in sweep.tasks() {
        let mut line = vec!["fivebar".to_string()];
        line.extend(launcher.start(sweep.command, t, &dir.join(&t.name), threads));
        let _ = writeln!(
            s,
            "{:>5}  {:width$}  {}",
            t.index,
            t.name,
            super::file::shell_line(&line)
        );
    }
    s
}

/// The sweep directory: `out`, else `results/sweeps/<name>`.
pub fn sweep_dir(out: Option<&Path>, sweep: &Sweep) -> PathBuf {
    out.map_or_else(|| default_dir(&sweep.name), Path::to_path_buf)
}

/// How a sweep's tasks ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Ending {
    /// Every task is done; `next` says what to look at.
    AllDone {
        name: String,
        tasks: usize,
        dir: PathBuf,
        next: String,
    },
    /// Some are not: each named with its state and reason.
    NotDone {
        dir: PathBuf,
        total: usize,
        not_done: Vec<String>,
    },
    /// Ctrl-C stopped the sweep.
    Interrupted { done: usize, total: usize },
}

impl std::fmt::Display for Ending {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Ending::AllDone {
                name,
                tasks,
                dir,
                next,
            } => write!(
                f,
                "sweep {name}: all {tasks} tasks done in {} ({next})",
                dir.display()
            ),
            Ending::NotDone {
                dir,
                total,
                not_done,
            } => write!(
                f,
                "{} of {total} tasks not done: {}; see fivebar sweep status {}",
                not_done.len(),
                not_done.join(", "),
                dir.display()
            ),
            Ending::Interrupted { done, total } => write!(
                f,
                "sweep interrupted with {done} of {total} tasks done; run it again to go on"
            ),
        }
    }
}

/// How the sweep in `dir` stands after its tasks ran (`interrupted`: Ctrl-C stopped it).
pub(crate) fn ending(dir: &Path, interrupted: bool) -> Result<Ending, SweepError> {
    let st = status::status(dir)?;
    if interrupted {
        return Ok(Ending::Interrupted {
            done: st.counts.done,
            total: st.tasks.len(),
        });
    }
    let not_done: Vec<String> = st
        .tasks
        .iter()
        .filter(|t| t.state != State::Done)
        .map(|t| match &t.reason {
            Some(r) => format!("{} ({}: {r})", t.name, t.state.name()),
            None => format!("{} ({})", t.name, t.state.name()),
        })
        .collect();
    if !not_done.is_empty() {
        return Ok(Ending::NotDone {
            dir: dir.to_path_buf(),
            total: st.tasks.len(),
            not_done,
        });
    }
    // `report` aggregates optimize sweeps; the tasks of the others are compared directly.
    let next = match st.command {
        SweepCommand::Optimize => format!("fivebar report {}", dir.display()),
        SweepCommand::Front => format!("compare the fronts: fivebar report {}/*/", dir.display()),
        SweepCommand::Robustness => format!("each task's summary.md in {}", dir.display()),
    };
    Ok(Ending::AllDone {
        name: st.name,
        tasks: st.tasks.len(),
        dir: dir.to_path_buf(),
        next,
    })
}

/// A local sweep about to run: its manifest and each task's threads.
pub struct LocalSweep {
    /// The sweep's manifest (its directory prepared).
    pub manifest: Manifest,
    /// The sweep directory.
    pub dir: PathBuf,
    /// Tasks at a time.
    pub jobs: usize,
    /// Evaluation threads of each task.
    pub threads: usize,
}

/// Prepare the sweep directory `dir` for a local run of `jobs` tasks at a time.
pub fn prepare_local(
    dir: &Path,
    sweep: &Sweep,
    text: &str,
    jobs: usize,
) -> Result<LocalSweep, SweepError> {
    Ok(LocalSweep {
        manifest: prepare(dir, sweep, text)?,
        dir: dir.to_path_buf(),
        jobs,
        threads: local::threads_per_task(local::cores(), jobs),
    })
}

/// Run the tasks of a prepared local sweep (`on_event` hears of each as it ends), until they
/// are all dealt with or `stop` is raised; then how the sweep stands.
pub fn run_local(
    s: &LocalSweep,
    launcher: &dyn Launcher,
    stop: &AtomicBool,
    on_event: &(dyn Fn(Event) + Sync),
) -> Result<Ending, SweepError> {
    let env = TaskEnv {
        launcher,
        sweep_dir: &s.dir,
        command: s.manifest.command,
        threads: s.threads,
        slurm_job: None,
    };
    local::run_all(&env, &s.manifest, s.jobs, stop, on_event);
    ending(&s.dir, stop.load(std::sync::atomic::Ordering::SeqCst))
}

/// What a Slurm submission did.
#[derive(Debug, Clone, PartialEq)]
pub enum Submission {
    /// Every task was done already: nothing submitted.
    NothingToDo {
        name: String,
        tasks: usize,
        dir: PathBuf,
    },
    /// The script was written, not submitted.
    DryRun {
        script: PathBuf,
        array: String,
        todo: usize,
        tasks: usize,
    },
    /// The array was submitted (and, if waited for, how the sweep ended).
    Submitted {
        job: String,
        script: PathBuf,
        array: String,
        todo: usize,
        tasks: usize,
        dir: PathBuf,
        ending: Option<Ending>,
    },
}

impl std::fmt::Display for Submission {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Submission::NothingToDo { name, tasks, dir } => write!(
                f,
                "sweep {name}: all {tasks} tasks are done in {}; nothing to submit",
                dir.display()
            ),
            Submission::DryRun {
                script,
                array,
                todo,
                tasks,
            } => write!(
                f,
                "wrote {} (array {array}, {todo} of {tasks} tasks); submit it with: sbatch {}",
                script.display(),
                script.display()
            ),
            Submission::Submitted {
                job,
                script,
                array,
                todo,
                tasks,
                dir,
                ..
            } => write!(
                f,
                "submitted job array {job} ({array}: {todo} of {tasks} tasks) from {}; follow it \
                 with fivebar sweep status {}",
                script.display(),
                dir.display()
            ),
        }
    }
}

/// Submit the tasks of the sweep that are not done as a Slurm job array from `dir`: the script
/// names the sweep directory and the working directory by absolute path (checked before
/// anything is written); a new submission is refused while an earlier array of the sweep is
/// still queued or running. `dry_run` writes the script only; `wait` follows the array to its
/// end.
pub fn submit(
    dir: &Path,
    sweep: &Sweep,
    text: &str,
    opts: &SlurmOptions,
    launcher: &dyn Launcher,
    dry_run: bool,
    wait: bool,
) -> Result<Submission, SweepError> {
    let abs = std::path::absolute(dir).map_err(|e| SweepError::io(dir, "resolve", e))?;
    let cwd = std::env::current_dir()
        .map_err(|e| SweepError::io(Path::new("."), "read the working directory", e))?;
    for (what, p) in [
        ("the sweep directory", &abs),
        ("the working directory", &cwd),
    ] {
        slurm::check_sbatch_value(what, &p.display().to_string()).map_err(SweepError::Value)?;
    }
    let manifest = prepare(dir, sweep, text)?;
    let jobs = slurm::read_jobs(dir)?;
    if !dry_run && !jobs.jobs.is_empty() {
        let queued = slurm::active_all(&jobs.ids(), &slurm::job_name(&manifest.name))?;
        if let Some(q) = queued.first() {
            return Err(SweepError::NotASweep {
                dir: dir.to_path_buf(),
                why: format!(
                    "job {} of this sweep is still queued or running ({} tasks); wait for it or \
                     scancel {}",
                    q.array_job,
                    queued.len(),
                    q.array_job
                ),
            });
        }
    }
    let todo: Vec<usize> = manifest
        .tasks
        .iter()
        .filter(|t| run_state(&dir.join(&t.name)) != RunState::Complete)
        .map(|t| t.index)
        .collect();
    let tasks = manifest.tasks.len();
    if todo.is_empty() {
        return Ok(Submission::NothingToDo {
            name: manifest.name,
            tasks,
            dir: dir.to_path_buf(),
        });
    }
    let script_text = slurm::script(launcher, &abs, &cwd, &manifest.name, &todo, opts);
    let script = slurm::write_script(dir, &script_text)?;
    let array = slurm::array_spec(&todo, opts.limit);
    if dry_run {
        return Ok(Submission::DryRun {
            script,
            array,
            todo: todo.len(),
            tasks,
        });
    }
    let job = slurm::submit(&script)?;
    slurm::record_job(dir, &job, &array, &todo)?;
    let ending = if wait {
        slurm::wait(
            &job,
            &slurm::job_name(&manifest.name),
            Duration::from_millis(500),
        )?;
        Some(ending(dir, false)?)
    } else {
        None
    };
    Ok(Submission::Submitted {
        job,
        script,
        array,
        todo: todo.len(),
        tasks,
        dir: dir.to_path_buf(),
        ending,
    })
}

/// The evaluation threads of one task: `given`, else `$SLURM_CPUS_PER_TASK`, else one per
/// core.
pub fn task_threads(given: Option<usize>) -> usize {
    if let Some(t) = given {
        return t;
    }
    std::env::var("SLURM_CPUS_PER_TASK")
        .ok()
        .and_then(|v| v.trim().parse::<usize>().ok())
        .filter(|&t| (1..=crate::parallel::MAX_THREADS).contains(&t))
        .unwrap_or_else(local::cores)
}

/// Run task `index` of the sweep in `dir` (the index is checked before anything is written):
/// the task, and what happened to it.
pub fn run_index(
    dir: &Path,
    sweep: &Sweep,
    text: &str,
    index: usize,
    threads: usize,
    launcher: &dyn Launcher,
) -> Result<(super::Task, Result<Outcome, SweepError>), SweepError> {
    Manifest::of(sweep).task(index)?;
    let manifest = prepare(dir, sweep, text)?;
    let task = manifest.task(index)?.clone();
    let env = TaskEnv {
        launcher,
        sweep_dir: dir,
        command: manifest.command,
        threads,
        slurm_job: slurm::own_job(),
    };
    let outcome = task::run_task(&env, &task);
    Ok((task, outcome))
}

/// How one task run by `sweep task` ended, for the exit status of that command.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TaskEnding {
    /// Done (now or before), or left alone because another process works on it.
    Fine,
    /// Its command was interrupted (Ctrl-C, or Slurm's signal): run it again to resume.
    Interrupted(String),
    /// Its command failed, and why.
    Failed(String),
}

impl TaskEnding {
    /// How `task` ended with `outcome`.
    pub fn of(task: &super::Task, outcome: &Outcome) -> TaskEnding {
        let Outcome::Ran(att) = outcome else {
            return TaskEnding::Fine;
        };
        match att.exit_code {
            _ if att.succeeded() => TaskEnding::Fine,
            Some(130) => TaskEnding::Interrupted(format!(
                "task {} ({}) interrupted; run it again to resume",
                task.index, task.name
            )),
            _ => TaskEnding::Failed(format!(
                "task {} ({}) failed: {}",
                task.index,
                task.name,
                att.reason.as_deref().unwrap_or("?")
            )),
        }
    }
}

impl LocalSweep {
    /// The line a local sweep starts with: its tasks, how many at a time, where.
    pub fn banner(&self) -> String {
        format!(
            "fivebar sweep: {} of fivebar {}, {} at a time with {} each → {}",
            super::plural(self.manifest.tasks.len(), "task"),
            self.manifest.command,
            self.jobs,
            super::plural(self.threads, "thread"),
            self.dir.display()
        )
    }
}
