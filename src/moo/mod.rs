//! Multi-objective optimisation written on nalgebra: Pareto tools ([`pareto`]), a fitness type
//! for infeasible candidates ([`Fitness`]), the MO-CMA-ES ([`MoCmaEs`]) and NSGA-II
//! ([`Nsga2`]) with the same ask/tell shape ([`MoSolver`]), an executor that drives either on a
//! problem until a termination, with observers, a checkpoint writer and a stop flag
//! ([`MoExecutor`], the analogue of pymoo's `minimize`; its observers have the CMA-ES executor's
//! shape, [`crate::observer`]), and test problems ([`testfns`]).
//!
//! Both solvers own their whole state, seeded RNG included, and serialise it (serde JSON) so a
//! run can checkpoint after every generation and resume bit for bit. A driver loop:
//!
//! ```
//! use fivebar::moo::{Fitness, MoCmaConfig, MoCmaEs, MoSolver, SearchSpace};
//! use rayon::prelude::*;
//!
//! let mut es = MoCmaEs::new(&MoCmaConfig::new(SearchSpace::unit(3), 7)).unwrap();
//! while es.evaluations() < 600 {
//!     let xs = es.ask();
//!     // Evaluate in parallel; `collect` keeps population order.
//!     let fits: Vec<Fitness> = xs
//!         .par_iter()
//!         .map(|x| Fitness::Feasible(vec![x[0], 1.0 - x[0] + x[1] + x[2]]))
//!         .collect();
//!     es.tell(&fits).unwrap();
//!     let checkpoint = serde_json::to_string(&es).unwrap(); // after every generation
//!     es = serde_json::from_str(&checkpoint).unwrap(); // a resumed run continues exactly
//! }
//! assert!(es.archive().len() > 10);
//! ```
//!
//! The same loop through the executor, with a termination and an observer:
//!
//! ```
//! use fivebar::moo::{Fitness, MoCmaConfig, MoCmaEs, MoExecutor, MoProblem, MoTermination};
//! use fivebar::search_space::SearchSpace;
//!
//! struct Line;
//! impl MoProblem for Line {
//!     type Info = ();
//!     fn evaluate(&self, x: &[f64], _generation: u64) -> (Fitness, ()) {
//!         (Fitness::Feasible(vec![x[0], 1.0 - x[0] + x[1] + x[2]]), ())
//!     }
//! }
//! let es = MoCmaEs::new(&MoCmaConfig::new(SearchSpace::unit(3), 7)).unwrap();
//! let mut generations = 0;
//! let mut ex = MoExecutor::new(es, &Line, MoTermination::evaluations(600))
//!     .observe_with(|_report| {
//!         generations += 1;
//!         Ok(())
//!     });
//! ex.run().unwrap();
//! drop(ex);
//! assert!(generations > 10);
//! ```
//!
//! Determinism: all random numbers are drawn in `ask` (and the NSGA-II mating inside it) from
//! the solver's `ChaCha8Rng`; `tell` is deterministic, with every tie broken by population index.
//! The result therefore depends only on the seed and the fitness values in population order, not
//! on how many threads evaluate the candidates.

#![forbid(unsafe_code)]

mod api;
mod error;
mod executor;
mod fitness;
mod mocma;
mod normal;
mod nsga2;
mod optimizer;
pub mod pareto;
#[cfg(test)]
mod study;
pub mod testfns;

pub use crate::observer::{CheckpointWriter, Observer};
pub use crate::search_space::SearchSpace;
pub use api::{MoProblem, MoSolver};
pub use error::{MooError, ObserverError};
pub use executor::{evaluate_all, run, MoExecutor, MoReport, MoStop, MoTermination};
pub use fitness::{constrained_dominates, constrained_levels, Fitness, NON_FINITE_VIOLATION};
pub use mocma::{DiscreteFloor, MoCmaConfig, MoCmaEs, DEFAULT_MU, DEFAULT_SIGMA0};
pub use nsga2::{Nsga2, Nsga2Config};
pub use optimizer::Optimizer;
pub use pareto::{Archive, ArchiveEntry};
