//! Ground contact: the sliding friction and the softness of the contact.

use super::{relative, Uncertainty};
use crate::design::ResolvedDesign;
use crate::sim::built::ModelVariation;

/// The contact time constant MuJoCo uses when a model gives none \[s\].
pub const MUJOCO_CONTACT_TIMECONST: f64 = 0.02;

/// Ground friction: sliding μ × U[1 − a, 1 + a] (default a = 0.3). Floors and feet vary; the
/// model's μ = 2.0 is a modelling choice, ±30 % covers rubber on concrete to wood.
#[derive(Debug)]
pub(crate) struct Friction;

impl Uncertainty for Friction {
    fn key(&self) -> &'static str {
        "friction"
    }
    fn default_width(&self) -> f64 {
        0.3
    }
    fn max_width(&self) -> f64 {
        0.99
    }
    fn inputs(&self) -> &'static [&'static str] {
        &["friction_scale"]
    }
    fn sample(&self, width: f64, u: &[f64]) -> Vec<f64> {
        vec![relative(width, u[0])]
    }
    fn apply(&self, _w: f64, v: &[f64], _d: &mut ResolvedDesign, m: &mut ModelVariation) {
        m.friction_scale = v[0];
    }
}

/// Contact softness: MuJoCo's soft-contact time constant 0.02 s × exp U[−ln(1 + a), ln(1 + a)]
/// (default a = 1: a factor of two). It stands for foot and floor compliance, known to a factor
/// of two at best. With a = 0 the model keeps MuJoCo's default (no `solref` is written).
#[derive(Debug)]
pub(crate) struct Softness;

impl Uncertainty for Softness {
    fn key(&self) -> &'static str {
        "contact_softness"
    }
    fn default_width(&self) -> f64 {
        1.0
    }
    fn max_width(&self) -> f64 {
        10.0
    }
    fn inputs(&self) -> &'static [&'static str] {
        &["contact_timeconst_s"]
    }
    fn sample(&self, width: f64, u: &[f64]) -> Vec<f64> {
        vec![if width > 0.0 {
            MUJOCO_CONTACT_TIMECONST * ((1.0 + width).ln() * u[0]).exp()
        } else {
            MUJOCO_CONTACT_TIMECONST
        }]
    }
    fn apply(&self, width: f64, v: &[f64], _d: &mut ResolvedDesign, m: &mut ModelVariation) {
        m.contact_timeconst = (width > 0.0).then_some(v[0]);
    }
}
