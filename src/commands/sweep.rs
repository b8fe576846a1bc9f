//! `fivebar sweep plan|run|task|status`: studies of many runs ([`fivebar::sweep`]) on this
//! machine or as a Slurm job array.

use std::path::{Path, PathBuf};

use clap::Subcommand;

use anyhow::Context;

use fivebar::error::{bad_input, usage_error_line, Interrupted};
use fivebar::sweep::exec::{self, Ending, Submission, TaskEnding};
use fivebar::sweep::file::SweepCommand;
use fivebar::sweep::local::{self, Event};
use fivebar::sweep::slurm::{self, SlurmOptions};
use fivebar::sweep::status;
use fivebar::sweep::task::Outcome;
use fivebar::sweep::{Launcher, Sweep, SweepError, Task};

/// Studies of many runs: a sweep file gives a command, its fixed flags and axes of values;
/// each combination is a task with its own run directory.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub command: SweepSub,
}

#[derive(Debug, Subcommand)]
pub enum SweepSub {
    /// List the tasks: index, run-directory name, command line.
    Plan(PlanArgs),
    /// Run the tasks here (local) or as a Slurm job array; finished tasks are skipped,
    /// interrupted ones resumed.
    Run(RunArgs),
    /// Run one task (what each Slurm array task calls).
    Task(TaskArgs),
    /// Each task's state: pending, running, done or failed (with the reason).
    Status(StatusArgs),
}

/// Where a sweep runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Executor {
    /// This machine, --jobs tasks at a time.
    Local,
    /// A Slurm job array (sbatch).
    Slurm,
}

/// The sweep file and its directory.
#[derive(Debug, clap::Args)]
pub struct SweepFile {
    /// The sweep file (TOML); the Slurm script passes the sweep directory's copy.
    pub file: PathBuf,
    /// Sweep directory (default results/sweeps/NAME).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    #[command(flatten)]
    pub sweep: SweepFile,
    /// Tasks at a time on the local executor (sets the threads shown).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub jobs: u32,
}

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    #[command(flatten)]
    pub sweep: SweepFile,
    /// Where the tasks run.
    #[arg(long, value_enum, default_value_t = Executor::Local)]
    pub executor: Executor,
    /// Tasks at a time: local, default 1 (each gets max(1, cores / N) threads); slurm, the
    /// array's %limit, default all.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub jobs: Option<u32>,
    /// No progress lines (local).
    #[arg(long)]
    pub quiet: bool,
    /// Slurm: CPUs of each array task, and the threads of its command.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub cpus_per_task: Option<u32>,
    /// Slurm: time limit of each array task (sbatch --time).
    #[arg(long)]
    pub time: Option<String>,
    /// Slurm: partition.
    #[arg(long)]
    pub partition: Option<String>,
    /// Slurm: account.
    #[arg(long)]
    pub account: Option<String>,
    /// Slurm: write the script, do not submit it.
    #[arg(long)]
    pub dry_run: bool,
    /// Slurm: wait until the array ends (polling squeue), then report as the local executor.
    #[arg(long, conflicts_with = "dry_run")]
    pub wait: bool,
}

#[derive(Debug, clap::Args)]
pub struct TaskArgs {
    #[command(flatten)]
    pub sweep: SweepFile,
    /// The task's index (0-based, as `sweep plan` lists them).
    #[arg(long)]
    pub index: usize,
    /// Threads of the command (default $SLURM_CPUS_PER_TASK, else one per core).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
}

#[derive(Debug, clap::Args)]
pub struct StatusArgs {
    /// The sweep directory.
    pub dir: PathBuf,
    /// JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    match args.command {
        SweepSub::Plan(a) => plan(a),
        SweepSub::Run(a) => run_sweep(a),
        SweepSub::Task(a) => run_one(a),
        SweepSub::Status(a) => show_status(a),
    }
}

/// The sweep's tasks are runs of this program: `fivebar <command> --out <dir> --quiet --threads
/// T <the task's flags>`, resumed with `--resume <dir>`, each Slurm array task
/// `fivebar sweep task <file> --index <i> --out <sweep dir>`.
#[derive(Debug)]
pub(crate) struct Itself {
    exe: PathBuf,
}

impl Itself {
    /// This program, found by its own path.
    pub(crate) fn new() -> anyhow::Result<Itself> {
        let exe = std::env::current_exe().context("fivebar cannot find its own executable")?;
        Ok(Itself::at(exe))
    }

    /// This program, installed at `exe`.
    pub(crate) fn at(exe: PathBuf) -> Itself {
        Itself { exe }
    }
}

impl Launcher for Itself {
    fn program(&self) -> &Path {
        &self.exe
    }

    fn start(&self, command: SweepCommand, task: &Task, dir: &Path, threads: usize) -> Vec<String> {
        let mut v = vec![
            command.name().to_string(),
            "--out".into(),
            dir.display().to_string(),
            "--quiet".into(),
            "--threads".into(),
            threads.to_string(),
        ];
        v.extend(task.args.iter().cloned());
        v
    }

    fn resume(&self, command: SweepCommand, dir: &Path, threads: usize) -> Vec<String> {
        vec![
            command.name().to_string(),
            "--resume".into(),
            dir.display().to_string(),
            "--quiet".into(),
            "--threads".into(),
            threads.to_string(),
        ]
    }

    fn array_task(&self, file: &Path, index: &str, sweep_dir: &Path) -> Vec<String> {
        vec![
            "sweep".into(),
            "task".into(),
            file.display().to_string(),
            "--index".into(),
            index.to_string(),
            "--out".into(),
            sweep_dir.display().to_string(),
        ]
    }

    /// Against the command's own `Args`, as `fivebar <command>` parses them.
    fn check(&self, command: SweepCommand, args: Vec<String>) -> Result<(), String> {
        use clap::{Args as _, Command};
        let name = command.name();
        let cmd = match command {
            SweepCommand::Optimize => super::optimize::Args::augment_args(Command::new(name)),
            SweepCommand::Front => super::front::Args::augment_args(Command::new(name)),
            SweepCommand::Robustness => super::robustness::Args::augment_args(Command::new(name)),
        };
        cmd.no_binary_name(true)
            .try_get_matches_from(args)
            .map(|_| ())
            .map_err(|e| usage_error_line(&e.render().to_string()))
    }
}

/// A sweep error with the flag that gave the directory or index.
fn sweep_error(e: SweepError) -> anyhow::Error {
    let msg = match &e {
        SweepError::Dir { dir, why } => format!("--out {}: {why}", dir.display()),
        SweepError::NoTask { index, .. } => format!("--index {index}: {e}"),
        SweepError::Run(r) => return super::common::run_error_of_task(r),
        _ if e.is_bad_input() => e.to_string(),
        _ => return anyhow::Error::new(e),
    };
    bad_input(msg)
}

fn load(f: &SweepFile) -> anyhow::Result<(Sweep, String, PathBuf)> {
    let (sweep, text) = exec::load(&f.file, &Itself::new()?).map_err(sweep_error)?;
    let dir = exec::sweep_dir(f.out.as_deref(), &sweep);
    Ok((sweep, text, dir))
}

fn plan(a: PlanArgs) -> anyhow::Result<()> {
    let (sweep, _, dir) = load(&a.sweep)?;
    let threads = local::threads_per_task(local::cores(), a.jobs as usize);
    print!("{}", exec::plan(&sweep, &dir, threads, &Itself::new()?));
    Ok(())
}

/// How the sweep ended: success if every task is done; else an error naming those that are not.
fn report_ending(e: Ending) -> anyhow::Result<()> {
    match e {
        Ending::AllDone { .. } => {
            println!("{e}");
            Ok(())
        }
        Ending::NotDone { .. } => anyhow::bail!("{e}"),
        Ending::Interrupted { .. } => Err(anyhow::Error::new(Interrupted(e.to_string()))),
    }
}

fn run_sweep(a: RunArgs) -> anyhow::Result<()> {
    if a.executor == Executor::Local {
        for (given, flag) in [
            (a.cpus_per_task.is_some(), "--cpus-per-task"),
            (a.time.is_some(), "--time"),
            (a.partition.is_some(), "--partition"),
            (a.account.is_some(), "--account"),
            (a.dry_run, "--dry-run"),
            (a.wait, "--wait"),
        ] {
            if given {
                return Err(bad_input(format!(
                    "{flag} is an option of --executor slurm"
                )));
            }
        }
    }
    let (sweep, text, dir) = load(&a.sweep)?;
    match a.executor {
        Executor::Local => run_local(&a, &dir, &sweep, &text),
        Executor::Slurm => run_slurm(&a, &dir, &sweep, &text),
    }
}

fn run_local(a: &RunArgs, dir: &Path, sweep: &Sweep, text: &str) -> anyhow::Result<()> {
    let jobs = a.jobs.unwrap_or(1) as usize;
    let s = exec::prepare_local(dir, sweep, text, jobs).map_err(sweep_error)?;
    let n = s.manifest.tasks.len();
    if !a.quiet {
        eprintln!("{}", s.banner());
    }
    // Ctrl-C reaches the tasks' commands too (one process group): each stops after its current
    // generation, resumable; the sweep starts no further task.
    let stop = fivebar::run::interrupt::stop_flag(
        "fivebar sweep: interrupted; no further task starts (run the sweep again to go on)",
    );
    let quiet = a.quiet;
    let on_event = move |e: Event| {
        let Event::Finished {
            index,
            name,
            outcome,
        } = e;
        if !quiet {
            eprintln!("[{}/{n}] {name}: {}", index + 1, Outcome::describe(outcome));
        }
    };
    report_ending(exec::run_local(&s, &Itself::new()?, &stop, &on_event).map_err(sweep_error)?)
}

fn run_slurm(a: &RunArgs, dir: &Path, sweep: &Sweep, text: &str) -> anyhow::Result<()> {
    let opts = SlurmOptions {
        cpus_per_task: a.cpus_per_task.unwrap_or(1) as usize,
        time: a.time.clone(),
        partition: a.partition.clone(),
        account: a.account.clone(),
        limit: a.jobs.map_or(sweep.tasks().len(), |j| j as usize),
    };
    // The values that go on `#SBATCH` lines, each named by its sbatch option (spelt as here).
    for (option, v) in [
        ("--time", &opts.time),
        ("--partition", &opts.partition),
        ("--account", &opts.account),
    ] {
        if let Some(v) = v {
            slurm::check_sbatch_value(option, v).map_err(bad_input)?;
        }
    }
    let submission = exec::submit(dir, sweep, text, &opts, &Itself::new()?, a.dry_run, a.wait)
        .map_err(sweep_error)?;
    println!("{submission}");
    match submission {
        Submission::Submitted {
            ending: Some(e), ..
        } => report_ending(e),
        _ => Ok(()),
    }
}

fn run_one(a: TaskArgs) -> anyhow::Result<()> {
    let (sweep, text, dir) = load(&a.sweep)?;
    let threads = exec::task_threads(a.threads.map(|t| t as usize));
    let (task, outcome) = exec::run_index(&dir, &sweep, &text, a.index, threads, &Itself::new()?)
        .map_err(sweep_error)?;
    let described = Outcome::describe(&outcome.as_ref().cloned().map_err(|e| e.to_string()));
    println!("task {} ({}): {described}", task.index, task.name);
    match TaskEnding::of(&task, &outcome.map_err(sweep_error)?) {
        TaskEnding::Fine => Ok(()),
        TaskEnding::Interrupted(m) => Err(anyhow::Error::new(Interrupted(m))),
        TaskEnding::Failed(m) => Err(anyhow::anyhow!(m)),
    }
}

fn show_status(a: StatusArgs) -> anyhow::Result<()> {
    let st = status::status(&a.dir).map_err(sweep_error)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&st)?);
    } else {
        print!("{}", status::text(&st));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use fivebar::sweep::file::shell_line;
    use fivebar::sweep::slurm;

    #[test]
    fn a_task_starts_and_resumes_as_a_run_of_this_program() {
        let s = Sweep::parse(
            "name = \"seeds\"\ncommand = \"optimize\"\n[fixed]\ncase = \"C\"\nmax-evals = 8000\n\
             [axes]\nseed = [1, 2]\nlambda-distance = [0.55, 0.9]\n",
            "seeds.toml",
        )
        .expect("a valid sweep file");
        let t = &s.tasks()[3];
        let me = Itself::at(PathBuf::from("/opt/fivebar"));
        assert_eq!(
            shell_line(&me.start(s.command, t, Path::new("out/x"), 2)),
            "optimize --out out/x --quiet --threads 2 --case C --max-evals 8000 --seed 2 \
             --lambda-distance 0.9"
        );
        assert_eq!(
            me.resume(s.command, Path::new("out/x"), 1),
            ["optimize", "--resume", "out/x", "--quiet", "--threads", "1"]
        );
        assert_eq!(
            shell_line(&me.array_task(Path::new("/w/s.toml"), "7", Path::new("/w/s"))),
            "sweep task /w/s.toml --index 7 --out /w/s"
        );
        assert!(me
            .check(
                s.command,
                me.start(s.command, t, Path::new("x"), 1)[1..].to_vec()
            )
            .is_ok());
        let bad = me.check(s.command, vec!["--popsize".into(), "many".into()]);
        assert!(
            bad.as_ref().is_err_and(|e| e.contains("popsize")),
            "{bad:?}"
        );
    }

    #[test]
    fn the_script_runs_each_task_of_the_array() {
        let opts = slurm::SlurmOptions {
            cpus_per_task: 2,
            time: Some("10".into()),
            partition: Some("debug".into()),
            account: None,
            limit: 2,
        };
        let me = Itself::at("/opt/fivebar bin/fivebar".into());
        let s = slurm::script(
            &me,
            Path::new("/w/results/sweeps/seeds"),
            Path::new("/w"),
            "seeds",
            &[0, 1, 2, 3],
            &opts,
        );
        let sbatch: Vec<&str> = s.lines().filter(|l| l.starts_with("#SBATCH")).collect();
        assert_eq!(
            sbatch,
            [
                "#SBATCH --job-name=fivebar-seeds",
                "#SBATCH --array=0-3%2",
                "#SBATCH --cpus-per-task=2",
                "#SBATCH --time=10",
                "#SBATCH --partition=debug",
                "#SBATCH --chdir=/w",
                "#SBATCH --output=/w/results/sweeps/seeds/slurm/%A_%a.out",
            ]
        );
        assert!(s.starts_with("#!/bin/bash\n"));
        assert!(s.ends_with(
            "exec '/opt/fivebar bin/fivebar' sweep task /w/results/sweeps/seeds/sweep.toml \
             --index \"$SLURM_ARRAY_TASK_ID\" --out /w/results/sweeps/seeds\n"
        ));
        // No command before the last #SBATCH line: sbatch stops reading them at the first.
        let first_command = s.lines().position(|l| !l.starts_with('#')).unwrap();
        let lines: Vec<&str> = s.lines().collect();
        let last_sbatch = lines
            .iter()
            .rposition(|l| l.starts_with("#SBATCH"))
            .unwrap();
        assert!(last_sbatch < first_command);
        assert!(slurm::check_sbatch_value("--account", "a b").is_err());
        assert!(slurm::check_sbatch_value("--account", "").is_err());
        assert!(slurm::check_sbatch_value("--account", "proj-1").is_ok());
    }
}
