//! Helpers of the executor's and the strategies' tests: a test function as a problem, a
//! configuration, and runs that record every generation's costs, interrupted and resumed
//! through a checkpoint.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use super::testfns::BenchFunction;
use super::{
    load_checkpoint, CheckpointWriter, Executor, ExecutorConfig, ExecutorState, Problem, Restarts,
    RunResult, SolverConfig, StopCriteria,
};

/// A test function as a problem (its information: the dimension).
pub(crate) struct Fun(pub(crate) BenchFunction);

impl Problem for Fun {
    type Info = usize;
    fn evaluate(&self, x: &[f64], _generation: u64) -> (f64, usize) {
        (self.0.eval(x), x.len())
    }
}

/// A single run from `x0` with `sigma0` and `seed`, to a cost of 1e-8 within 100 000
/// evaluations.
pub(crate) fn config(x0: Vec<f64>, sigma0: f64, seed: u64) -> ExecutorConfig {
    ExecutorConfig {
        solver: SolverConfig::new(x0, sigma0, seed),
        stop: StopCriteria {
            target: Some(1e-8),
            max_evaluations: Some(100_000),
            ..StopCriteria::default()
        },
        restarts: Restarts::None,
        explore_refine: None,
    }
}

/// Every cost of every generation, as bits, plus the result, on `threads` threads.
pub(crate) fn trace<P: Problem>(
    problem: &P,
    cfg: ExecutorConfig,
    threads: usize,
) -> (Vec<Vec<u64>>, RunResult) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut gens = Vec::new();
        let result = Executor::new(problem, cfg)
            .unwrap()
            .observe_with(|r| {
                assert_eq!(r.infos.len(), r.costs.len());
                gens.push(r.costs.iter().map(|c| c.to_bits()).collect());
                Ok(())
            })
            .run()
            .unwrap();
        (gens, result)
    })
}

/// Run `cfg` with a checkpoint after every generation and the stop flag raised at
/// generation `cut`: every generation's costs (as bits), the result, and the state read
/// back from the checkpoint.
pub(crate) fn interrupted_at<P: Problem>(
    p: &P,
    cfg: ExecutorConfig,
    cut: u64,
) -> (Vec<Vec<u64>>, RunResult, ExecutorState) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("state.json");
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    let mut before = Vec::new();
    let result = Executor::new(p, cfg)
        .unwrap()
        .observer(CheckpointWriter::new(&path))
        .observe_with(|r| {
            before.push(r.costs.iter().map(|c| c.to_bits()).collect::<Vec<u64>>());
            if r.generation == cut {
                flag.store(true, Ordering::SeqCst);
            }
            Ok(())
        })
        .stop_flag(stop)
        .run()
        .unwrap();
    (before, result, load_checkpoint(&path).unwrap())
}

/// Continue `state` to its end: every generation's costs (as bits) and the result.
pub(crate) fn resumed<P: Problem>(p: &P, state: ExecutorState) -> (Vec<Vec<u64>>, RunResult) {
    let mut after = Vec::new();
    let result = Executor::resume(p, state)
        .observe_with(|r| {
            after.push(r.costs.iter().map(|c| c.to_bits()).collect::<Vec<u64>>());
            Ok(())
        })
        .run()
        .unwrap();
    (after, result)
}
