//! The population sizes of IPOP's and BIPOP's restarts and the evaluations each regime has
//! used. A single run keeps the same ledger, with its one instance recorded in it.

use crate::cmaes::solver::{CmaEs, SolverConfig};

/// Factor by which IPOP (and BIPOP's large regime) increases λ at each restart (IPOP paper).
const POPSIZE_FACTOR: f64 = 2.0;

/// λ of the k-th population increase: ⌊λ0 · 2^k⌋ where, as in pycma, λ0 is the unrounded
/// default 4 + 3 ln n when no population size is given (n = 10: 10, 21, 43, 87, 174, …).
fn ipop_popsize(cfg: &SolverConfig, k: u32) -> usize {
    let base = match cfg.popsize {
        Some(p) => p as f64,
        None => 4.0 + 3.0 * (cfg.x0.len().max(1) as f64).ln(),
    };
    (base * POPSIZE_FACTOR.powi(k as i32)).floor() as usize
}

/// The restarts' population sizes and evaluation counts.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Ledger {
    /// The current instance is a small-population run (BIPOP).
    pub(crate) small_regime: bool,
    /// λ of the last large-regime (or IPOP) instance.
    pub(crate) large_popsize: usize,
    /// Number of population increases done (large regime).
    pub(crate) large_doublings: u32,
    /// Evaluations of the large-regime instances (all instances but BIPOP's small ones).
    pub(crate) evals_large: u64,
    /// Evaluations of BIPOP's small-regime instances.
    pub(crate) evals_small: u64,
    /// Evaluations of the last large-regime instance.
    pub(crate) last_large_evals: u64,
}

impl Ledger {
    /// The ledger of a run whose first instance has population size `popsize`.
    pub(crate) fn new(popsize: usize) -> Self {
        Ledger {
            small_regime: false,
            large_popsize: popsize,
            large_doublings: 0,
            evals_large: 0,
            evals_small: 0,
            last_large_evals: 0,
        }
    }

    /// Record the evaluations of the instance of `solver`, which has ended.
    pub(crate) fn record(&mut self, solver: &CmaEs) {
        if self.small_regime {
            self.evals_small += solver.evaluations();
        } else {
            self.evals_large += solver.evaluations();
            self.last_large_evals = solver.evaluations();
        }
    }

    /// The population size of the next large-regime instance: one more increase.
    pub(crate) fn increase(&mut self, cfg: &SolverConfig) -> usize {
        self.large_doublings += 1;
        self.large_popsize = ipop_popsize(cfg, self.large_doublings);
        self.large_popsize
    }
}
