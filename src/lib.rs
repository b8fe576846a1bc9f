//! fivebar: co-design of a five-bar jumping monoped (actuators, legs, jump controller).
//!
//! Data flows one way through the modules; each names only those before it:
//!
//! 1. [`motors`], [`linkmass`] and [`actuators`] (Stage 1: the gear-ratio → actuator table);
//! 2. [`design`]: design files, CSV rows, validation, the start pose, the Stage-1 lookup;
//! 3. [`mjcf`]: the typed MJCF writer and the five-bar model of a resolved design;
//! 4. [`mujoco`]: the only code that touches the C library;
//! 5. [`sim`]: model ids, controllers, the episode, the cost, trajectories, and the one
//!    per-candidate path design → evaluation;
//! 6. [`batch`] and [`bench`]: many evaluations, and their speed;
//! 7. [`cmaes`] (independent of the robot) and [`optimize`]: Stage 2, the co-design search, its
//!    run directory, outputs and reports;
//! 8. [`plot`] draws figures from result data; [`parallel`], [`fsutil`], [`stats`] and [`error`]
//!    serve every stage;
//! 9. [`sweep`]: studies of many runs, each a subprocess of the binary in its own run directory,
//!    on a local pool or as a Slurm job array, their status and their aggregated report.
//!
//! The command line ([`cli`], [`commands`]) sits on top and nothing below names it.

#![deny(unsafe_code)]

pub mod actuators;
pub mod batch;
pub mod bench;
pub mod cli;
pub mod cmaes;
pub mod codesign;
pub mod commands;
pub mod controller;
pub mod design;
pub mod error;
pub mod front;
pub mod fsutil;
pub mod keys;
pub mod linkmass;
pub mod mjcf;
pub mod moo;
pub mod motors;
#[allow(unsafe_code)]
pub mod mujoco;
pub mod optimize;
pub mod parallel;
pub mod plot;
pub mod robustness;
pub mod run;
pub mod search_space;
pub mod sim;
pub mod stats;
pub mod sweep;
#[cfg(test)]
mod test_support;
