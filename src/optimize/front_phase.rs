//! The front phase of an explore-refine run (`front_share` > 0): the default `fivebar front`
//! search (MO-CMA-ES over distance and energy, same seed) on the first share of the budget,
//! written into the run's own logs and checkpoint, whose best distinct points by the run's
//! weighted cost become starts of the refinement ([`crate::cmaes::ExecutorState::add_starts`]).
//!
//! Why: on Case C the fronts hold the far backward jumps that explore instances from x0 miss on
//! some seeds, and the explore instances hold them on others (docs/search.md, "Front starts,
//! halving and the ladder, without the draws"). Its evaluations are the run's: `samples.csv` numbers them as instance 0,
//! generations 1 to G; the optimiser's generations and instances follow.

use std::cell::RefCell;
use std::rc::Rc;

use indicatif::ProgressBar;

use super::checkpoint::{FrontPhase, FrontPoint, FrontStart};
use super::config::OptimizeConfig;
use super::record::{Generation, RunRecord};
use crate::cmaes::{Best, ExecutorState};
use crate::codesign::problem::CodesignProblem;
use crate::front::run::{track_front, Rep};
use crate::moo::{MoExecutor, MoSolver, MoStop, MoTermination, Observer, ObserverError};
use crate::run::{checkpoint, SearchError};

/// The one observer of the front phase: the front, the elite, both logs, the checkpoint and
/// the progress bar, in that order, after every generation.
struct PhaseLog<'a> {
    config: &'a OptimizeConfig,
    record: Rc<RefCell<RunRecord>>,
    /// The optimiser's state, not yet started (the checkpoint holds it).
    state: &'a ExecutorState,
    bar: ProgressBar,
}

impl Observer<Rep<'_>> for PhaseLog<'_> {
    fn observe(&mut self, r: &Rep<'_>) -> Result<(), ObserverError> {
        let mut rec = self.record.borrow_mut();
        let rec = &mut *rec;
        let phase = rec
            .front_phase
            .as_mut()
            .expect("the front phase runs with its record");
        track_front(
            &mut phase.front,
            r,
            |p| p.id,
            |id, k, x, s| FrontPoint {
                id,
                start: FrontStart {
                    generation: r.generation,
                    index: k,
                    cost: s.eval.cost,
                    distance_m: s.eval.jump.distance_m,
                    energy_j: s.eval.jump.energy_j,
                    design: s.design.to_string(),
                },
                x,
                feasible: s.eval.feasible,
                label: crate::codesign::search_hooks::actuator_key(&s.design),
            },
        );
        if let Some(b) = r
            .infos
            .iter()
            .filter(|s| s.eval.feasible)
            .map(|s| s.eval.cost)
            .min_by(f64::total_cmp)
        {
            if phase.best_cost.is_none_or(|c| b < c) {
                phase.best_cost = Some(b);
            }
        }
        let front_now = FrontPhase {
            solver: Some(r.solver.clone()),
            generations: r.solver.generation(),
            evaluations: r.solver.evaluations(),
            front: phase.front.clone(),
            starts: None,
            best_cost: phase.best_cost,
        };
        let costs: Vec<f64> = r.infos.iter().map(|s| s.eval.cost).collect();
        let g = Generation {
            generation: r.generation,
            run: 0,
            evaluations: r.solver.evaluations(),
            // The MO-CMA-ES has a step size per member, not one.
            sigma: f64::NAN,
            xs: r.xs,
            costs: &costs,
            infos: r.infos,
        };
        rec.add_to_elite(&g);
        rec.log_samples(&g)?;
        rec.log_generation(&g)?;
        let front_size = front_now.front.len();
        let cp = rec.checkpoint(self.config, self.state, Some(front_now));
        checkpoint::save(&rec.run.dir, &cp)?;
        self.bar.set_position(r.generation);
        self.bar.set_message(format!(
            "front phase: evals {} front {front_size} best cost {:.4}",
            r.solver.evaluations(),
            rec.best_figures().0
        ));
        Ok(())
    }
}

/// Run the front phase in `record` (its `front_phase`, not yet ended) to its budget, then hand
/// its starts to `state`. `Ok(false)`: the stop flag ended it first (the checkpoint is the last
/// generation's; a resume continues the phase).
pub fn run(
    config: &OptimizeConfig,
    problem: &CodesignProblem,
    record: &Rc<RefCell<RunRecord>>,
    state: &mut ExecutorState,
    bar: &ProgressBar,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
) -> Result<bool, SearchError> {
    let solver = record
        .borrow()
        .front_phase
        .as_ref()
        .and_then(|p| p.solver.clone())
        .expect("the front phase runs with its record and its solver");
    let mut ex = MoExecutor::new(
        solver,
        problem,
        MoTermination::evaluations(config.front_evaluations()),
    )
    .observer(PhaseLog {
        config,
        record: record.clone(),
        state,
        bar: bar.clone(),
    })
    .stop_flag(stop);
    let stopped = ex.run().map_err(|e| SearchError::Solver(Box::new(e)))?;
    let solver = ex.into_solver();
    let mut rec = record.borrow_mut();
    let phase = rec
        .front_phase
        .as_mut()
        .expect("the front phase's record was created before its run");
    phase.generations = solver.generation();
    phase.evaluations = solver.evaluations();
    phase.solver = Some(solver);
    if stopped == MoStop::Interrupted {
        return Ok(false);
    }
    // The phase has ended: its solver is not needed any more (its totals are kept).
    phase.solver = None;
    let chosen = distinct_starts(&phase.front, config.front_starts);
    state
        .add_starts(
            chosen
                .iter()
                .map(|p| Best {
                    x: p.x.clone(),
                    f: p.start.cost,
                })
                .collect(),
        )
        .map_err(|e| SearchError::Solver(Box::new(e)))?;
    phase.starts = Some(chosen.iter().map(|p| p.start.clone()).collect());
    // The front's members are not needed any more (the starts are in the state).
    phase.front.clear();
    Ok(true)
}

/// The `n` best points of `front` by the weighted cost, each with another label than the ones
/// before it ([`crate::codesign::search_hooks::actuator_key`]: another motor pair, or another third
/// of a gear ratio's range on either side). Among equal costs the archive's order decides.
pub(crate) fn distinct_starts(front: &[FrontPoint], n: usize) -> Vec<&FrontPoint> {
    let mut ranked: Vec<&FrontPoint> = front
        .iter()
        .filter(|p| p.feasible && p.start.cost.is_finite())
        .collect();
    ranked.sort_by(|a, b| a.start.cost.total_cmp(&b.start.cost));
    let mut seen: Vec<&Vec<i64>> = Vec::new();
    let mut out = Vec::new();
    for p in ranked {
        if !seen.contains(&&p.label) {
            seen.push(&p.label);
            out.push(p);
            if out.len() == n {
                break;
            }
        }
    }
    out
}
