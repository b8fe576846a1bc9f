//! Stage 2: the co-design search (`fivebar optimize`).

pub mod space;
