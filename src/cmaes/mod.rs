//! CMA-ES on nalgebra (work in progress).
