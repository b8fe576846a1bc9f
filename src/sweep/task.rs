//! One task of a sweep: run `fivebar <command>` as a subprocess in the task's run directory,
//! afresh or resumed, and record the attempt.
//!
//! The task directory is the command's own run directory, so the command's machinery decides
//! what can be done with it: a complete checkpoint is final (the task is skipped), an
//! incomplete one is continued with `--resume`, and a directory without a checkpoint is
//! started afresh with `--out`. While it works on a task, the sweep process holds
//! `.sweep.lock` in the task directory (so that two sweep processes never run one task, nor
//! write its record at once); a task whose lock (`.sweep.lock`, or the command's own `.lock`) is
//! held by another process is left alone.
//!
//! Each attempt appends the command's stdout and stderr to `task.log`, between a header line
//! (`== <time> attempt N on <host> …: <command line>`) and a trailer (`== <time> exit N after
//! S s`), and writes `task.json` (a [`TaskRecord`]) when it starts and when it ends.

use std::fs::{self, File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::os::unix::process::ExitStatusExt;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use fs4::fs_std::FileExt;
use serde::{Deserialize, Serialize};

use super::error::SweepError;
use super::file::{shell_line, SweepCommand, Task};
use super::launcher::Launcher;
use super::{files, hostname, unix_now, utc};
use crate::fsutil::write_atomic;
use crate::run::files as run_files;

/// What the run directory of a task holds, as far as the sweep needs to know.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum RunState {
    /// No checkpoint: nothing to continue; a task starts afresh.
    NoRun,
    /// A checkpoint whose run is not finished: a task resumes it.
    Interrupted,
    /// A complete checkpoint: the run's results are final.
    Complete,
    /// A checkpoint that cannot be read (the message says why); the command's resume decides.
    Unreadable(String),
}

/// What the sweep reads from a checkpoint: whether the run finished.
#[derive(Debug, Deserialize)]
struct CheckpointStatus {
    complete: bool,
}

/// The state of the run in `dir`.
pub(crate) fn run_state(dir: &Path) -> RunState {
    let path = dir.join(run_files::CHECKPOINT);
    if !path.is_file() {
        // A robustness study has no checkpoint (it is not resumable; a task re-runs it): its
        // `summary.json`, written last, marks it whole.
        if dir.join("robustness.csv").is_file() && dir.join("summary.json").is_file() {
            return RunState::Complete;
        }
        return RunState::NoRun;
    }
    match fs::read(&path)
        .map_err(|e| e.to_string())
        .and_then(|b| serde_json::from_slice::<CheckpointStatus>(&b).map_err(|e| e.to_string()))
    {
        Ok(s) if s.complete => RunState::Complete,
        Ok(_) => RunState::Interrupted,
        Err(e) => RunState::Unreadable(format!("{}: {e}", path.display())),
    }
}

/// Whether another process holds the `flock` on `path` (false if the file does not exist).
/// The probe takes a shared lock for a moment; a process that tries to take the lock in that
/// moment is refused, so [`run_task`] retries (see there).
pub fn lock_held(path: &Path) -> bool {
    let Ok(f) = File::open(path) else {
        return false;
    };
    match FileExt::try_lock_shared(&f) {
        Ok(true) => {
            let _ = FileExt::unlock(&f);
            false
        }
        Ok(false) => true,
        Err(_) => false,
    }
}

/// Take the exclusive lock on `path` (created if absent), trying for a little while (a status
/// probe may hold it for a moment); `None` if another process holds it.
fn acquire(path: &Path) -> Result<Option<File>, SweepError> {
    let f = OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(path)
        .map_err(|e| SweepError::io(path, "create", e))?;
    for _ in 0..LOCK_TRIES {
        if FileExt::try_lock_exclusive(&f).map_err(|e| SweepError::io(path, "lock", e))? {
            return Ok(Some(f));
        }
        std::thread::sleep(LOCK_RETRY);
    }
    Ok(None)
}

const LOCK_TRIES: usize = 5;
const LOCK_RETRY: Duration = Duration::from_millis(40);

/// How an attempt ran the command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// `--out`: a new run.
    Start,
    /// `--resume`: the interrupted run continued.
    Resume,
}

/// Whether the attempt's process is still at work or has ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RecordState {
    /// Started and not (yet) recorded as ended; if no lock is held, its process died.
    Running,
    /// Ended; the exit status is recorded.
    Exited,
}

/// `task.json`: the last attempt at a task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskRecord {
    /// The task's index.
    pub index: usize,
    /// The task's name.
    pub name: String,
    /// Attempts made so far (this one included).
    pub attempt: u32,
    /// How it ran the command.
    pub mode: Mode,
    /// The command line (the binary, then the arguments).
    pub command: Vec<String>,
    /// Host of the process.
    pub host: String,
    /// Process id of the sweep process that ran it.
    pub pid: u32,
    /// Slurm job of the attempt (`<array job>_<task>`), if it ran under Slurm.
    pub slurm_job: Option<String>,
    /// Running or exited.
    pub state: RecordState,
    /// Start [s since the Unix epoch].
    pub started_unix: f64,
    /// End [s since the Unix epoch].
    pub ended_unix: Option<f64>,
    /// Exit code of the command, if it exited.
    pub exit_code: Option<i32>,
    /// The signal that ended it, if one did.
    pub signal: Option<i32>,
    /// Why it failed (its last `fivebar: error:` line, or how it ended); none on success.
    pub reason: Option<String>,
}

/// Read `task.json` of a task directory, if there is a readable one.
pub(crate) fn read_record(dir: &Path) -> Option<TaskRecord> {
    let text = fs::read_to_string(dir.join(files::TASK_RECORD)).ok()?;
    serde_json::from_str(&text).ok()
}

fn write_record(dir: &Path, rec: &TaskRecord) -> Result<(), SweepError> {
    let path = dir.join(files::TASK_RECORD);
    let json = serde_json::to_string_pretty(rec)
        .map_err(|e| SweepError::io(&path, "serialise the task record", e))?;
    write_atomic(&path, format!("{json}\n").as_bytes())
        .map_err(|e| SweepError::io(&path, "write", e))
}

/// Where and how a task runs.
#[derive(Clone)]
pub struct TaskEnv<'a> {
    /// The program the task runs, and its arguments.
    pub launcher: &'a dyn Launcher,
    /// The sweep directory.
    pub sweep_dir: &'a Path,
    /// The command of the sweep.
    pub command: SweepCommand,
    /// `--threads` of the command.
    pub threads: usize,
    /// The Slurm job of this process (`<array job>_<task>`), if any.
    pub slurm_job: Option<String>,
}

/// How a call of [`run_task`] went.
/// (See [`Outcome::describe`] for the one-line account the sweep prints.)
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// The run was already complete: nothing was done.
    AlreadyDone,
    /// Another process works on the task (the message says which lock is held): left alone.
    Busy(String),
    /// The command ran.
    Ran(Attempt),
}

/// One attempt that ran the command.
#[derive(Debug, Clone, PartialEq)]
pub struct Attempt {
    /// Started or resumed.
    pub mode: Mode,
    /// Exit code, if the command exited.
    pub exit_code: Option<i32>,
    /// Why it failed, if it did.
    pub reason: Option<String>,
    /// Wall time \[s\].
    pub wall_s: f64,
    /// Whether the run is complete now.
    pub complete: bool,
}

impl Attempt {
    /// Whether the command succeeded and left a complete run.
    pub(crate) fn succeeded(&self) -> bool {
        self.exit_code == Some(0) && self.complete
    }
}

/// The message of a command that found its run locked by another process (see
/// [`crate::run::lock::lock`]).
const RUN_LOCKED: &str = "another fivebar process is working on this run";

/// Run `task` once: skip it if its run is complete, leave it alone if another process works on
/// it, else run the command (resumed if it has an interrupted run, afresh otherwise) and wait
/// for it. An error is the sweep's own failure (a file it cannot write, a command it cannot
/// start); the command's failure is an [`Attempt`] with its reason.
pub fn run_task(env: &TaskEnv, task: &Task) -> Result<Outcome, SweepError> {
    let dir = env.sweep_dir.join(&task.name);
    fs::create_dir_all(&dir).map_err(|e| SweepError::io(&dir, "create", e))?;
    let Some(_sweep_lock) = acquire(&dir.join(files::TASK_LOCK))? else {
        return Ok(Outcome::Busy(
            "another sweep process works on this task".into(),
        ));
    };
    if run_state(&dir) == RunState::Complete {
        return Ok(Outcome::AlreadyDone);
    }
    let previous = read_record(&dir).map_or(0, |r| r.attempt);
    let mut tries = 0;
    loop {
        // The command's own lock: held means a process the sweep does not know of works here.
        // Taking it for a moment also clears what a killed run left half-written.
        match crate::run::lock::try_lock(&dir, &[])? {
            Some(lock) => drop(lock),
            None => return Ok(Outcome::Busy(format!("{RUN_LOCKED} (its .lock is held)"))),
        }
        let attempt = run_once(env, task, &dir, previous + 1)?;
        // The command is refused its lock if a status probe held it at that moment: try again.
        tries += 1;
        let locked_out = attempt.exit_code == Some(2)
            && attempt
                .reason
                .as_deref()
                .is_some_and(|r| r.contains(RUN_LOCKED));
        if !locked_out || tries >= LOCK_TRIES {
            return Ok(Outcome::Ran(attempt));
        }
        std::thread::sleep(LOCK_RETRY);
    }
}

fn run_once(env: &TaskEnv, task: &Task, dir: &Path, attempt: u32) -> Result<Attempt, SweepError> {
    let (mode, args) = match run_state(dir) {
        RunState::NoRun => (
            Mode::Start,
            env.launcher.start(env.command, task, dir, env.threads),
        ),
        _ => (
            Mode::Resume,
            env.launcher.resume(env.command, dir, env.threads),
        ),
    };
    let exe = env.launcher.program();
    let mut command = vec![exe.display().to_string()];
    command.extend(args.iter().cloned());
    let log_path = dir.join(files::TASK_LOG);
    let mut log = OpenOptions::new()
        .create(true)
        .append(true)
        .open(&log_path)
        .map_err(|e| SweepError::io(&log_path, "open", e))?;
    let start_offset = log.metadata().map(|m| m.len()).unwrap_or(0);
    let t0 = Instant::now();
    let mut rec = TaskRecord {
        index: task.index,
        name: task.name.clone(),
        attempt,
        mode,
        command: command.clone(),
        host: hostname(),
        pid: std::process::id(),
        slurm_job: env.slurm_job.clone(),
        state: RecordState::Running,
        started_unix: unix_now(),
        ended_unix: None,
        exit_code: None,
        signal: None,
        reason: None,
    };
    writeln!(
        log,
        "== {} attempt {attempt} on {} (pid {}{}): {}",
        utc(rec.started_unix),
        rec.host,
        rec.pid,
        env.slurm_job
            .as_ref()
            .map(|j| format!(", Slurm job {j}"))
            .unwrap_or_default(),
        shell_line(&command)
    )
    .map_err(|e| SweepError::io(&log_path, "write", e))?;
    write_record(dir, &rec)?;
    let clone = || {
        log.try_clone()
            .map_err(|e| SweepError::io(&log_path, "open", e))
    };
    let status = Command::new(exe)
        .args(&args)
        .stdin(Stdio::null())
        .stdout(clone()?)
        .stderr(clone()?)
        .status()
        .map_err(|e| SweepError::io(exe, "run", e))?;
    let wall_s = t0.elapsed().as_secs_f64();
    rec.state = RecordState::Exited;
    rec.ended_unix = Some(unix_now());
    rec.exit_code = status.code();
    rec.signal = status.signal();
    let complete = run_state(dir) == RunState::Complete;
    if !(status.success() && complete) {
        rec.reason = Some(failure_reason(
            &log_path,
            start_offset,
            status.code(),
            status.signal(),
            complete,
        ));
    }
    writeln!(
        log,
        "== {} {} after {wall_s:.1} s",
        utc(rec.ended_unix.unwrap_or(0.0)),
        match (status.code(), status.signal()) {
            (Some(c), _) => format!("exit {c}"),
            (None, Some(s)) => format!("killed by signal {s}"),
            _ => "ended".to_string(),
        }
    )
    .map_err(|e| SweepError::io(&log_path, "write", e))?;
    write_record(dir, &rec)?;
    Ok(Attempt {
        mode,
        exit_code: status.code(),
        reason: rec.reason,
        wall_s,
        complete,
    })
}

/// Why an attempt failed: the last `fivebar: error:` line the command wrote in this attempt,
/// else how it ended.
fn failure_reason(
    log: &Path,
    from: u64,
    code: Option<i32>,
    signal: Option<i32>,
    complete: bool,
) -> String {
    let mut text = String::new();
    if let Ok(mut f) = File::open(log) {
        if f.seek(SeekFrom::Start(from)).is_ok() {
            let _ = f.take(1 << 20).read_to_string(&mut text);
        }
    }
    let error = text
        .lines()
        .rev()
        .find_map(|l| l.strip_prefix("fivebar: error: "))
        .map(str::to_string);
    match (error, code, signal) {
        (Some(e), _, _) => e,
        (None, _, Some(s)) => format!("killed by signal {s}"),
        (None, Some(0), _) if !complete => {
            "the command exited 0 but its run is not complete".to_string()
        }
        (None, Some(c), _) => format!("exited with status {c}"),
        (None, None, None) => "ended without an exit status".to_string(),
    }
}

impl Outcome {
    /// One line on what happened to a task (`done in 3.2 s`, `failed (exit 2): …`); an error is
    /// the sweep's own failure on it.
    pub fn describe(o: &Result<Outcome, String>) -> String {
        match o {
            Ok(Outcome::AlreadyDone) => "done already, skipped".into(),
            Ok(Outcome::Busy(why)) => format!("left alone: {why}"),
            Ok(Outcome::Ran(a)) => {
                let how = match a.mode {
                    Mode::Start => "",
                    Mode::Resume => " (resumed)",
                };
                if a.succeeded() {
                    format!("done{how} in {:.1} s", a.wall_s)
                } else {
                    format!(
                        "failed{how} (exit {}): {}",
                        a.exit_code.map_or("-".into(), |c| c.to_string()),
                        a.reason.as_deref().unwrap_or("?")
                    )
                }
            }
            Err(e) => format!("error: {e}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reasons_come_from_the_attempts_own_error_line() {
        let tmp = tempfile::tempdir().unwrap();
        let log = tmp.path().join("task.log");
        fs::write(&log, "fivebar: error: old attempt\n").unwrap();
        let from = fs::metadata(&log).unwrap().len();
        assert_eq!(
            failure_reason(&log, from, Some(1), None, false),
            "exited with status 1"
        );
        assert_eq!(
            failure_reason(&log, from, None, Some(9), false),
            "killed by signal 9"
        );
        assert_eq!(failure_reason(&log, 0, Some(1), None, false), "old attempt");
        fs::write(
            &log,
            "fivebar: error: old attempt\nwarning\nfivebar: error: --popsize 1 must be between 2 and 100000\n",
        )
        .unwrap();
        assert_eq!(
            failure_reason(&log, from, Some(2), None, false),
            "--popsize 1 must be between 2 and 100000"
        );
        assert!(failure_reason(&log, 1 << 30, Some(0), None, false).contains("not complete"));
    }

    #[test]
    fn run_states_and_lock_probes() {
        let tmp = tempfile::tempdir().unwrap();
        let d = tmp.path();
        assert_eq!(run_state(d), RunState::NoRun);
        // A robustness study: done once its summary.json (written last) is there.
        fs::write(d.join("robustness.csv"), "design\n").unwrap();
        assert_eq!(run_state(d), RunState::NoRun);
        fs::write(d.join("summary.json"), "{}").unwrap();
        assert_eq!(run_state(d), RunState::Complete);
        fs::remove_file(d.join("robustness.csv")).unwrap();
        fs::remove_file(d.join("summary.json")).unwrap();
        fs::write(d.join("checkpoint.json"), r#"{"complete": false}"#).unwrap();
        assert_eq!(run_state(d), RunState::Interrupted);
        fs::write(d.join("checkpoint.json"), r#"{"complete": true}"#).unwrap();
        assert_eq!(run_state(d), RunState::Complete);
        fs::write(d.join("checkpoint.json"), "{").unwrap();
        assert!(matches!(run_state(d), RunState::Unreadable(_)));

        let lock = d.join(".sweep.lock");
        assert!(!lock_held(&lock), "no file, no lock");
        let held = acquire(&lock).unwrap().expect("free");
        assert!(lock_held(&lock));
        assert!(
            acquire(&lock).unwrap().is_none(),
            "a second holder is refused"
        );
        drop(held);
        assert!(!lock_held(&lock));
        assert!(acquire(&lock).unwrap().is_some());
    }
}
