//! The co-design problem every search solves: a normalised point → decoded design → Stage-1
//! lookup → model → one episode → cost (or, for a multi-objective search, the objectives (−|X|,
//! E)). Pure (`&self`) and thread-safe; a candidate that cannot be built or simulated is
//! infeasible with its reason and gets the infeasible cost. It is a [`Problem`] for the CMA-ES
//! (with the hooks of [`super::search_hooks`]) and a [`MoProblem`] for the multi-objective
//! solvers.

use std::sync::Arc;

use super::objectives::fitness;
use super::sample::{Robust, RobustFigures, RobustStat, Sample};
use super::variables::Space;
use crate::cmaes::Problem;
use crate::design::{ActuatorSource, ResolvedDesign};
use crate::moo::{Fitness, MoProblem};
use crate::sim::{evaluate_design, Evaluation, Scoring};

/// The co-design problem.
pub struct CodesignProblem {
    /// Search space of the case.
    pub space: Space,
    /// Stage-1 actuator data.
    pub source: Arc<dyn ActuatorSource + Send>,
    /// Cost weights and physics mode.
    pub scoring: Scoring,
    /// The robust cost (`--robust`), if asked for.
    pub robust: Option<Robust>,
    /// The largest energy a multi-objective search searches \[J\] (`front --max-energy`; a
    /// single-objective search has no cap: infinity).
    pub max_energy_j: f64,
    /// Confirm every candidate below the best cost so far at a quarter of the time step
    /// ([`super::search_hooks::TimestepConfirmation`]; strict physics only): a jump that only
    /// the 1 ms step makes cheap then neither steers the search nor becomes its result.
    pub confirm_timestep: bool,
}

impl CodesignProblem {
    /// Evaluate one normalised free vector (as a candidate of generation `generation`, which
    /// only a robust cost depends on).
    pub(crate) fn sample(&self, x: &[f64], generation: u64) -> Sample {
        let decoded = self.space.decode(x);
        let done = evaluate_design(
            "candidate",
            &decoded.design,
            self.source.as_ref(),
            &self.scoring,
        );
        let mut eval = done.eval;
        let robust = match (&self.robust, &done.resolved) {
            (Some(rb), Some(r)) if eval.feasible => {
                let f = robust_figures(r, rb, generation, &self.scoring, eval.cost);
                eval.cost = f.cost;
                Some(f)
            }
            _ => None,
        };
        Sample {
            y: decoded.y,
            design: decoded.design,
            resolved: done.resolved,
            eval,
            robust,
        }
    }
}

/// The robust figures of the resolved design `d` over generation `generation`'s perturbations.
/// `unperturbed` is the cost of the unperturbed model (already evaluated).
fn robust_figures(
    d: &ResolvedDesign,
    rb: &Robust,
    generation: u64,
    s: &Scoring,
    unperturbed: f64,
) -> RobustFigures {
    use crate::robustness::{analysis::physical_distance, evaluate_perturbed, Uncertainties};
    use crate::stats::quantile;
    let seed = rb.generation_seed(generation);
    let u = Uncertainties::default();
    let evals: Vec<Evaluation> = (0..rb.samples as u64)
        .map(|k| evaluate_perturbed("candidate", d, &u.sample(seed, k), s))
        .collect();
    let costs: Vec<f64> = evals.iter().map(|e| e.cost).collect();
    let dist: Vec<f64> = evals.iter().map(physical_distance).collect();
    let energy: Vec<f64> = evals
        .iter()
        .filter(|e| e.feasible)
        .map(|e| s.weights.energy.of(&e.jump))
        .collect();
    let q = |v: &[f64], p: f64| quantile(v, p).unwrap_or(f64::NAN);
    let cost = match rb.stat {
        RobustStat::Mean => costs.iter().sum::<f64>() / costs.len().max(1) as f64,
        RobustStat::P10 => q(&costs, 0.9),
    };
    RobustFigures {
        samples: rb.samples,
        stat: rb.stat,
        cost,
        unperturbed_cost: unperturbed,
        cost_p10: q(&costs, 0.1),
        cost_p50: q(&costs, 0.5),
        cost_p90: q(&costs, 0.9),
        distance_p10_m: q(&dist, 0.1),
        distance_p50_m: q(&dist, 0.5),
        energy_p50_j: quantile(&energy, 0.5),
        physical_share: energy.len() as f64 / evals.len().max(1) as f64,
    }
}

impl CodesignProblem {
    /// Whether candidates are confirmed at a quarter of the time step: asked for, under strict
    /// physics, and not with a robust cost (whose perturbed samples are the check).
    pub fn confirms(&self) -> bool {
        self.confirm_timestep && self.scoring.physics.rejects() && self.robust.is_none()
    }
}

impl Problem for CodesignProblem {
    type Info = Sample;
    fn evaluate(&self, x: &[f64], generation: u64) -> (f64, Sample) {
        let s = self.sample(x, generation);
        (s.eval.cost, s)
    }
}

impl MoProblem for CodesignProblem {
    type Info = Sample;
    fn evaluate(&self, x: &[f64], generation: u64) -> (Fitness, Sample) {
        let s = self.sample(x, generation);
        (
            fitness(&s, self.scoring.weights.energy, self.max_energy_j),
            s,
        )
    }
}
