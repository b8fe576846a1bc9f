//! No restart: a single CMA-ES instance from x0, which ends the run when it ends.

use super::ledger::Ledger;
use super::restart_strategy::{Context, Ended, RestartStrategy};
use crate::cmaes::instances::{Instance, Next};
use crate::cmaes::problem::CmaesError;

/// A single run ([`crate::cmaes::Restarts::None`]).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct NoRestarts {
    /// The ledger of population-size restarts, with the one instance recorded (a checkpoint
    /// holds it as IPOP's and BIPOP's do).
    pub(crate) ledger: Ledger,
}

impl RestartStrategy for NoRestarts {
    fn record(&mut self, ended: &Instance) {
        self.ledger.record(&ended.solver);
    }

    fn next(&mut self, _: &mut Context<'_>, _: Ended<'_>) -> Result<Option<Next>, CmaesError> {
        Ok(None)
    }
}
