//! Safe wrapper around Debian's MuJoCo 2.2.2 C library.
//!
//! This module (`model.rs` for models, `simulation.rs` for their simulation state) is the only
//! place in the crate that touches the C library. Every `unsafe` block lives here and carries a
//! `// SAFETY:` line.
//!
//! * [`Model`] is immutable after loading, `Send + Sync`, and is shared with `Arc`.
//! * [`Data`] is `Send` only and steps with `&mut self`.
//! * MuJoCo errors (which by default print, wait on stdin and `exit(1)`) are caught by the C shim
//!   (`vendor-headers/shim.c`) with setjmp/longjmp and come back as [`Error`] values. Warnings
//!   are captured the same way, so no `MUJOCO_LOG.TXT` is ever written.
//! * A simulation that goes bad (NaN/Inf, which MuJoCo silently resets) is reported as
//!   [`Error::Diverged`] after each step by reading the `warning[]` counters, with MuJoCo's own
//!   warning text. A [`Data`] whose call returned an error is poisoned: every further call
//!   returns [`Error::Poisoned`] until [`Data::reset`].

mod model;
mod simulation;
mod sys;

pub use model::{
    init, version, Error, Model, ModelPatch, ObjType, Result, SolverOverrides, REQUIRED_VERSION,
};
pub use simulation::{Contact, Data};
