//! Time: a late control loop and the model's own integration error.

use super::{happens, Uncertainty};
use crate::design::ResolvedDesign;
use crate::sim::built::ModelVariation;

/// Control delay: one 1 ms period with probability p (default 0.5). A real control loop reads,
/// computes and writes over a bus: one period late is common.
#[derive(Debug)]
pub(crate) struct ControlDelay;

impl Uncertainty for ControlDelay {
    fn key(&self) -> &'static str {
        "control_delay"
    }
    fn default_width(&self) -> f64 {
        0.5
    }
    fn max_width(&self) -> f64 {
        1.0
    }
    fn inputs(&self) -> &'static [&'static str] {
        &["control_delay"]
    }
    fn sample(&self, width: f64, u: &[f64]) -> Vec<f64> {
        vec![f64::from(u8::from(happens(width, u[0])))]
    }
    fn apply(&self, _w: f64, v: &[f64], _d: &mut ResolvedDesign, m: &mut ModelVariation) {
        m.control_delay = usize::from(v[0] > 0.5);
    }
}

/// Time step: 0.5 ms (the control held over two steps) with probability p (default 0.5): the
/// model's own integration error, measured the same way as the other differences.
#[derive(Debug)]
pub(crate) struct FineTimestep;

impl Uncertainty for FineTimestep {
    fn key(&self) -> &'static str {
        "fine_timestep"
    }
    fn default_width(&self) -> f64 {
        0.5
    }
    fn max_width(&self) -> f64 {
        1.0
    }
    fn inputs(&self) -> &'static [&'static str] {
        &["fine_timestep"]
    }
    fn sample(&self, width: f64, u: &[f64]) -> Vec<f64> {
        vec![f64::from(u8::from(happens(width, u[0])))]
    }
    fn apply(&self, _w: f64, v: &[f64], _d: &mut ResolvedDesign, m: &mut ModelVariation) {
        m.substeps = if v[0] > 0.5 { 2 } else { 1 };
    }
}
