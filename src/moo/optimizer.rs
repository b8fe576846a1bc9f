//! Either solver, as one serialisable value, for a command that lets the user choose.

use nalgebra::DVector;
use serde::{Deserialize, Serialize};

use super::api::MoSolver;
use super::error::MooError;
use super::fitness::Fitness;
use super::mocma::MoCmaEs;
use super::nsga2::Nsga2;
use super::pareto::Archive;

/// Either solver, as one serialisable value (for a command that lets the user choose).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub enum Optimizer {
    /// The MO-CMA-ES.
    MoCmaEs(MoCmaEs),
    /// NSGA-II.
    Nsga2(Nsga2),
}

impl MoSolver for Optimizer {
    fn ask(&mut self) -> Vec<DVector<f64>> {
        match self {
            Optimizer::MoCmaEs(s) => s.ask(),
            Optimizer::Nsga2(s) => s.ask(),
        }
    }
    fn tell(&mut self, fitness: &[Fitness]) -> Result<(), MooError> {
        match self {
            Optimizer::MoCmaEs(s) => s.tell(fitness),
            Optimizer::Nsga2(s) => s.tell(fitness),
        }
    }
    fn archive(&self) -> &Archive {
        match self {
            Optimizer::MoCmaEs(s) => s.archive(),
            Optimizer::Nsga2(s) => s.archive(),
        }
    }
    fn evaluations(&self) -> u64 {
        match self {
            Optimizer::MoCmaEs(s) => s.evaluations(),
            Optimizer::Nsga2(s) => s.evaluations(),
        }
    }
    fn generation(&self) -> u64 {
        match self {
            Optimizer::MoCmaEs(s) => s.generation(),
            Optimizer::Nsga2(s) => s.generation(),
        }
    }
    fn batch_size(&self) -> usize {
        match self {
            Optimizer::MoCmaEs(s) => s.batch_size(),
            Optimizer::Nsga2(s) => s.batch_size(),
        }
    }
}
