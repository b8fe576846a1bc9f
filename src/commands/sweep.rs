//! `fivebar sweep plan|run|task|status`: studies of many runs ([`crate::sweep`]) on this
//! machine or as a Slurm job array.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use anyhow::Context;
use clap::Subcommand;

use crate::error::{bad_input, usage_error_line, Interrupted};
use crate::sweep::file::{shell_line, SweepCommand};
use crate::sweep::local::{self, Event};
use crate::sweep::slurm::{self, SlurmOptions};
use crate::sweep::status::{self, State};
use crate::sweep::task::{self, run_state, Outcome, RunState, TaskEnv};
use crate::sweep::{self as sw, Manifest, Sweep};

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

#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    /// The sweep file (TOML).
    pub file: PathBuf,
    /// Sweep directory (default results/sweeps/<name>).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Tasks at a time on the local executor (sets the threads shown).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub jobs: u32,
}

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The sweep file (TOML).
    pub file: PathBuf,
    /// Where the tasks run.
    #[arg(long, value_enum, default_value_t = Executor::Local)]
    pub executor: Executor,
    /// Sweep directory (default results/sweeps/<name>).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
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
    /// The sweep file (TOML); the Slurm script passes the sweep directory's copy.
    pub file: PathBuf,
    /// The task's index (0-based, as `sweep plan` lists them).
    #[arg(long)]
    pub index: usize,
    /// Sweep directory (default results/sweeps/<name>).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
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

/// Check one task's arguments (after the command's name) against the command's own `Args`, as
/// `fivebar <command>` parses them.
fn check_task_args(command: SweepCommand, args: Vec<String>) -> Result<(), String> {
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

/// Read and check the sweep file: the file itself, then each task's command line against the
/// command's own arguments. Returns the sweep and the file's text.
fn load(file: &Path) -> anyhow::Result<(Sweep, String)> {
    let text = std::fs::read_to_string(file)
        .map_err(|e| bad_input(format!("{}: cannot read: {e}", file.display())))?;
    let sweep =
        Sweep::parse(&text, &file.display().to_string()).map_err(|e| bad_input(e.to_string()))?;
    for t in sweep.tasks() {
        // The arguments of the task's command line, after the command's name.
        let args = t
            .start_args(sweep.command, Path::new("x"), 1)
            .into_iter()
            .skip(1)
            .collect();
        if let Err(e) = check_task_args(sweep.command, args) {
            return Err(bad_input(format!(
                "{}: task {} ({}): {e}",
                file.display(),
                t.index,
                t.name
            )));
        }
    }
    Ok((sweep, text))
}

fn sweep_dir(out: &Option<PathBuf>, sweep: &Sweep) -> PathBuf {
    out.clone().unwrap_or_else(|| sw::default_dir(&sweep.name))
}

fn exe() -> anyhow::Result<PathBuf> {
    std::env::current_exe().context("cannot find this program's own path")
}

fn plan(a: PlanArgs) -> anyhow::Result<()> {
    let (sweep, _) = load(&a.file)?;
    let dir = sweep_dir(&a.out, &sweep);
    let threads = local::threads_per_task(local::cores(), a.jobs as usize);
    println!(
        "sweep {}: {} of fivebar {} ({}), in {}",
        sweep.name,
        sw::plural(sweep.tasks().len(), "task"),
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
        .max()
        .unwrap_or(4)
        .max(4);
    println!("{:>5}  {:width$}  command", "index", "task");
    for t in sweep.tasks() {
        let mut line = vec!["fivebar".to_string()];
        line.extend(t.start_args(sweep.command, &dir.join(&t.name), threads));
        println!("{:>5}  {:width$}  {}", t.index, t.name, shell_line(&line));
    }
    Ok(())
}

fn stop_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    // Ctrl-C reaches the tasks' commands too (one process group): each stops after its current
    // generation, resumable; the sweep starts no further task.
    let _ = ctrlc::set_handler(move || {
        if !f.swap(true, Ordering::SeqCst) {
            eprintln!(
                "\nfivebar sweep: interrupted; no further task starts (run the sweep again to go on)"
            );
        }
    });
    flag
}

fn outcome_line(o: &Result<Outcome, String>) -> String {
    match o {
        Ok(Outcome::AlreadyDone) => "done already, skipped".into(),
        Ok(Outcome::Busy(why)) => format!("left alone: {why}"),
        Ok(Outcome::Ran(a)) => {
            let how = match a.mode {
                task::Mode::Start => "",
                task::Mode::Resume => " (resumed)",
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

/// After the tasks ran: 0 if every task is done, else one line naming those that are not.
fn finish(dir: &Path, interrupted: bool) -> anyhow::Result<()> {
    let st = status::status(dir)?;
    if interrupted {
        return Err(anyhow::Error::new(Interrupted(format!(
            "sweep interrupted with {} of {} tasks done; run it again to go on",
            st.counts.done,
            st.tasks.len()
        ))));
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
        anyhow::bail!(
            "{} of {} tasks not done: {}; see fivebar sweep status {}",
            not_done.len(),
            st.tasks.len(),
            not_done.join(", "),
            dir.display()
        );
    }
    // `report` aggregates optimize sweeps; the tasks of the others are compared directly.
    let next = match st.command {
        crate::sweep::file::SweepCommand::Optimize => format!("fivebar report {}", dir.display()),
        crate::sweep::file::SweepCommand::Front => {
            format!("compare the fronts: fivebar report {}/*/", dir.display())
        }
        crate::sweep::file::SweepCommand::Robustness => {
            format!("each task's summary.md in {}", dir.display())
        }
    };
    println!(
        "sweep {}: all {} tasks done in {} ({next})",
        st.name,
        st.tasks.len(),
        dir.display()
    );
    Ok(())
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
    let (sweep, text) = load(&a.file)?;
    let dir = sweep_dir(&a.out, &sweep);
    match a.executor {
        Executor::Local => {
            let manifest = sw::prepare(&dir, &sweep, &text)?;
            run_local(&a, &dir, &manifest)
        }
        Executor::Slurm => run_slurm(&a, &dir, &sweep, &text),
    }
}

fn run_local(a: &RunArgs, dir: &Path, manifest: &Manifest) -> anyhow::Result<()> {
    let jobs = a.jobs.unwrap_or(1) as usize;
    let exe = exe()?;
    let env = TaskEnv {
        exe: &exe,
        sweep_dir: dir,
        command: manifest.command,
        threads: local::threads_per_task(local::cores(), jobs),
        slurm_job: None,
    };
    let n = manifest.tasks.len();
    if !a.quiet {
        eprintln!(
            "fivebar sweep: {} of fivebar {}, {jobs} at a time with {} each → {}",
            sw::plural(n, "task"),
            manifest.command,
            sw::plural(env.threads, "thread"),
            dir.display()
        );
    }
    let stop = stop_flag();
    let quiet = a.quiet;
    let on_event = move |e: Event| {
        let Event::Finished {
            index,
            name,
            outcome,
        } = e;
        if !quiet {
            eprintln!("[{}/{n}] {name}: {}", index + 1, outcome_line(outcome));
        }
    };
    local::run_all(&env, manifest, jobs, &stop, &on_event);
    finish(dir, stop.load(Ordering::SeqCst))
}

fn run_slurm(a: &RunArgs, dir: &Path, sweep: &Sweep, text: &str) -> anyhow::Result<()> {
    let opts = SlurmOptions {
        cpus_per_task: a.cpus_per_task.unwrap_or(1) as usize,
        time: a.time.clone(),
        partition: a.partition.clone(),
        account: a.account.clone(),
        limit: a.jobs.map_or(sweep.tasks().len(), |j| j as usize),
    };
    for (flag, v) in [
        ("--time", &opts.time),
        ("--partition", &opts.partition),
        ("--account", &opts.account),
    ] {
        if let Some(v) = v {
            slurm::check_sbatch_value(flag, v).map_err(bad_input)?;
        }
    }
    // The script names the sweep directory and the working directory by absolute path, on
    // #SBATCH lines too; both are checked before anything is written.
    let abs =
        std::path::absolute(dir).with_context(|| format!("cannot resolve {}", dir.display()))?;
    let cwd = std::env::current_dir().context("cannot read the working directory")?;
    for (what, p) in [("--out", &abs), ("the working directory", &cwd)] {
        slurm::check_sbatch_value(what, &p.display().to_string()).map_err(bad_input)?;
    }
    let manifest = sw::prepare(dir, sweep, text)?;
    let jobs = slurm::read_jobs(dir)?;
    if !a.dry_run && !jobs.jobs.is_empty() {
        let queued = slurm::active_all(&jobs.ids(), &slurm::job_name(&manifest.name))?;
        if let Some(q) = queued.first() {
            return Err(bad_input(format!(
                "{}: job {} of this sweep is still queued or running ({} tasks); wait for it or \
                 scancel {}",
                dir.display(),
                q.array_job,
                queued.len(),
                q.array_job
            )));
        }
    }
    let todo: Vec<usize> = manifest
        .tasks
        .iter()
        .filter(|t| run_state(&dir.join(&t.name)) != RunState::Complete)
        .map(|t| t.index)
        .collect();
    if todo.is_empty() {
        println!(
            "sweep {}: all {} tasks are done in {}; nothing to submit",
            manifest.name,
            manifest.tasks.len(),
            dir.display()
        );
        return Ok(());
    }
    let script_text = slurm::script(&exe()?, &abs, &cwd, &manifest.name, &todo, &opts);
    let script = slurm::write_script(dir, &script_text)?;
    let array = slurm::array_spec(&todo, opts.limit);
    if a.dry_run {
        println!(
            "wrote {} (array {array}, {} of {} tasks); submit it with: sbatch {}",
            script.display(),
            todo.len(),
            manifest.tasks.len(),
            script.display()
        );
        return Ok(());
    }
    let id = slurm::submit(&script)?;
    slurm::record_job(dir, &id, &array, &todo)?;
    println!(
        "submitted job array {id} ({array}: {} of {} tasks) from {}; follow it with fivebar sweep \
         status {}",
        todo.len(),
        manifest.tasks.len(),
        script.display(),
        dir.display()
    );
    if a.wait {
        slurm::wait(
            &id,
            &slurm::job_name(&manifest.name),
            Duration::from_millis(500),
        )?;
        return finish(dir, false);
    }
    Ok(())
}

fn task_threads(given: Option<u32>) -> usize {
    if let Some(t) = given {
        return t as usize;
    }
    std::env::var("SLURM_CPUS_PER_TASK")
        .ok()
        .and_then(|v| v.trim().parse::<usize>().ok())
        .filter(|&t| (1..=crate::parallel::MAX_THREADS).contains(&t))
        .unwrap_or_else(local::cores)
}

fn run_one(a: TaskArgs) -> anyhow::Result<()> {
    let (sweep, text) = load(&a.file)?;
    let dir = sweep_dir(&a.out, &sweep);
    // The index is checked before anything is written.
    Manifest::of(&sweep).task(a.index)?;
    let manifest = sw::prepare(&dir, &sweep, &text)?;
    let task = manifest.task(a.index)?;
    let exe = exe()?;
    let env = TaskEnv {
        exe: &exe,
        sweep_dir: &dir,
        command: manifest.command,
        threads: task_threads(a.threads),
        slurm_job: slurm::own_job(),
    };
    let outcome = task::run_task(&env, task);
    let line = outcome_line(
        &outcome
            .as_ref()
            .map(Clone::clone)
            .map_err(crate::error::error_line),
    );
    println!("task {} ({}): {line}", task.index, task.name);
    match outcome? {
        Outcome::Ran(att) if !att.succeeded() => match att.exit_code {
            Some(130) => Err(anyhow::Error::new(Interrupted(format!(
                "task {} ({}) interrupted; run it again to resume",
                task.index, task.name
            )))),
            _ => anyhow::bail!(
                "task {} ({}) failed: {}",
                task.index,
                task.name,
                att.reason.as_deref().unwrap_or("?")
            ),
        },
        _ => Ok(()),
    }
}

fn show_status(a: StatusArgs) -> anyhow::Result<()> {
    let st = status::status(&a.dir)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&st)?);
    } else {
        print!("{}", status::text(&st));
    }
    Ok(())
}
