//! The co-design problem every search shares: the search space of a case and its decoding into
//! a design ([`variables`]), the problem a solver evaluates ([`problem`]: a CMA-ES
//! [`crate::cmaes::Problem`] and a multi-objective [`crate::moo::MoProblem`]), what the CMA-ES
//! is told beyond the costs ([`search_hooks`]: the quarter-step confirmation, the actuator
//! labels of explore-refine's starts), what is recorded about each candidate ([`sample`]), the
//! objectives and hypervolume of the distance–energy trade-off ([`objectives`]), and the part
//! of a search's configuration they come from, with the design file that reproduces a result
//! ([`setup`]).

pub mod objectives;
pub mod problem;
pub mod sample;
pub mod search_hooks;
pub mod setup;
#[cfg(test)]
mod study;
pub mod variables;
