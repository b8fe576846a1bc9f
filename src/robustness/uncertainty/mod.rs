//! What an uncertainty is: one difference between the model and a built robot, with its width,
//! how it is sampled and how a sample changes the design and the model. Each uncertainty is a
//! file of `src/robustness/uncertainty/` implementing [`Uncertainty`]; the list in
//! `src/robustness/uncertainties.rs` ([`super::UNCERTAINTIES`]) names them
//! (docs/extending.md).

pub mod actuator;
pub mod contact;
pub mod electrical;
pub mod legs;
pub mod timing;

use crate::design::ResolvedDesign;
use crate::sim::built::ModelVariation;

/// One difference between the model and a built robot.
pub trait Uncertainty: Sync + std::fmt::Debug {
    /// Its key in the uncertainty file (`--perturb`) and in `summary.json` (`friction`).
    fn key(&self) -> &'static str;
    /// Its default width (half-width, probability, …, as the key's documentation says).
    fn default_width(&self) -> f64;
    /// The largest width accepted.
    fn max_width(&self) -> f64;
    /// The names of the scalar inputs it draws, one number each (the columns of
    /// `robustness.csv` and the rows of the sensitivity ranking).
    fn inputs(&self) -> &'static [&'static str];
    /// The inputs' values for `width` from one uniform draw in [−1, 1] per input (`u`, as many
    /// as [`Uncertainty::inputs`]). Every draw is made whatever the width, so that changing one
    /// uncertainty leaves the others' values in place.
    fn sample(&self, width: f64, u: &[f64]) -> Vec<f64>;
    /// Apply the sampled `values` (drawn with `width`) to the built robot's design and its
    /// model. The start height is clipped to the (changed) legs after every uncertainty has
    /// been applied.
    fn apply(
        &self,
        width: f64,
        values: &[f64],
        design: &mut ResolvedDesign,
        model: &mut ModelVariation,
    );
}

/// A factor 1 + a·x for a relative half-width a and a draw x ∈ [−1, 1].
pub(crate) fn relative(a: f64, x: f64) -> f64 {
    1.0 + a * x
}

/// Whether an event of probability p happens for a draw x ∈ [−1, 1].
pub(crate) fn happens(p: f64, x: f64) -> bool {
    (x + 1.0) / 2.0 < p
}
