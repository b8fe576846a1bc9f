//! The state of each task of a sweep (`fivebar sweep status`), read from its run directory and,
//! where the sweep was submitted to Slurm, from `squeue` and the job-completion log:
//!
//! * **running**: a process holds the task's `.sweep.lock` or the command's `.lock` (or Slurm
//!   runs its array task and the process is starting);
//! * **done**: the run's checkpoint is complete (and its last attempt did not fail);
//! * **failed**, with the reason: the last attempt exited non-zero (its last `fivebar: error:`
//!   line), its process died without recording an exit status (killed, cancelled: the Slurm
//!   state says which), the run is interrupted, or Slurm ended the array task before it began;
//! * **pending**: nothing ran yet, or Slurm has the task queued.
//!
//! The checks read and never write, except that probing a lock takes a shared lock on it for a
//! moment (see [`lock_held`]).

use std::collections::HashMap;
use std::fs;
use std::path::Path;

use serde::Serialize;

use super::error::SweepError;
use super::slurm::{self, CompRecord, QueueRow};
use super::task::{lock_held, read_record, run_state, RecordState, RunState};
use super::{files, read_manifest, SweepCommand, Task};
use crate::run::files as run_files;

/// A task's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum State {
    /// Not started, or queued.
    Pending,
    /// A process works on it.
    Running,
    /// Its run is complete.
    Done,
    /// It stopped without a complete run (or its last attempt failed).
    Failed,
}

impl State {
    /// The state's name.
    pub(crate) fn name(self) -> &'static str {
        match self {
            State::Pending => "pending",
            State::Running => "running",
            State::Done => "done",
            State::Failed => "failed",
        }
    }
}

/// What Slurm says of a task.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct SlurmTask {
    /// `<array job>_<task>`.
    pub job: String,
    /// The Slurm state (`PENDING`, `RUNNING`, `COMPLETED`, `CANCELLED`, …), or `NOT_RUN` for a
    /// task of a finished array that has no record of its own.
    pub state: String,
    /// Why it pends (squeue), if it does.
    pub reason: Option<String>,
    /// `status:signal` (job-completion log), if it finished.
    pub exit_code: Option<String>,
}

/// One task's state and what is known of it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TaskStatus {
    /// The task's index.
    pub index: usize,
    /// The task's name (its run directory inside the sweep directory).
    pub name: String,
    /// Its state.
    pub state: State,
    /// Why it failed, or more about its state (`queued: JobArrayTaskLimit`).
    pub reason: Option<String>,
    /// Generations in its run's log so far.
    pub generations: Option<u64>,
    /// Evaluations in its run's log so far.
    pub evaluations: Option<u64>,
    /// Attempts recorded.
    pub attempts: u32,
    /// Exit code of the last attempt, if it exited.
    pub exit_code: Option<i32>,
    /// Slurm's view, if the sweep was submitted there.
    pub slurm: Option<SlurmTask>,
}

/// The whole sweep's status.
#[derive(Debug, Clone, Serialize)]
pub struct SweepStatus {
    /// The sweep's name.
    pub name: String,
    /// Its command.
    pub command: SweepCommand,
    /// The sweep directory.
    pub dir: String,
    /// Tasks per state.
    pub counts: Counts,
    /// Each task, in index order.
    pub tasks: Vec<TaskStatus>,
    /// What could not be checked (Slurm unreachable, …).
    pub warnings: Vec<String>,
}

/// How many tasks are in each state.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct Counts {
    pub pending: usize,
    pub running: usize,
    pub done: usize,
    pub failed: usize,
}

impl Counts {
    fn of(tasks: &[TaskStatus]) -> Counts {
        let mut c = Counts::default();
        for t in tasks {
            match t.state {
                State::Pending => c.pending += 1,
                State::Running => c.running += 1,
                State::Done => c.done += 1,
                State::Failed => c.failed += 1,
            }
        }
        c
    }
}

/// The generation and evaluation counts of the last row of a run's generation log (published
/// if the run ended, partial while it goes on), if it has one with those columns.
pub(crate) fn progress(dir: &Path) -> (Option<u64>, Option<u64>) {
    let text = [run_files::GENERATIONS, run_files::GENERATIONS_PARTIAL]
        .iter()
        .find_map(|f| fs::read_to_string(dir.join(f)).ok());
    let Some(text) = text else {
        return (None, None);
    };
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let Some(last) = lines.rfind(|l| !l.trim().is_empty()) else {
        return (Some(0), Some(0));
    };
    let row: Vec<&str> = last.split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .and_then(|i| row.get(i))
            .and_then(|v| v.parse().ok())
    };
    (col("generation"), col("evaluations"))
}

/// The state of one task from its run directory alone.
pub(crate) fn local_status(sweep_dir: &Path, task: &Task) -> TaskStatus {
    let dir = sweep_dir.join(&task.name);
    let rec = read_record(&dir);
    let held = lock_held(&dir.join(files::TASK_LOCK)) || lock_held(&dir.join(run_files::LOCK));
    let (generations, evaluations) = progress(&dir);
    let (state, reason) = if held {
        (State::Running, None)
    } else {
        match (run_state(&dir), &rec) {
            (RunState::Complete, Some(r))
                if r.state == RecordState::Exited && r.exit_code != Some(0) =>
            {
                (
                    State::Failed,
                    Some(
                        r.reason
                            .clone()
                            .unwrap_or_else(|| exit_text(r.exit_code, r.signal)),
                    ),
                )
            }
            (RunState::Complete, _) => (State::Done, None),
            (RunState::Unreadable(e), _) => (State::Failed, Some(e)),
            (_, Some(r)) if r.state == RecordState::Running => (
                State::Failed,
                Some(format!(
                    "its process ({} on {}) ended without recording an exit status (killed or \
                     cancelled){}",
                    r.pid,
                    r.host,
                    resumable(&dir)
                )),
            ),
            (_, Some(r)) => (
                State::Failed,
                Some(format!(
                    "{}{}",
                    r.reason
                        .clone()
                        .unwrap_or_else(|| exit_text(r.exit_code, r.signal)),
                    resumable(&dir)
                )),
            ),
            (RunState::Interrupted, None) => (
                State::Failed,
                Some("interrupted: its checkpoint is not complete (a re-run resumes it)".into()),
            ),
            (RunState::NoRun, None) => (State::Pending, None),
        }
    };
    TaskStatus {
        index: task.index,
        name: task.name.clone(),
        state,
        reason,
        generations,
        evaluations,
        attempts: rec.as_ref().map_or(0, |r| r.attempt),
        exit_code: rec.as_ref().and_then(|r| r.exit_code),
        slurm: None,
    }
}

fn exit_text(code: Option<i32>, signal: Option<i32>) -> String {
    match (code, signal) {
        (Some(c), _) => format!("exited with status {c}"),
        (None, Some(s)) => format!("killed by signal {s}"),
        _ => "ended without an exit status".into(),
    }
}

fn resumable(dir: &Path) -> &'static str {
    if run_state(dir) == RunState::Interrupted {
        "; its run is resumable (run the sweep again)"
    } else {
        ""
    }
}

/// Combine a task's local state with what Slurm says of its latest array task: a queued task
/// is pending, one Slurm runs is running (its process may not hold its lock yet), and a
/// failure gets Slurm's final state appended.
pub(crate) fn with_slurm(
    mut t: TaskStatus,
    queued: Option<&QueueRow>,
    comp: Option<&CompRecord>,
    job: &str,
) -> TaskStatus {
    let id = format!("{job}_{}", t.index);
    if let Some(q) = queued {
        t.slurm = Some(SlurmTask {
            job: id.clone(),
            state: q.state.clone(),
            reason: Some(q.reason.clone()).filter(|r| !r.is_empty() && r != "None"),
            exit_code: None,
        });
        let last = t
            .reason
            .take()
            .map(|r| format!("; last attempt: {r}"))
            .unwrap_or_default();
        match (q.state.as_str(), t.state) {
            (_, State::Done) | (_, State::Running) => {}
            ("PENDING", _) => {
                t.state = State::Pending;
                t.reason = Some(format!("queued as Slurm {id} ({}){last}", q.reason));
            }
            (s, _) => {
                t.state = State::Running;
                t.reason = Some(format!("Slurm {id} is {s}, the task is starting{last}"));
            }
        }
        return t;
    }
    match comp {
        Some(c) => {
            t.slurm = Some(SlurmTask {
                job: id.clone(),
                state: c.state.clone(),
                reason: None,
                exit_code: Some(c.exit_code.clone()),
            });
            match t.state {
                State::Failed => {
                    t.reason = Some(format!(
                        "{} (Slurm {id} {}, exit code {})",
                        t.reason.take().unwrap_or_default(),
                        c.state,
                        c.exit_code
                    ));
                }
                State::Pending if c.state != "COMPLETED" => {
                    t.state = State::Failed;
                    t.reason = Some(format!(
                        "Slurm {id} ended {} (exit code {}) before the task began",
                        c.state, c.exit_code
                    ));
                }
                _ => {}
            }
        }
        None if t.state == State::Pending => {
            t.slurm = Some(SlurmTask {
                job: id,
                state: "NOT_RUN".into(),
                reason: None,
                exit_code: None,
            });
            t.reason = Some(format!(
                "not started: Slurm job {job} ended without running it (cancelled?)"
            ));
        }
        None => {}
    }
    t
}

/// The status of every task of the sweep in `dir`.
pub fn status(dir: &Path) -> Result<SweepStatus, SweepError> {
    let manifest = read_manifest(dir)?;
    let mut tasks: Vec<TaskStatus> = manifest
        .tasks
        .iter()
        .map(|t| local_status(dir, t))
        .collect();
    let mut warnings = Vec::new();
    let jobs = slurm::read_jobs(dir)?;
    if !jobs.jobs.is_empty() {
        let ids = jobs.ids();
        let job_name = slurm::job_name(&manifest.name);
        let queue = match slurm::active_all(&ids, &job_name) {
            Ok(q) => Some(q),
            Err(e) => {
                warnings.push(format!(
                    "cannot ask Slurm about jobs {}: {}",
                    ids.join(", "),
                    crate::error::one_line(&e.to_string())
                ));
                None
            }
        };
        let comp = slurm::jobcomp_path()
            .map(|p| slurm::read_jobcomp(&p, &ids, &job_name))
            .unwrap_or_default();
        if let Some(queue) = queue {
            let queued: HashMap<(String, usize), &QueueRow> = queue
                .iter()
                .filter_map(|q| Some(((q.array_job.clone(), q.task?), q)))
                .collect();
            let finished: HashMap<(String, usize), &CompRecord> = comp
                .iter()
                .filter_map(|c| Some(((c.array_job.clone(), c.task?), c)))
                .collect();
            tasks = tasks
                .into_iter()
                .map(|t| match jobs.latest_for(t.index) {
                    Some(j) => {
                        let key = (j.job_id.clone(), t.index);
                        let q = queued.get(&key).copied();
                        let c = finished.get(&key).copied();
                        with_slurm(t, q, c, &j.job_id)
                    }
                    None => t,
                })
                .collect();
        }
    }
    Ok(SweepStatus {
        name: manifest.name,
        command: manifest.command,
        dir: dir.display().to_string(),
        counts: Counts::of(&tasks),
        tasks,
        warnings,
    })
}

/// The status as a table: a heading line, then one line per task.
pub fn text(s: &SweepStatus) -> String {
    let c = s.counts;
    let mut out = format!(
        "sweep {} ({}, {}) in {}: {} done, {} running, {} failed, {} pending\n",
        s.name,
        s.command,
        super::plural(s.tasks.len(), "task"),
        s.dir,
        c.done,
        c.running,
        c.failed,
        c.pending
    );
    let width = s
        .tasks
        .iter()
        .map(|t| t.name.len())
        .max()
        .unwrap_or(4)
        .max(4);
    out.push_str(&format!(
        "{:>5}  {:width$}  {:8} detail\n",
        "index", "task", "state"
    ));
    for t in &s.tasks {
        let mut detail = Vec::new();
        if let (Some(g), Some(e)) = (t.generations, t.evaluations) {
            let s = |n: u64| if n == 1 { "" } else { "s" };
            detail.push(format!("{g} generation{}, {e} evaluation{}", s(g), s(e)));
        }
        if let Some(r) = &t.reason {
            detail.push(r.clone());
        } else if let Some(sl) = &t.slurm {
            detail.push(format!("Slurm {} {}", sl.job, sl.state));
        }
        out.push_str(&format!(
            "{:>5}  {:width$}  {:8} {}\n",
            t.index,
            t.name,
            t.state.name(),
            detail.join("; ")
        ));
    }
    for w in &s.warnings {
        out.push_str(&format!("warning: {w}\n"));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn task(state: State, reason: Option<&str>) -> TaskStatus {
        TaskStatus {
            index: 3,
            name: "seed-4".into(),
            state,
            reason: reason.map(str::to_string),
            generations: None,
            evaluations: None,
            attempts: 1,
            exit_code: None,
            slurm: None,
        }
    }

    fn row(state: &str, reason: &str) -> QueueRow {
        QueueRow {
            array_job: "12".into(),
            task: Some(3),
            state: state.into(),
            reason: reason.into(),
            name: "fivebar-s".into(),
        }
    }

    fn comp(state: &str, exit: &str) -> CompRecord {
        CompRecord {
            job_id: "15".into(),
            array_job: "12".into(),
            task: Some(3),
            state: state.into(),
            exit_code: exit.into(),
            name: "fivebar-s".into(),
        }
    }

    #[test]
    fn slurm_states_refine_the_local_ones() {
        let t = with_slurm(
            task(State::Failed, Some("killed")),
            Some(&row("PENDING", "JobArrayTaskLimit")),
            None,
            "12",
        );
        assert_eq!(t.state, State::Pending);
        assert_eq!(
            t.reason.as_deref(),
            Some("queued as Slurm 12_3 (JobArrayTaskLimit); last attempt: killed")
        );
        let t = with_slurm(
            task(State::Pending, None),
            Some(&row("RUNNING", "None")),
            None,
            "12",
        );
        assert_eq!(t.state, State::Running);
        assert_eq!(t.slurm.unwrap().reason, None);
        let t = with_slurm(
            task(State::Failed, Some("killed")),
            None,
            Some(&comp("CANCELLED", "0:15")),
            "12",
        );
        assert_eq!(t.state, State::Failed);
        assert_eq!(
            t.reason.as_deref(),
            Some("killed (Slurm 12_3 CANCELLED, exit code 0:15)")
        );
        let t = with_slurm(
            task(State::Pending, None),
            None,
            Some(&comp("FAILED", "0:53")),
            "12",
        );
        assert_eq!(t.state, State::Failed);
        assert!(t.reason.unwrap().contains("before the task began"));
        let t = with_slurm(task(State::Pending, None), None, None, "12");
        assert_eq!(t.state, State::Pending);
        assert_eq!(t.slurm.unwrap().state, "NOT_RUN");
        let t = with_slurm(
            task(State::Done, None),
            None,
            Some(&comp("COMPLETED", "0:0")),
            "12",
        );
        assert_eq!((t.state, t.reason), (State::Done, None));
    }

    #[test]
    fn progress_reads_the_last_generation() {
        let tmp = tempfile::tempdir().unwrap();
        let d = tmp.path();
        assert_eq!(progress(d), (None, None));
        fs::write(
            d.join(".generations.partial.csv"),
            "generation,run,popsize,evaluations\n1,0,8,8\n2,0,8,16\n",
        )
        .unwrap();
        assert_eq!(progress(d), (Some(2), Some(16)));
        fs::write(
            d.join("generations.csv"),
            "generation,run,popsize,evaluations\n",
        )
        .unwrap();
        assert_eq!(progress(d), (Some(0), Some(0)));
    }
}
