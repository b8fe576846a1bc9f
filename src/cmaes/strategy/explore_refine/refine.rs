//! A refinement: one start refined in cycles (the scans, then the ladder, then a local CMA-ES
//! with the fixed coordinates held), another cycle while a cycle gains, and the local CMA-ES
//! instances themselves.

use super::state_machine::{ExploreRefineRun, Refinement};
use crate::cmaes::instances::{Next, Role};
use crate::cmaes::problem::CmaesError;
use crate::cmaes::solver::{Best, CmaEs, SolverConfig};
use crate::cmaes::strategy::restart_strategy::Context;

/// A refinement cycle that lowers the incumbent's cost by more than this share of its
/// magnitude (at least 1e-9 absolute) is followed by another.
pub const CYCLE_GAIN: f64 = 1e-2;

impl ExploreRefineRun {
    /// Begin the refinement of `start` with its first cycle. After the halving schedule's
    /// first round, its label is remembered as refined.
    pub(super) fn begin_refinement(
        &mut self,
        cx: &mut Context<'_>,
        start: Best,
    ) -> Result<Next, CmaesError> {
        if !self.first_round {
            if let Some(label) = cx.label(&start.x) {
                if !self.refined_labels.contains(&label) {
                    self.refined_labels.push(label);
                }
            }
        }
        self.refinement = Some(Refinement {
            cycle_start: start.f,
            incumbent: start,
            group: 0,
            fine: false,
            one_cycle: self.first_round,
            rungs: Vec::new(),
            draws: Vec::new(),
            rung: None,
        });
        self.begin_cycle(cx)
    }

    /// A refinement cycle: the scans, then the local CMA-ES (only the latter without groups).
    pub(super) fn begin_cycle(&mut self, cx: &mut Context<'_>) -> Result<Next, CmaesError> {
        if let Some(r) = self.refinement.as_mut() {
            r.group = 0;
            r.fine = false;
        }
        if !self.params.scan_groups.is_empty() && self.scan_fits(cx, 0) {
            self.begin_scan(cx)
        } else {
            self.begin_local(cx)
        }
    }

    /// The step after a local CMA-ES (a cycle's own, a draw's or a rung's) whose best point is
    /// `ended`: the next rung, the cycle's own local CMA-ES after the last rung, another cycle
    /// while the cycle gains, or the next start.
    pub(super) fn after_local(
        &mut self,
        cx: &mut Context<'_>,
        ended: Option<Best>,
    ) -> Result<Next, CmaesError> {
        let r = self.refinement_mut()?;
        // A rung that does not beat the incumbent proposes its result as a start of its own
        // (its free coordinates are re-tuned for another level); a draw that does not is
        // dropped.
        let mut proposal = None;
        if let Some(b) = ended {
            if b.f < r.incumbent.f {
                r.incumbent = b;
            } else if r.rung.is_some_and(|k| k >= r.draws.len()) {
                proposal = Some(b);
            }
        }
        if let Some(p) = proposal {
            let incumbent = r.incumbent.clone();
            self.propose(cx, &incumbent, p);
        }
        if self.refinement_mut()?.rung.is_some() {
            return self.after_rung(cx);
        }
        let r = self.refinement_mut()?;
        if r.one_cycle {
            // The halving schedule's first round: one cycle, then the next start.
            let done = r.incumbent.clone();
            self.round_results.push(done);
            self.refinement = None;
            return self.next_start(cx);
        }
        let gain = r.cycle_start - r.incumbent.f;
        if gain > (CYCLE_GAIN * r.incumbent.f.abs()).max(1e-9) {
            r.cycle_start = r.incumbent.f;
            return self.begin_cycle(cx);
        }
        self.refinement = None;
        self.next_start(cx)
    }

    /// The local CMA-ES of a cycle, from the incumbent, with `refine_fixed` held.
    pub(super) fn begin_local(&mut self, cx: &mut Context<'_>) -> Result<Next, CmaesError> {
        let start = self.refinement_mut()?.incumbent.x.clone();
        self.begin_local_from(cx, start, self.params.refine_evals)
    }

    /// A local CMA-ES from `start` with `refine_fixed` held at its values, of at most `evals`
    /// evaluations (at least one generation).
    pub(super) fn begin_local_from(
        &self,
        cx: &Context<'_>,
        start: Vec<f64>,
        evals: u64,
    ) -> Result<Next, CmaesError> {
        let er = &self.params;
        let lambda = cx.solver.resolved_popsize();
        let fixed = er.refine_fixed.iter().map(|&i| (i, start[i])).collect();
        let reduced = SolverConfig {
            x0: start,
            ..cx.solver.clone()
        }
        .without(&er.refine_fixed);
        let solver = CmaEs::with_overrides(&reduced, lambda, er.refine_sigma, cx.index as u64)?;
        Ok(Next::Solver {
            solver: Box::new(solver),
            role: Role::Refine,
            fixed,
            budget: Some(evals.max(lambda as u64)),
        })
    }
}
