//! Stage 2: the co-design search (`fivebar optimize`): search space and cases, the problem
//! CMA-ES minimises, the run loop with checkpoints and resume, and the outputs.

pub mod outputs;
pub mod problem;
pub mod run;
pub mod space;
