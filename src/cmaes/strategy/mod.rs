//! Restart strategies: what runs after a CMA-ES instance ends. Each strategy is a file of its
//! own implementing [`RestartStrategy`] (`restart_strategy.rs`): a single run (`none.rs`), IPOP
//! (`ipop.rs`), BIPOP (`bipop.rs`; the three keep a ledger of population sizes, `ledger.rs`)
//! and explore-refine (the folder `explore_refine/`). This file is the registry: the
//! configuration's choice ([`Restarts`]) and the state of the chosen strategy
//! ([`StrategyState`]), with the `match`es over the strategies.

mod bipop;
mod explore_refine;
mod ipop;
mod ledger;
mod none;
pub(crate) mod restart_strategy;

use serde::{Deserialize, Serialize};

pub use explore_refine::{
    CoarseScan, Draws, ExploreRefine, Ladder, Schedule, CYCLE_GAIN, MAX_SCAN,
};
pub(crate) use explore_refine::{ExploreRefineRun, Refinement};
pub(crate) use ledger::Ledger;
pub(crate) use restart_strategy::RestartStrategy;

use bipop::Bipop;
use ipop::Ipop;
use none::NoRestarts;

use crate::cmaes::problem::CmaesError;
use crate::cmaes::solver::{SolverConfig, StopCriteria};

/// Restart strategy after a per-run termination criterion (TolFun, TolX, Stagnation, …).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Restarts {
    /// A single run.
    #[default]
    None,
    /// IPOP (Auger & Hansen, CEC 2005): restart from x0 with σ0 and the population size
    /// doubled each time, at most `max_restarts` times.
    Ipop {
        /// Maximal number of restarts.
        max_restarts: u32,
    },
    /// BIPOP (Hansen, GECCO 2009 workshop): alternate between the IPOP regime (doubling λ) and
    /// a small-population regime with λ_s = ⌊λ0 (λ_l/(2 λ0))^{U²}⌋, σ = σ0·10^{−2U},
    /// U ~ U(0, 1), where λ_l is the current large population; the regime that has used fewer
    /// evaluations runs next, and a small run may use at most half the evaluations of the last
    /// large run. At most `max_restarts` restarts in total.
    Bipop {
        /// Maximal number of restarts (both regimes).
        max_restarts: u32,
    },
    /// Explore, then refine ([`ExploreRefine`], in
    /// [`crate::cmaes::ExecutorConfig::explore_refine`]): CMA-ES instances from x0 until each
    /// has found a basin, then local instances from the best of them with some coordinates
    /// held fixed. Needs an evaluation budget; `max_restarts` does not apply.
    ExploreRefine,
}

/// The state of a run's restart strategy, one variant per strategy.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum StrategyState {
    /// [`Restarts::None`].
    None(NoRestarts),
    /// [`Restarts::Ipop`].
    Ipop(Ipop),
    /// [`Restarts::Bipop`].
    Bipop(Bipop),
    /// [`Restarts::ExploreRefine`].
    ExploreRefine(Box<ExploreRefineRun>),
}

impl StrategyState {
    /// The state of `restarts` at the start of a run whose first instance has population size
    /// `popsize`; `explore_refine` are explore-refine's parameters, checked against the first
    /// instance's configuration `solver` and the termination criteria `stop`.
    pub(crate) fn new(
        restarts: Restarts,
        explore_refine: Option<&ExploreRefine>,
        solver: &SolverConfig,
        stop: &StopCriteria,
        popsize: usize,
    ) -> Result<Self, CmaesError> {
        let ledger = Ledger::new(popsize);
        Ok(match restarts {
            Restarts::ExploreRefine => {
                let Some(er) = explore_refine else {
                    return Err(CmaesError::Config(
                        "explore-refine: its parameters are missing".into(),
                    ));
                };
                StrategyState::ExploreRefine(Box::new(ExploreRefineRun::new(er, solver, stop)?))
            }
            other => Self::restore(other, explore_refine, ledger, ExploreRefineRun::with_params)
                .map_err(CmaesError::Config)?,
        })
    }

    /// The state of `restarts` from the parts a checkpoint holds: the ledger of none, IPOP and
    /// BIPOP, and explore-refine's state, made by `run` from its parameters `explore_refine`.
    pub(crate) fn restore(
        restarts: Restarts,
        explore_refine: Option<&ExploreRefine>,
        ledger: Ledger,
        run: impl FnOnce(ExploreRefine) -> ExploreRefineRun,
    ) -> Result<Self, String> {
        Ok(match restarts {
            Restarts::None => StrategyState::None(NoRestarts { ledger }),
            Restarts::Ipop { max_restarts } => StrategyState::Ipop(Ipop {
                max_restarts,
                ledger,
            }),
            Restarts::Bipop { max_restarts } => StrategyState::Bipop(Bipop {
                max_restarts,
                ledger,
            }),
            Restarts::ExploreRefine => {
                let params = explore_refine
                    .ok_or("explore-refine without its parameters")?
                    .clone();
                StrategyState::ExploreRefine(Box::new(run(params)))
            }
        })
    }

    /// The strategy.
    pub(crate) fn get(&self) -> &dyn RestartStrategy {
        match self {
            StrategyState::None(s) => s,
            StrategyState::Ipop(s) => s,
            StrategyState::Bipop(s) => s,
            StrategyState::ExploreRefine(s) => s.as_ref(),
        }
    }

    /// The strategy, to change.
    pub(crate) fn get_mut(&mut self) -> &mut dyn RestartStrategy {
        match self {
            StrategyState::None(s) => s,
            StrategyState::Ipop(s) => s,
            StrategyState::Bipop(s) => s,
            StrategyState::ExploreRefine(s) => s.as_mut(),
        }
    }

    /// The population-size ledger, for the strategies that keep one.
    pub(crate) fn ledger(&self) -> Option<&Ledger> {
        match self {
            StrategyState::None(s) => Some(&s.ledger),
            StrategyState::Ipop(s) => Some(&s.ledger),
            StrategyState::Bipop(s) => Some(&s.ledger),
            StrategyState::ExploreRefine(_) => None,
        }
    }

    /// Explore-refine's state, if this is explore-refine.
    pub(crate) fn explore_refine(&self) -> Option<&ExploreRefineRun> {
        match self {
            StrategyState::ExploreRefine(s) => Some(s),
            _ => None,
        }
    }

    /// Explore-refine's state, to change, if this is explore-refine.
    pub(crate) fn explore_refine_mut(&mut self) -> Option<&mut ExploreRefineRun> {
        match self {
            StrategyState::ExploreRefine(s) => Some(s),
            _ => None,
        }
    }
}
