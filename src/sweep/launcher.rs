//! How a sweep starts the runs of its tasks. A task is a run of one command in its own
//! directory, as a subprocess; which program that is and which arguments it takes belong to the
//! front end that runs the sweep (the command line: its own executable and its flags), so the
//! sweep asks a [`Launcher`] for them and names neither.

use std::path::Path;

use super::file::{SweepCommand, Task};

/// The shell word that stands for a Slurm array task's index in [`Launcher::array_task`]'s
/// arguments; the job script writes it as `"$SLURM_ARRAY_TASK_ID"`.
pub const ARRAY_INDEX: &str = "$SLURM_ARRAY_TASK_ID";

/// The program a sweep's tasks run and the arguments each takes.
pub trait Launcher: Sync {
    /// The program each task runs.
    fn program(&self) -> &Path;
    /// The arguments that start `task` of a `command` sweep afresh in `dir`, with `threads`
    /// evaluation threads and no progress bar; the task's own arguments ([`Task::args`]) come
    /// last.
    fn start(&self, command: SweepCommand, task: &Task, dir: &Path, threads: usize) -> Vec<String>;
    /// The arguments that continue the interrupted run in `dir` (its configuration is in the
    /// run directory).
    fn resume(&self, command: SweepCommand, dir: &Path, threads: usize) -> Vec<String>;
    /// The arguments that run the task with index `index` (a number, or [`ARRAY_INDEX`]) of the
    /// sweep file `file`, into the sweep directory `sweep_dir`: what each Slurm array task runs.
    fn array_task(&self, file: &Path, index: &str, sweep_dir: &Path) -> Vec<String>;
    /// Check a task's arguments as `command` would read them (`Err`: one line on what is wrong).
    fn check(&self, command: SweepCommand, args: Vec<String>) -> Result<(), String>;
}
