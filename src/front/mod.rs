//! `fivebar front`: the distance–energy trade-off of the co-design, searched as a whole.
//!
//! A multi-objective search ([`crate::moo`], MO-CMA-ES by default) minimises (−|X|, E) over the
//! space of a case; every candidate is the same evaluation as in `fivebar optimize` (design →
//! Stage-1 lookup → model → one episode → physics audit), the co-design problem of
//! [`crate::codesign`]. The result is the set of designs no other evaluated design beats in both
//! distance and energy, each re-simulated at a quarter of the time step before it is reported.
//!
//! Infeasible candidates are ranked by a violation, smaller is closer to a physical jump
//! ([`crate::codesign::objectives::violation`]), so the constrained domination of the solvers
//! leads the search back.

pub mod checkpoint;
pub mod config;
pub mod outcome;
pub mod outputs;
pub mod report;
pub mod run;
