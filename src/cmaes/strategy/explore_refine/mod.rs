//! Explore, then refine ([`crate::cmaes::Restarts::ExploreRefine`]): CMA-ES instances from x0
//! until each has found a basin, then the refinement of the best of them, in cycles of scans of
//! discrete coordinates and local CMA-ES instances with some coordinates held fixed.
//!
//! Its parameters are in `settings.rs` and its state machine in `state_machine.rs` (the state
//! between instances, the step after each, the exploration); the other files follow a start
//! through its refinement: the starts and their queue (`starts.rs`), the halving schedule
//! (`schedule.rs`), a refinement's cycles and local instances (`refine.rs`), the scans that
//! open each cycle (`scans.rs`, on the grids of `grid.rs`), the ladder after them (`ladder.rs`)
//! and the draws before the first ladder (`draws.rs`). Each file adds its steps to
//! [`ExploreRefineRun`]; none imports another but the parameters, the grids and the state.

mod draws;
#[cfg(test)]
mod fixtures;
mod grid;
mod ladder;
mod refine;
mod scans;
mod schedule;
mod settings;
mod starts;
mod state_machine;

pub use refine::CYCLE_GAIN;
pub use settings::{CoarseScan, Draws, ExploreRefine, Ladder, Schedule, MAX_SCAN};
pub(crate) use state_machine::{ExploreRefineRun, Refinement};
