//! What ends a CMA-ES run or one of its instances: the thresholds of the criteria
//! ([`StopCriteria`], with pycma's defaults) and the reasons ([`Termination`]). The tests of
//! the per-run criteria are in `termination.rs`.

use std::fmt;

use serde::{Deserialize, Serialize};

/// Per-run termination thresholds (plain data, serialisable). The global limits (generations,
/// evaluations, target) apply to the whole executor run, summed over restarts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StopCriteria {
    /// Stop after this many generations in total (`MaxIterations`).
    pub max_generations: Option<u64>,
    /// End a CMA-ES instance after this many of its own generations (`RunIterations`), a local
    /// criterion: with restarts, the next instance follows. Absent in configurations written
    /// before it existed.
    #[serde(default)]
    pub max_run_generations: Option<u64>,
    /// Stop after this many evaluations in total (`MaxEvaluations`), checked after each
    /// generation.
    pub max_evaluations: Option<u64>,
    /// Stop as soon as a cost ≤ target is evaluated (`TargetReached`).
    pub target: Option<f64>,
    /// `TolFun`: the range of the costs of the current generation and of the best costs of the
    /// last ⌊10 + 30 n/λ⌋ generations are both below this (pycma `tolfun`, 1e-11).
    pub tol_fun: f64,
    /// `TolFunHist`: the range of the best costs of the last ⌊10 + 30 n/λ⌋ generations (at
    /// least 10 of them recorded) is below this (pycma `tolfunhist`, 1e-12).
    pub tol_fun_hist: f64,
    /// `TolX`: σ·max(|p_c,i|, √C_ii) (times A_i) below this for every coordinate, in the
    /// units of x (pycma `tolx`, 1e-11).
    pub tol_x: f64,
    /// `ConditionNumber`: the condition number of C exceeds this (pycma `tolconditioncov`,
    /// 1e14).
    pub tol_condition: f64,
    /// `TolUpSigma`: σ·√λ_max(C)/σ0 exceeds this, a sign of divergence (pycma `tolupsigma`,
    /// 1e20).
    pub tol_up_sigma: f64,
    /// `Stagnation`, pycma's `tolstagnation` with its default T = ⌊100 + 100 n^1.5/λ⌋
    /// generations (685 for n = 13, λ = 8, stage2-jump.md §8.3). The best and
    /// median costs of every 5th generation are kept; with l = ⌊max(T/10, entries/10)⌋, the run
    /// stagnates when more than n (5 + 100/λ) generations and more than 100 entries are
    /// recorded, the best cost so far is more than T/2 generations old, and the medians of the
    /// newest l entries of both histories are not better than those of the l before them.
    pub stagnation: bool,
    /// `TolFlatFitness`, pycma's `tolflatfitness`: the best cost of a generation equals the
    /// cost at rank ⌊0.75 λ⌋ for more than F generations in a row. F = 1 (pycma's default), or
    /// 3 + 30 k/n when k of the n coordinates are discrete and handled with margin (pycma's
    /// default with `integer_variables`), since identical grid points then give equal costs.
    pub flat_fitness: bool,
    /// `NoEffectAxis` / `NoEffectCoord` (tutorial, appendix B.3): adding 0.1 σ times a
    /// principal axis, or 0.2 σ √C_ii to a coordinate, does not change the mean.
    pub no_effect: bool,
}

impl Default for StopCriteria {
    fn default() -> Self {
        StopCriteria {
            max_generations: None,
            max_run_generations: None,
            max_evaluations: None,
            target: None,
            tol_fun: 1e-11,
            tol_fun_hist: 1e-12,
            tol_x: 1e-11,
            tol_condition: 1e14,
            tol_up_sigma: 1e20,
            stagnation: true,
            flat_fitness: true,
            no_effect: true,
        }
    }
}

/// Why a run (or a single CMA-ES instance, before a restart) stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Termination {
    /// The generation limit was reached.
    MaxIterations,
    /// The evaluation limit was reached.
    MaxEvaluations,
    /// A cost ≤ target was found.
    TargetReached,
    /// Costs are flat: current generation and recent best costs within `tol_fun`.
    TolFun,
    /// Recent best costs within `tol_fun_hist`.
    TolFunHist,
    /// The search distribution is smaller than `tol_x` in every coordinate.
    TolX,
    /// σ grew by more than `tol_up_sigma` (divergence).
    TolUpSigma,
    /// No improvement of the best and median costs over many generations.
    Stagnation,
    /// The best and most of the other costs of a generation are equal, repeatedly.
    TolFlatFitness,
    /// The condition number of C exceeds `tol_condition`.
    ConditionNumber,
    /// A step along a principal axis no longer changes the mean (numerical precision).
    NoEffectAxis,
    /// A step along a coordinate no longer changes the mean (numerical precision).
    NoEffectCoord,
    /// The eigendecomposition of C failed to converge within its iteration cap.
    EigenFailure,
    /// An update of the distribution would have left the finite range (and was undone).
    NumericalFailure,
    /// An instance used up the evaluation allowance its strategy gave it (a BIPOP
    /// small-population run, a refinement's local CMA-ES).
    RunBudget,
    /// A CMA-ES instance reached its own generation limit (`max_run_generations`).
    RunIterations,
    /// The stop flag was raised (e.g. Ctrl-C); the last checkpoint can be resumed.
    Interrupted,
    /// The spread of the continuous coordinates fell below the instance's tolerance
    /// ([`crate::cmaes::ExploreRefine`]): the instance has found its basin (exploration) or
    /// its optimum to the precision asked (refinement).
    Converged,
    /// A scan of discrete coordinates ([`crate::cmaes::ExploreRefine`]) was evaluated.
    Scanned,
}

impl Termination {
    /// Whether this reason ends the whole optimisation (no restart follows).
    pub fn is_global(self) -> bool {
        matches!(
            self,
            Termination::MaxIterations
                | Termination::MaxEvaluations
                | Termination::TargetReached
                | Termination::Interrupted
        )
    }
}

impl fmt::Display for Termination {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self {
            Termination::MaxIterations => "max iterations",
            Termination::MaxEvaluations => "max evaluations",
            Termination::TargetReached => "target reached",
            Termination::TolFun => "tolfun",
            Termination::TolFunHist => "tolfunhist",
            Termination::TolX => "tolx",
            Termination::TolUpSigma => "tolupsigma",
            Termination::Stagnation => "stagnation",
            Termination::TolFlatFitness => "tolflatfitness",
            Termination::ConditionNumber => "condition number",
            Termination::NoEffectAxis => "no effect axis",
            Termination::NoEffectCoord => "no effect coordinate",
            Termination::EigenFailure => "eigendecomposition failed",
            Termination::NumericalFailure => "numerical failure",
            Termination::RunBudget => "run budget",
            Termination::RunIterations => "run generation limit",
            Termination::Interrupted => "interrupted",
            Termination::Converged => "converged",
            Termination::Scanned => "scanned",
        };
        f.write_str(s)
    }
}
