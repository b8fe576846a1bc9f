//! The Slurm executor: the tasks of a sweep as one job array. `sweep.sbatch` in the sweep
//! directory is the array script (one array task per sweep task, each running `fivebar sweep
//! task FILE --index $SLURM_ARRAY_TASK_ID --out DIR`); `sbatch` submits it and `slurm.json`
//! records the job id. Waiting polls `squeue` (`sbatch --wait` polls after 2, 8, 32 s and so
//! returns up to half a minute late). Finished tasks are read from the job-completion log
//! (`JobCompType=jobcomp/filetxt`) when the cluster keeps one: without slurmdbd, `sacct`
//! answers nothing.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use super::error::SweepError;
use super::file::shell_quote;
use super::launcher::{Launcher, ARRAY_INDEX};
use super::{files, unix_now};
use crate::fsutil::write_atomic;

/// The `#SBATCH` options of a sweep's array.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SlurmOptions {
    /// `--cpus-per-task`; each task's command gets as many threads.
    pub cpus_per_task: usize,
    /// `--time`, as Slurm writes it (`30`, `2:00:00`, `1-00`).
    pub time: Option<String>,
    /// `--partition`.
    pub partition: Option<String>,
    /// `--account`.
    pub account: Option<String>,
    /// At most this many array tasks at once (`%limit`).
    pub limit: usize,
}

/// The job name of a sweep's arrays, by which its records are told from other jobs' (a cluster
/// started afresh numbers its jobs from 1 again).
pub(crate) fn job_name(sweep: &str) -> String {
    format!("fivebar-{sweep}")
}

/// `indices` (sorted, distinct) as a Slurm array range list with a throttle: `0-3%2`,
/// `1,3-5%4`.
pub(crate) fn array_spec(indices: &[usize], limit: usize) -> String {
    let set: BTreeSet<usize> = indices.iter().copied().collect();
    let mut parts = Vec::new();
    let mut it = set.into_iter().peekable();
    while let Some(lo) = it.next() {
        let mut hi = lo;
        while it.peek() == Some(&(hi + 1)) {
            hi = it.next().unwrap_or(hi);
        }
        parts.push(if hi == lo {
            lo.to_string()
        } else {
            format!("{lo}-{hi}")
        });
    }
    format!("{}%{}", parts.join(","), limit.max(1))
}

/// Check a value that goes on an `#SBATCH` line (sbatch splits those lines at white space).
pub fn check_sbatch_value(flag: &str, v: &str) -> Result<(), String> {
    if v.is_empty() || v.chars().any(|c| c.is_whitespace() || c.is_control()) {
        return Err(format!(
            "{flag} {v:?}: an #SBATCH value cannot be empty or hold white space"
        ));
    }
    Ok(())
}

/// The job-array script. `sweep_dir` and `workdir` (the tasks' working directory, where the
/// Stage-1 cache is) must be absolute and free of white space (see [`check_sbatch_value`]).
pub fn script(
    launcher: &dyn Launcher,
    sweep_dir: &Path,
    workdir: &Path,
    name: &str,
    indices: &[usize],
    opts: &SlurmOptions,
) -> String {
    let mut s = String::new();
    s.push_str("#!/bin/bash\n");
    s.push_str(&format!(
        "# fivebar sweep {name}: one array task per sweep task, written by `fivebar sweep run` \
         for Slurm.\n# Each array task runs its sweep task in {}/<task>: a finished run \
         is skipped, an interrupted one resumed.\n",
        sweep_dir.display()
    ));
    s.push_str(&format!("#SBATCH --job-name={}\n", job_name(name)));
    s.push_str(&format!(
        "#SBATCH --array={}\n",
        array_spec(indices, opts.limit)
    ));
    s.push_str(&format!("#SBATCH --cpus-per-task={}\n", opts.cpus_per_task));
    for (flag, v) in [
        ("time", &opts.time),
        ("partition", &opts.partition),
        ("account", &opts.account),
    ] {
        if let Some(v) = v {
            s.push_str(&format!("#SBATCH --{flag}={v}\n"));
        }
    }
    s.push_str(&format!("#SBATCH --chdir={}\n", workdir.display()));
    s.push_str(&format!(
        "#SBATCH --output={}/%A_%a.out\n",
        sweep_dir.join(files::SLURM_LOGS).display()
    ));
    s.push_str("set -eu\n");
    let file = sweep_dir.join(files::SWEEP_FILE);
    let mut words = vec![shell_quote(&launcher.program().display().to_string())];
    words.extend(
        launcher
            .array_task(&file, ARRAY_INDEX, sweep_dir)
            .iter()
            .map(|w| match w.as_str() {
                ARRAY_INDEX => format!("\"{ARRAY_INDEX}\""),
                w => shell_quote(w),
            }),
    );
    s.push_str(&format!("exec {}\n", words.join(" ")));
    s
}

/// Write the script into the sweep directory (and create the directory of the array tasks'
/// output, without which Slurm cannot launch them). Returns its path.
pub(crate) fn write_script(sweep_dir: &Path, text: &str) -> Result<PathBuf, SweepError> {
    let logs = sweep_dir.join(files::SLURM_LOGS);
    fs::create_dir_all(&logs).map_err(|e| SweepError::io(&logs, "create", e))?;
    let path = sweep_dir.join(files::SCRIPT);
    write_atomic(&path, text.as_bytes()).map_err(|e| SweepError::io(&path, "write", e))?;
    Ok(path)
}

fn run(cmd: &mut Command, what: &str) -> Result<Output, SweepError> {
    cmd.output().map_err(|e| {
        SweepError::Slurm(format!(
            "cannot run {what} (is Slurm installed and SLURM_CONF set?): {e}"
        ))
    })
}

fn last_line(bytes: &[u8]) -> String {
    let text = String::from_utf8_lossy(bytes);
    text.lines()
        .rev()
        .find(|l| !l.trim().is_empty())
        .unwrap_or("")
        .trim()
        .to_string()
}

/// Submit the script with `sbatch --parsable`; returns the job id.
pub(crate) fn submit(script: &Path) -> Result<String, SweepError> {
    let out = run(
        Command::new("sbatch").arg("--parsable").arg(script),
        "sbatch",
    )?;
    if !out.status.success() {
        return Err(SweepError::Slurm(format!(
            "sbatch refused {}: {}",
            script.display(),
            last_line(&out.stderr)
        )));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    // `--parsable` prints `<id>` or `<id>;<cluster>`.
    let id = text.trim().split(';').next().unwrap_or("").to_string();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        return Err(SweepError::Slurm(format!(
            "sbatch printed no job id: {:?}",
            text.trim()
        )));
    }
    Ok(id)
}

/// One submission of a sweep's array.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub(crate) struct JobRecord {
    /// The array's job id.
    pub job_id: String,
    /// When it was submitted (UTC).
    pub submitted: String,
    /// The `--array` value.
    pub array: String,
    /// The task indices it runs.
    pub tasks: Vec<usize>,
}

/// `slurm.json`: every submission of the sweep, oldest first.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub(crate) struct SlurmJobs {
    /// The submissions.
    pub jobs: Vec<JobRecord>,
}

impl SlurmJobs {
    /// The latest submission that runs task `index`.
    pub(crate) fn latest_for(&self, index: usize) -> Option<&JobRecord> {
        self.jobs.iter().rev().find(|j| j.tasks.contains(&index))
    }

    /// Every job id.
    pub(crate) fn ids(&self) -> Vec<String> {
        self.jobs.iter().map(|j| j.job_id.clone()).collect()
    }
}

/// Read `slurm.json` (none: no submission).
pub(crate) fn read_jobs(sweep_dir: &Path) -> Result<SlurmJobs, SweepError> {
    let path = sweep_dir.join(files::SLURM_JOBS);
    match fs::read_to_string(&path) {
        Ok(t) => serde_json::from_str(&t).map_err(|e| SweepError::io(&path, "read", e)),
        Err(_) => Ok(SlurmJobs::default()),
    }
}

/// Add a submission to `slurm.json`.
pub(crate) fn record_job(
    sweep_dir: &Path,
    job_id: &str,
    array: &str,
    tasks: &[usize],
) -> Result<(), SweepError> {
    let mut jobs = read_jobs(sweep_dir)?;
    jobs.jobs.push(JobRecord {
        job_id: job_id.to_string(),
        submitted: super::utc(unix_now()),
        array: array.to_string(),
        tasks: tasks.to_vec(),
    });
    let path = sweep_dir.join(files::SLURM_JOBS);
    let json =
        serde_json::to_string_pretty(&jobs).map_err(|e| SweepError::io(&path, "serialise", e))?;
    write_atomic(&path, format!("{json}\n").as_bytes())
        .map_err(|e| SweepError::io(&path, "write", e))
}

/// A queued or running array task, as `squeue` shows it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub(crate) struct QueueRow {
    /// The array's job id.
    pub array_job: String,
    /// The task index (none for a job that is not an array).
    pub task: Option<usize>,
    /// `PENDING`, `RUNNING`, `COMPLETING`, …
    pub state: String,
    /// Why it pends (`JobArrayTaskLimit`, `Resources`, `None`).
    pub reason: String,
    /// The job's name.
    pub name: String,
}

/// The `squeue -o` format [`parse_queue`] reads: array job id, task index, state, reason, name.
const QUEUE_FORMAT: &str = "%F|%K|%T|%r|%j";

/// Parse `squeue -h -r -o "%F|%K|%T|%r|%j"` output.
pub(crate) fn parse_queue(text: &str) -> Vec<QueueRow> {
    text.lines()
        .filter_map(|l| {
            let f: Vec<&str> = l.trim().splitn(5, '|').collect();
            (f.len() == 5).then(|| QueueRow {
                array_job: f[0].to_string(),
                task: f[1].parse().ok(),
                state: f[2].to_string(),
                reason: f[3].to_string(),
                name: f[4].to_string(),
            })
        })
        .collect()
}

/// The tasks of job `job_id` named `name` that are still queued, running or completing
/// (squeue's default states). A job Slurm no longer knows (its record purged after `MinJobAge`)
/// has none, and neither has another job that got the same id.
pub(crate) fn active(job_id: &str, name: &str) -> Result<Vec<QueueRow>, SweepError> {
    let out = run(
        Command::new("squeue").args(["-h", "-r", "-j", job_id, "-o", QUEUE_FORMAT]),
        "squeue",
    )?;
    if !out.status.success() {
        let err = last_line(&out.stderr);
        if err.contains("Invalid job id") {
            return Ok(Vec::new());
        }
        return Err(SweepError::Slurm(format!(
            "squeue -j {job_id} failed: {err}"
        )));
    }
    Ok(parse_queue(&String::from_utf8_lossy(&out.stdout))
        .into_iter()
        .filter(|r| r.name == name)
        .collect())
}

/// The active tasks of every job in `ids` named `name`.
pub(crate) fn active_all(ids: &[String], name: &str) -> Result<Vec<QueueRow>, SweepError> {
    let mut v = Vec::new();
    for id in ids {
        v.extend(active(id, name)?);
    }
    Ok(v)
}

/// Wait until job `job_id` (named `name`) has no task queued, running or completing, polling
/// `squeue` every `poll`. Failed polls are tolerated for a minute (a controller restarting).
pub(crate) fn wait(job_id: &str, name: &str, poll: Duration) -> Result<(), SweepError> {
    let mut failing_since: Option<Instant> = None;
    loop {
        match active(job_id, name) {
            Ok(rows) if rows.is_empty() => return Ok(()),
            Ok(_) => failing_since = None,
            Err(e) => {
                let t = *failing_since.get_or_insert_with(Instant::now);
                if t.elapsed() > Duration::from_secs(60) {
                    return Err(SweepError::Slurm(format!(
                        "cannot follow job {job_id}: {e}"
                    )));
                }
            }
        }
        std::thread::sleep(poll);
    }
}

/// A finished job or array task from the job-completion log.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub(crate) struct CompRecord {
    /// The task's own job id.
    pub job_id: String,
    /// The array's job id (the job's own id if it is not an array task).
    pub array_job: String,
    /// The task index; none for a job that is not an array task, or for the one line of a
    /// cancelled range of tasks that never started.
    pub task: Option<usize>,
    /// `COMPLETED`, `FAILED`, `CANCELLED`, `TIMEOUT`, …
    pub state: String,
    /// `ExitCode=` (status:signal).
    pub exit_code: String,
    /// `Name=`, the job's name.
    pub name: String,
}

/// Parse one line of a `jobcomp/filetxt` log (`JobId=4 … JobState=COMPLETED … ArrayJobId=2
/// ArrayTaskId=1 … ExitCode=0:0`).
pub(crate) fn parse_jobcomp_line(line: &str) -> Option<CompRecord> {
    let field = |k: &str| {
        line.split_whitespace()
            .find_map(|t| t.strip_prefix(k).and_then(|r| r.strip_prefix('=')))
    };
    let job_id = field("JobId")?.to_string();
    Some(CompRecord {
        array_job: field("ArrayJobId")
            .filter(|v| !v.is_empty() && *v != "0")
            .unwrap_or(&job_id)
            .to_string(),
        task: field("ArrayTaskId").and_then(|v| v.parse().ok()),
        state: field("JobState")?.to_string(),
        exit_code: field("ExitCode").unwrap_or("").to_string(),
        name: field("Name").unwrap_or("").to_string(),
        job_id,
    })
}

/// The job-completion log of the cluster, if it keeps one (`scontrol show config`:
/// `JobCompType = jobcomp/filetxt`, `JobCompLoc`).
pub(crate) fn jobcomp_path() -> Option<PathBuf> {
    let out = Command::new("scontrol")
        .args(["show", "config"])
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let value = |k: &str| {
        text.lines().find_map(|l| {
            let (key, v) = l.split_once('=')?;
            (key.trim() == k).then(|| v.trim().to_string())
        })
    };
    if value("JobCompType")? != "jobcomp/filetxt" {
        return None;
    }
    value("JobCompLoc").map(PathBuf::from)
}

/// The records of the jobs `ids` named `name` in the job-completion log at `path`, in the
/// log's order.
pub(crate) fn read_jobcomp(path: &Path, ids: &[String], name: &str) -> Vec<CompRecord> {
    let Ok(text) = fs::read_to_string(path) else {
        return Vec::new();
    };
    text.lines()
        .filter_map(parse_jobcomp_line)
        .filter(|r| ids.contains(&r.array_job) && r.name == name)
        .collect()
}

/// The Slurm job of this process, `<array job>_<task>` for an array task, from the
/// environment Slurm sets.
pub(crate) fn own_job() -> Option<String> {
    let var = |k: &str| std::env::var(k).ok().filter(|v| !v.is_empty());
    match (var("SLURM_ARRAY_JOB_ID"), var("SLURM_ARRAY_TASK_ID")) {
        (Some(a), Some(t)) => Some(format!("{a}_{t}")),
        _ => var("SLURM_JOB_ID"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_specs_fold_ranges() {
        assert_eq!(array_spec(&[0, 1, 2, 3], 2), "0-3%2");
        assert_eq!(array_spec(&[1, 3, 4, 5, 9], 4), "1,3-5,9%4");
        assert_eq!(array_spec(&[5, 2], 0), "2,5%1");
    }

    #[test]
    fn squeue_and_jobcomp_lines_are_read() {
        let rows = parse_queue(
            "2|2|PENDING|JobArrayTaskLimit|fivebar-s\n2|1|RUNNING|None|fivebar-s\n7|N/A|RUNNING|None|a|b\n",
        );
        assert_eq!(rows.len(), 3);
        assert_eq!(rows[0].task, Some(2));
        assert_eq!(rows[0].reason, "JobArrayTaskLimit");
        assert_eq!(rows[2].task, None);
        assert_eq!(rows[0].name, "fivebar-s");
        assert_eq!(rows[2].name, "a|b");
        // Lines as slurmctld 22.05 writes them (docs/slurm-local.md).
        let l = "JobId=4 UserId=root(0) GroupId=root(0) Name=wrap JobState=COMPLETED Partition=debug TimeLimit=UNLIMITED StartTime=2026-12-15T13:16:40 EndTime=2026-12-15T13:16:43 NodeList=vm NodeCnt=1 ProcCnt=1 WorkDir=/tmp/sl-doc ReservationName= Tres=cpu=1,mem=22899M,node=1,billing=1 Account= QOS= WcKey= Cluster=unknown SubmitTime=2026-12-15T13:16:39 EligibleTime=2026-12-15T13:16:40 ArrayJobId=2 ArrayTaskId=1 DerivedExitCode=0:0 ExitCode=0:0";
        let r = parse_jobcomp_line(l).unwrap();
        assert_eq!(
            r,
            CompRecord {
                job_id: "4".into(),
                array_job: "2".into(),
                task: Some(1),
                state: "COMPLETED".into(),
                exit_code: "0:0".into(),
                name: "wrap".into(),
            }
        );
        let range = "JobId=18 UserId=root(0) GroupId=root(0) Name=wrap JobState=CANCELLED Partition=debug NodeList=(null) ArrayJobId=18 DerivedExitCode=0:0 ExitCode=0:0";
        let r = parse_jobcomp_line(range).unwrap();
        assert_eq!((r.array_job.as_str(), r.task), ("18", None));
        let plain = "JobId=3 JobState=FAILED ExitCode=3:0";
        assert_eq!(parse_jobcomp_line(plain).unwrap().array_job, "3");
        assert!(parse_jobcomp_line("garbage").is_none());
    }

    #[test]
    fn a_reused_job_id_of_another_job_is_not_the_sweeps() {
        let tmp = tempfile::tempdir().unwrap();
        let log = tmp.path().join("jobcomp.txt");
        fs::write(
            &log,
            "JobId=2 Name=fivebar-s JobState=COMPLETED ArrayJobId=2 ArrayTaskId=0 ExitCode=0:0\n\
             JobId=2 Name=other JobState=FAILED ArrayJobId=2 ArrayTaskId=0 ExitCode=1:0\n\
             JobId=3 Name=fivebar-s JobState=FAILED ArrayJobId=3 ArrayTaskId=0 ExitCode=1:0\n",
        )
        .unwrap();
        let recs = read_jobcomp(&log, &["2".to_string()], "fivebar-s");
        assert_eq!(recs.len(), 1);
        assert_eq!(recs[0].state, "COMPLETED");
        assert!(read_jobcomp(&tmp.path().join("none"), &["2".into()], "x").is_empty());
    }
}
