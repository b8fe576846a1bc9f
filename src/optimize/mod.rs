//! Stage 2: the co-design search (`fivebar optimize`), a CMA-ES on the co-design problem
//! ([`crate::codesign`]) and the run layer ([`crate::run`]): the run's configuration
//! ([`config`]), what it keeps between generations and how the run layer checks it
//! ([`checkpoint`]), the run loop ([`run`]), how it ended ([`outcome`]), the final outputs
//! ([`outputs`]) and the comparison of runs ([`report`]).

pub mod checkpoint;
pub mod config;
pub mod front_phase;
pub mod outcome;
pub mod outputs;
mod record;
pub mod report;
pub mod run;
