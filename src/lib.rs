//! fivebar: co-design of a five-bar jumping monoped (actuators, legs, jump controller).
//!
//! Data flows one way through the modules, in layers; a module names only modules of the layers
//! before it (and shared helpers of its own layer). `tests/layout.rs` checks that no file of
//! `src/` imports a file that imports it.
//!
//! 1. Shared helpers: [`error`] (typed errors, exit codes), [`fsutil`] (atomic writes, output
//!    checks), [`parallel`] (thread pools), [`plot`] (figures from result data), and inside the
//!    crate `stats` and `config_keys` (the documentation of configuration keys).
//! 2. Stage 1: [`motors`] and [`actuators`] (the gearbox types, their registry and brute force,
//!    the gear-ratio → actuator table), and inside the crate `linkmass` (the links' mass table).
//! 3. [`controller`] (the controller registry) and [`design`] (design files, CSV rows,
//!    validation, the Stage-1 lookup).
//! 4. [`mujoco`], the only code that touches the C library, and inside the crate `mjcf`, the
//!    typed MJCF writer and the five-bar model of a resolved design (compiled through [`mujoco`];
//!    users write a design's model files with [`sim::built::write_model_files`]).
//! 5. [`sim`]: model, episode, audit (a registry of checks) and cost; the one per-candidate
//!    path design → evaluation. [`batch`] and [`throughput`]: many evaluations, and their speed.
//! 6. The solvers, independent of the robot: [`search_space`] (the one search-space type),
//!    [`observer`] (the one shape of their executors' observers and checkpoints), [`cmaes`]
//!    (single objective) and [`moo`] (MO-CMA-ES, NSGA-II, hypervolume).
//! 7. [`run`]: the run layer every search shares (directory, lock, configuration, checkpoint,
//!    logs, progress, Ctrl-C). [`robustness`]: the model-to-robot uncertainties (a registry)
//!    and the Monte Carlo study.
//! 8. [`codesign`]: the co-design problem every search solves (space, decoding, scoring, the
//!    robust objective), for both the single- and the multi-objective solvers.
//! 9. The searches on the run layer: [`optimize`] (CMA-ES, Stage 2 as published and beyond) and
//!    [`front`] (the distance–energy front).
//! 10. [`sweep`] (studies of many runs, each a subprocess in its own run directory, on a local
//!     pool or as a Slurm job array) and [`report`] (runs, fronts and sweeps compared).
//!
//! The command line is the binary's, not the library's (`src/main.rs`, `src/cli.rs`,
//! `src/commands/`): it parses flags into the typed configurations of these modules, and renders
//! their errors, which name configuration keys, with its flags.

//!
//! # Example
//!
//! Evaluate the published nominal design as `fivebar evaluate` does, then run a short
//! co-design search of Case B (the actuators) into a run directory, as `fivebar optimize`
//! does. The Stage-1 table is built once (a fraction of a second) and cached in `cache`.
//!
//! ```
//! use std::path::Path;
//! use std::sync::{atomic::AtomicBool, Arc};
//!
//! use fivebar::actuators::{ActuatorTable, Selection, Variant};
//! use fivebar::codesign::variables::Case;
//! use fivebar::optimize::{checkpoint::Optimize, config::OptimizeConfig, config::RestartChoice};
//! use fivebar::run::{Claimed, Reproduce, RunOptions, Start};
//! use fivebar::sim::{audit::Physics, cost::CostWeights, Scoring};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! fivebar::mujoco::init()?;
//! let work = std::env::temp_dir().join(format!("fivebar-example-{}", std::process::id()));
//! let (table, _) = ActuatorTable::load_or_build(
//!     &work.join("cache"),
//!     Selection::Reference,
//!     Variant::Reference,
//! )?;
//!
//! // One design: the published nominal (U10 motors at 6:1), strict physics, λ1 = 0.55.
//! let nominal = fivebar::design::load(Path::new("models/designs/nominal.toml"), &table)?;
//! let scoring = Scoring::new(CostWeights::new(0.55)?, Physics::Strict);
//! let e = fivebar::sim::evaluate("nominal", &nominal, &scoring, None);
//! assert!(e.feasible, "{}", e.reason);
//! println!("{:+.3} m on {:.1} J", e.jump.distance_m, e.jump.energy_j);
//!
//! // A small search: one CMA-ES instance of 8 for 3 generations.
//! let config = OptimizeConfig {
//!     restarts: RestartChoice::None,
//!     popsize: 8,
//!     max_generations: 3,
//!     max_evaluations: 0,
//!     front_share: 0.0,
//!     ..OptimizeConfig::defaults(Case::B)
//! };
//! config.validate()?;
//! let run = Claimed::<Optimize>::claim(Start::New {
//!     config,
//!     out: Some(work.join("run")),
//! })?;
//! let outcome = run.run(&RunOptions {
//!     threads: Some(2),
//!     quiet: true,
//!     stop: Arc::new(AtomicBool::new(false)),
//!     table: Arc::new(table),
//!     reproduce: Reproduce::default(),
//! })?;
//! assert_eq!(outcome.evaluations, 24);
//! assert!(outcome.dir.join("summary.md").is_file());
//! if let Some(best) = &outcome.best {
//!     println!("best of case B: {:+.3} m", best.sample.eval.jump.distance_m);
//! }
//! std::fs::remove_dir_all(&work)?;
//! # Ok(())
//! # }
//! ```

#![deny(unsafe_code)]

// The public API is what a user of the library needs: designs, their evaluation and audit, the
// Stage-1 table, the searches and their run directories, sweeps, reports, and the generic
// solvers (`cmaes`, `moo`, `search_space`, `observer`). The modules below that serve only these are the
// crate's own: `config_keys`, `linkmass`, `markdown`, `mjcf`, `stats`.

pub mod actuators;
pub mod batch;
pub mod cmaes;
pub mod codesign;
pub(crate) mod config_keys;
pub mod controller;
pub mod design;
pub mod error;
pub mod front;
pub mod fsutil;
pub(crate) mod linkmass;
pub(crate) mod markdown;
pub(crate) mod mjcf;
pub mod moo;
pub mod motors;
#[allow(unsafe_code)]
pub mod mujoco;
pub mod observer;
pub mod optimize;
pub mod parallel;
pub mod plot;
pub mod report;
pub mod robustness;
pub mod run;
pub mod search_space;
pub mod sim;
pub(crate) mod stats;
pub mod sweep;
#[cfg(test)]
mod test_support;
pub mod throughput;
