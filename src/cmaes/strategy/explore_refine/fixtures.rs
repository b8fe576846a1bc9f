//! The problems and configurations of the explore-refine tests.

use crate::cmaes::{
    CoarseScan, Discrete, DiscreteMode, Executor, ExecutorConfig, ExecutorState, ExploreRefine,
    Labels, Problem, Restarts, RunResult, Schedule, SolverConfig, StopCriteria,
};

/// A mixed problem whose two discrete coordinates are categorical: 5 levels each, a cost
/// table with its minimum (−1) at levels (1, 3), far from the table's other good cells,
/// plus a sphere in the three continuous coordinates centred at 0.3 + 0.1·(first level).
pub(super) struct Categorical;

const TABLE: [[f64; 5]; 5] = [
    [0.2, 0.9, 0.1, 0.8, 0.3],
    [0.7, 0.6, 0.9, -1.0, 0.8],
    [0.05, 0.8, 0.7, 0.9, 0.6],
    [0.9, 0.4, 0.8, 0.7, 0.9],
    [0.3, 0.9, 0.2, 0.8, 0.0],
];

impl Problem for Categorical {
    type Info = ();
    fn evaluate(&self, x: &[f64], _generation: u64) -> (f64, ()) {
        let level = |v: f64| ((v * 4.0).round() as usize).min(4);
        let (a, b) = (level(x[3]), level(x[4]));
        let c = 0.3 + 0.1 * a as f64;
        let sphere: f64 = x[..3].iter().map(|v| (v - c).powi(2)).sum();
        (sphere + TABLE[a][b], ())
    }
}

/// Labels of [`Categorical`]'s points by their first discrete coordinate's level: of the
/// starts in one level only the best is refined.
pub(super) struct ByLevel;

impl Labels for ByLevel {
    fn label(&self, x: &[f64]) -> Vec<i64> {
        vec![(x[3] * 4.0).round() as i64]
    }
}

/// Explore-refine on [`Categorical`]: λ 8, both discrete coordinates scanned together and held
/// by the local CMA-ES, 2 starts.
pub(super) fn explore_refine_config(seed: u64, budget: u64) -> ExecutorConfig {
    let mut solver = SolverConfig::new(vec![0.5; 5], 0.2, seed);
    solver.popsize = Some(8);
    solver.bounds = Some((vec![0.0; 5], vec![1.0; 5]));
    solver.discrete = vec![
        Discrete::uniform(3, 0.0, 1.0, 5),
        Discrete::uniform(4, 0.0, 1.0, 5),
    ];
    solver.discrete_mode = DiscreteMode::Margin { alpha: None };
    ExecutorConfig {
        solver,
        stop: StopCriteria {
            max_evaluations: Some(budget),
            ..StopCriteria::default()
        },
        restarts: Restarts::ExploreRefine,
        explore_refine: Some(ExploreRefine {
            explore_share: 0.3,
            explore_tol: 0.05,
            explore_random: false,
            refine_starts: 2,
            refine_sigma: 0.05,
            refine_tol: 1e-4,
            refine_evals: 600,
            refine_fixed: vec![3, 4],
            scan_groups: vec![vec![3, 4]],
            scan_coarse: None,
            schedule: Schedule::InTurn,
            ladder: None,
            draws: None,
        }),
    }
}

/// Explore-refine with coarse-to-fine scans (stride 2, the 3 best looked at closer) and
/// the halving schedule.
pub(super) fn halving_config(seed: u64, budget: u64) -> ExecutorConfig {
    let mut cfg = explore_refine_config(seed, budget);
    let er = cfg.explore_refine.as_mut().unwrap();
    er.scan_coarse = Some(CoarseScan { stride: 2, keep: 3 });
    er.schedule = Schedule::Halving;
    cfg
}

/// One generation's points and its costs (as bits).
pub(super) type Generation = (Vec<Vec<f64>>, Vec<u64>);

/// Every generation's points and costs, and the result, of `state` run to its end on
/// [`Categorical`].
pub(super) fn points_of(state: ExecutorState) -> (Vec<Generation>, RunResult) {
    let mut gens = Vec::new();
    let result = Executor::resume(&Categorical, state)
        .observe_with(|r| {
            let xs = r.xs.iter().map(|x| x.iter().copied().collect()).collect();
            gens.push((xs, r.costs.iter().map(|c| c.to_bits()).collect()));
            Ok(())
        })
        .run()
        .unwrap();
    (gens, result)
}
