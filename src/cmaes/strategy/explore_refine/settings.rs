//! The parameters of explore-refine ([`ExploreRefine`], with those of its scans, ladder, draws
//! and schedule) and their checks: plain data, serialisable, written with every run's
//! configuration.

use serde::{Deserialize, Serialize};

use super::grid::{discrete_of, scan_size};
use crate::cmaes::solver::{SolverConfig, StopCriteria};

/// The largest scan (combinations of one group's levels) [`crate::cmaes::Restarts::ExploreRefine`]
/// accepts.
pub const MAX_SCAN: usize = 100_000;

/// The parameters of [`crate::cmaes::Restarts::ExploreRefine`].
///
/// **Exploration.** CMA-ES instances of the first run's λ and σ0, each from x0 on its own
/// random stream, each ending as soon as the spread of its continuous coordinates
/// ([`crate::cmaes::CmaEs::continuous_spread`]) is below `explore_tol` (or at any other
/// criterion): it has found its basin. New explore instances start while fewer than
/// `explore_share` of the budget are spent; the best point of each goes to the archive.
///
/// **Refinement** of the `refine_starts` best archived points, one after the other, each in
/// cycles: for each group of `scan_groups` in turn, every combination of the group's grid
/// levels is evaluated with the other coordinates at the incumbent (one generation), and the
/// best becomes the incumbent; then a local CMA-ES (same λ, σ0 `refine_sigma`, at most
/// `refine_evals` evaluations) searches the other coordinates with `refine_fixed` held at the
/// incumbent's values, until its spread is below `refine_tol`. A cycle that improves the
/// incumbent by more than [`crate::cmaes::CYCLE_GAIN`] (relative) is followed by another. When
/// every start is refined and budget remains, one more explore instance runs and its best is
/// refined if it ranks among the `refine_starts` best of the archive; and so on until the
/// budget is spent.
///
/// Scans are for coordinates whose neighbours on the grid are not their neighbours in the
/// cost: categorical choices, or a grid whose every level is a different part with properties
/// of its own, which a local search along the grid would not cross.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExploreRefine {
    /// Share of the evaluation budget under which new explore instances start, in (0, 1].
    pub explore_share: f64,
    /// An explore instance ends when its continuous spread is below this.
    pub explore_tol: f64,
    /// Explore instances after the first start from points drawn uniformly in the bounds
    /// instead of x0 (absent in configurations written before it existed: x0).
    #[serde(default)]
    pub explore_random: bool,
    /// How many of the best archived points are refined (≥ 1).
    pub refine_starts: usize,
    /// σ0 of the refinement's CMA-ES instances.
    pub refine_sigma: f64,
    /// A refinement instance ends when its continuous spread is below this.
    pub refine_tol: f64,
    /// Evaluation allowance of one refinement instance.
    pub refine_evals: u64,
    /// Coordinates held at the incumbent's values by the refinement's CMA-ES, ascending.
    pub refine_fixed: Vec<usize>,
    /// Groups of discrete coordinates scanned jointly (every combination of their levels).
    pub scan_groups: Vec<Vec<usize>>,
    /// Scan coarse to fine instead of every combination (absent in configurations written
    /// before it existed: every combination).
    #[serde(default)]
    pub scan_coarse: Option<CoarseScan>,
    /// The order in which the starts are refined (absent in configurations written before it
    /// existed: in turn).
    #[serde(default)]
    pub schedule: Schedule,
    /// Rungs of a ladder in every cycle but the halving schedule's first round (absent in
    /// configurations written before it existed: none).
    #[serde(default)]
    pub ladder: Option<Ladder>,
    /// Draws before the first such ladder (absent in configurations written before they
    /// existed: none).
    #[serde(default)]
    pub draws: Option<Draws>,
}

impl ExploreRefine {
    /// Check the parameters against the first instance's configuration and the run's
    /// termination criteria.
    pub(crate) fn check(&self, solver: &SolverConfig, stop: &StopCriteria) -> Result<(), String> {
        if stop.max_evaluations.is_none() {
            return Err("needs an evaluation budget".into());
        }
        if !(self.explore_share > 0.0 && self.explore_share <= 1.0) {
            return Err(format!(
                "explore share {} is not in (0, 1]",
                self.explore_share
            ));
        }
        for (name, v) in [
            ("explore tolerance", self.explore_tol),
            ("refine sigma", self.refine_sigma),
            ("refine tolerance", self.refine_tol),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} {v} is not positive"));
            }
        }
        check_groups(solver, &self.scan_groups)?;
        check_ladder(self.ladder)?;
        check_draws(self.draws, solver)?;
        check_coarse(self.scan_coarse)?;
        let n = solver.x0.len();
        let mut fixed = self.refine_fixed.clone();
        fixed.sort_unstable();
        fixed.dedup();
        if fixed != self.refine_fixed || fixed.iter().any(|&i| i >= n) || fixed.len() >= n {
            return Err(format!(
                "the fixed coordinates {:?} are not distinct ascending indices below {n} leaving one free",
                self.refine_fixed
            ));
        }
        Ok(())
    }
}

/// A scan of a group in two generations: every combination with the group's **last**
/// coordinate at every `stride`-th of its levels (the first and the last level included), then,
/// around each of the `keep` best of those, that coordinate's levels within `stride − 1` of it
/// (the group's other coordinates held at that point's, each point evaluated once). For a
/// group of a 6-level coordinate and a 211-level one, with stride 5 and keep 3: 6 × 43 + at
/// most 24 points instead of 6 × 211.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct CoarseScan {
    /// Every `stride`-th level first (≥ 2).
    pub stride: usize,
    /// How many of the coarse points are looked at closer (≥ 1).
    pub keep: usize,
}

/// A ladder along each scan group's **last** coordinate, between a cycle's scans and its local
/// CMA-ES: for each group in turn, that coordinate moved to each level `step`, 2·`step`, … up to
/// `radius` levels away from the incumbent's (nearest first, below before above), each followed
/// by a short local CMA-ES (`evals`, the refinement's σ0, the fixed coordinates held at the
/// rung's values). A scan holds the other coordinates at the incumbent's, so it ranks a level
/// by the cost it has with the incumbent's free coordinates; a rung re-tunes them for it first.
/// A rung that beats the incumbent becomes it; one that does not is queued as a start of its
/// own (ranked by its cost; one per label ([`crate::cmaes::Labels`]), and none of a label
/// already refined after the first round), since a few hundred evaluations only begin its
/// re-tuning. On a grid of 0.1 with step 10 and radius 30: 6 rungs a side, 1.0 to 3.0 away.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Ladder {
    /// Levels between rungs (≥ 1).
    pub step: usize,
    /// The farthest rung, in levels (≥ `step`).
    pub radius: usize,
    /// The evaluation allowance of each rung's local CMA-ES (≥ 1).
    pub evals: u64,
}

/// Short local CMA-ES instances from random points of the refinement's free coordinates,
/// once in a run: after the scans of the first cycle that is not a first-round cycle of the
/// halving schedule (the best start's, when the schedule is halving), before its ladder.
/// Each draw holds `refine_fixed` at the incumbent's values and sets every other coordinate
/// uniformly in its bounds (from the strategies' own stream, so a resumed run draws the same);
/// its local CMA-ES has the refinement's σ0 and `evals` evaluations. A draw that beats the
/// incumbent becomes it; one that does not is dropped (it has the incumbent's label).
///
/// Why: a refinement's local CMA-ES only looks near its incumbent, and the cost can hold a
/// broad plateau beside a narrow valley that a local search from the plateau rarely finds,
/// while a short run from a random point finds it now and then.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Draws {
    /// How many points are drawn (≥ 1).
    pub count: usize,
    /// The evaluation allowance of each draw's local CMA-ES (≥ 1).
    pub evals: u64,
}

/// The order in which [`crate::cmaes::Restarts::ExploreRefine`] refines its starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Schedule {
    /// Each start refined to the end (cycles while they gain), one after the other.
    #[default]
    InTurn,
    /// One cycle for every start, then their results refined to the end in turn, best first,
    /// while the budget lasts (successive halving in one step: many starts get a look, the
    /// budget goes to the promising ones first). Starts, and results, with the same label
    /// ([`crate::cmaes::Labels`]) are refined once (the best of them).
    Halving,
}

/// Check the scan groups against the first instance's configuration: discrete coordinates
/// only, 1 to [`MAX_SCAN`] combinations each.
fn check_groups(config: &SolverConfig, groups: &[Vec<usize>]) -> Result<(), String> {
    for g in groups {
        if let Some(&i) = g.iter().find(|&&i| discrete_of(config, i).is_none()) {
            return Err(format!("scan coordinate {i} is not a discrete coordinate"));
        }
        let size = scan_size(config, g).unwrap_or(0);
        if g.is_empty() || size > MAX_SCAN {
            return Err(format!(
                "a scan group must have 1 to {MAX_SCAN} combinations, {g:?} has {size}"
            ));
        }
    }
    Ok(())
}

/// Check a coarse scan's parameters.
fn check_coarse(c: Option<CoarseScan>) -> Result<(), String> {
    if c.is_some_and(|c| c.stride < 2 || c.keep == 0) {
        return Err("a coarse scan needs a stride of at least 2 and keeps at least 1".into());
    }
    Ok(())
}

/// Check a ladder's parameters.
fn check_ladder(ladder: Option<Ladder>) -> Result<(), String> {
    if ladder.is_some_and(|l| l.step == 0 || l.radius < l.step || l.evals == 0) {
        return Err(
            "a ladder needs a step of at least 1, a radius of at least a step and an allowance"
                .into(),
        );
    }
    Ok(())
}

/// Check the draws' parameters against the first instance's configuration.
fn check_draws(draws: Option<Draws>, solver: &SolverConfig) -> Result<(), String> {
    if draws.is_some_and(|d| d.count == 0 || d.evals == 0) {
        return Err("draws need a count and an allowance of at least 1".into());
    }
    if draws.is_some() && solver.bounds.is_none() {
        return Err("draws need bounds to draw in".into());
    }
    Ok(())
}
