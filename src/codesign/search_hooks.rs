//! The co-design's hooks into the CMA-ES executor: what the co-design problem tells the search
//! beyond a candidate's cost. Its [`TimestepConfirmation`] re-simulates, at a quarter of the
//! time step, every candidate below the best cost so far (under strict physics), so that a
//! jump only the 1 ms step makes cheap neither steers the search nor becomes its result. Its
//! [`ActuatorLabels`] label a design by its motors and gear ratios, so that explore-refine
//! refines one start per actuator choice. [`executor`] continues a search's state with both.

use crate::cmaes::{Confirmation, Executor, ExecutorState, Labels};
use crate::design::Design;

use super::problem::CodesignProblem;
use super::sample::Sample;
use super::variables::Space;

/// The quarter-step re-simulation of a candidate ([`crate::sim::Evaluation::confirm_timestep`]):
/// a candidate the check rejects is infeasible, with the infeasible cost.
pub struct TimestepConfirmation<'a> {
    problem: &'a CodesignProblem,
}

impl Confirmation<Sample> for TimestepConfirmation<'_> {
    fn confirm(&self, _x: &[f64], _cost: f64, mut s: Sample) -> (f64, Sample) {
        if let Some(r) = &s.resolved {
            s.eval
                .confirm_timestep("candidate", r, &self.problem.scoring);
        }
        (s.eval.cost, s)
    }
}

/// The label of a design's region: [`actuator_key`] of its decoded design.
pub struct ActuatorLabels<'a> {
    space: &'a Space,
}

impl Labels for ActuatorLabels<'_> {
    /// The motor pair and each side's gear ratio to the nearest multiple of 3 (a third of the
    /// 4–25 range): two designs alike in these are refined as one start (docs/search.md).
    fn label(&self, x: &[f64]) -> Vec<i64> {
        actuator_key(&self.space.decode(x).design)
    }
}

/// The label [`ActuatorLabels`] gives a design: its motors (by index) and each side's gear
/// ratio to the nearest multiple of 3.
pub fn actuator_key(d: &Design) -> Vec<i64> {
    let a = &d.actuator;
    vec![
        a.left.motor.index() as i64,
        a.right.motor.index() as i64,
        (a.left.gear_ratio / 3.0).round() as i64,
        (a.right.gear_ratio / 3.0).round() as i64,
    ]
}

/// The executor that continues `state` on `problem`, with the co-design's labels and, when the
/// problem confirms candidates ([`CodesignProblem::confirms`]), its confirmation.
pub fn executor(problem: &CodesignProblem, state: ExecutorState) -> Executor<'_, CodesignProblem> {
    let executor = Executor::resume(problem, state).label_with(ActuatorLabels {
        space: &problem.space,
    });
    if problem.confirms() {
        executor.confirm_with(TimestepConfirmation { problem })
    } else {
        executor
    }
}
