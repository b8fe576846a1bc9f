//! The local executor: the tasks of a sweep on this machine, `jobs` at a time, in the sweep's
//! order, each command with `threads` evaluation threads. The results do not depend on `jobs`
//! (each task is a separate process, and a run's results do not depend on its threads).

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use super::task::{run_task, Outcome, TaskEnv};
use super::Manifest;

/// Evaluation threads per task when `jobs` tasks share `cores`: max(1, cores / jobs).
pub fn threads_per_task(cores: usize, jobs: usize) -> usize {
    (cores / jobs.max(1)).max(1)
}

/// The cores of this machine (at least 1).
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// What the pool tells its caller as it goes.
#[derive(Debug)]
pub enum Event<'a> {
    /// A task has been dealt with.
    Finished {
        /// Its index.
        index: usize,
        /// Its name.
        name: &'a str,
        /// What happened (an error is the sweep's own failure on this task).
        outcome: &'a Result<Outcome, String>,
    },
}

/// Run every task of `manifest` (each through [`run_task`], which skips finished ones and
/// leaves alone those another process works on), `jobs` at a time. `stop` raised: no further
/// task is started; those running finish (or stop on their own Ctrl-C). Returns the outcome of
/// each task that was dealt with, in index order.
pub(crate) fn run_all(
    env: &TaskEnv,
    manifest: &Manifest,
    jobs: usize,
    stop: &AtomicBool,
    on_event: &(dyn Fn(Event) + Sync),
) -> Vec<(usize, Result<Outcome, String>)> {
    let next = AtomicUsize::new(0);
    let results = Arc::new(Mutex::new(Vec::new()));
    std::thread::scope(|s| {
        for _ in 0..jobs.clamp(1, manifest.tasks.len().max(1)) {
            s.spawn(|| loop {
                if stop.load(Ordering::SeqCst) {
                    break;
                }
                let i = next.fetch_add(1, Ordering::SeqCst);
                let Some(task) = manifest.tasks.get(i) else {
                    break;
                };
                let outcome =
                    run_task(env, task).map_err(|e| crate::error::one_line(&e.to_string()));
                on_event(Event::Finished {
                    index: task.index,
                    name: &task.name,
                    outcome: &outcome,
                });
                results
                    .lock()
                    .unwrap_or_else(|p| p.into_inner())
                    .push((task.index, outcome));
            });
        }
    });
    let mut v = std::mem::take(&mut *results.lock().unwrap_or_else(|p| p.into_inner()));
    v.sort_by_key(|(i, _)| *i);
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threads_are_shared_between_jobs() {
        assert_eq!(threads_per_task(8, 1), 8);
        assert_eq!(threads_per_task(8, 3), 2);
        assert_eq!(threads_per_task(2, 4), 1);
        assert_eq!(threads_per_task(1, 0), 1);
    }
}
