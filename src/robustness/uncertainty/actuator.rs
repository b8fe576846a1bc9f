//! The actuators as built: their masses, gearbox efficiencies and motor torque constants.

use super::{relative, Uncertainty};
use crate::design::ResolvedDesign;
use crate::sim::built::ModelVariation;

/// Actuator masses: × U[1 − a, 1 + a] per side (default a = 0.05): motor data sheets and the
/// gearbox model, ±5 %.
#[derive(Debug)]
pub(crate) struct Mass;

impl Uncertainty for Mass {
    fn key(&self) -> &'static str {
        "actuator_mass"
    }
    fn default_width(&self) -> f64 {
        0.05
    }
    fn max_width(&self) -> f64 {
        0.99
    }
    fn inputs(&self) -> &'static [&'static str] {
        &["actuator_mass_scale_l", "actuator_mass_scale_r"]
    }
    fn sample(&self, width: f64, u: &[f64]) -> Vec<f64> {
        vec![relative(width, u[0]), relative(width, u[1])]
    }
    fn apply(&self, _w: f64, v: &[f64], d: &mut ResolvedDesign, _m: &mut ModelVariation) {
        d.left.mass_kg *= v[0];
        d.right.mass_kg *= v[1];
    }
}

/// Gearbox efficiency: + U[−a, a] per side, absolute, at most 1 (default 0.02): the Stage-1
/// efficiency model against a measured gearbox, ±2 points.
#[derive(Debug)]
pub(crate) struct Efficiency;

impl Uncertainty for Efficiency {
    fn key(&self) -> &'static str {
        "efficiency"
    }
    fn default_width(&self) -> f64 {
        0.02
    }
    fn max_width(&self) -> f64 {
        0.5
    }
    fn inputs(&self) -> &'static [&'static str] {
        &["efficiency_change_l", "efficiency_change_r"]
    }
    fn sample(&self, width: f64, u: &[f64]) -> Vec<f64> {
        vec![width * u[0], width * u[1]]
    }
    fn apply(&self, _w: f64, v: &[f64], d: &mut ResolvedDesign, _m: &mut ModelVariation) {
        d.left.efficiency = (d.left.efficiency + v[0]).min(1.0);
        d.right.efficiency = (d.right.efficiency + v[1]).min(1.0);
    }
}

/// Motor torque constant: × U[1 − a, 1 + a] per side (default a = 0.1): data-sheet Kt
/// tolerances of hobby motors are ±10 %; the torque limit scales with it, and so does the
/// back-EMF constant (Ke = Kt), which moves the voltage envelope.
#[derive(Debug)]
pub(crate) struct TorqueConstant;

impl Uncertainty for TorqueConstant {
    fn key(&self) -> &'static str {
        "torque_constant"
    }
    fn default_width(&self) -> f64 {
        0.10
    }
    fn max_width(&self) -> f64 {
        0.99
    }
    fn inputs(&self) -> &'static [&'static str] {
        &["torque_constant_scale_l", "torque_constant_scale_r"]
    }
    fn sample(&self, width: f64, u: &[f64]) -> Vec<f64> {
        vec![relative(width, u[0]), relative(width, u[1])]
    }
    fn apply(&self, _w: f64, v: &[f64], d: &mut ResolvedDesign, _m: &mut ModelVariation) {
        d.left.torque_limit_nm *= v[0];
        d.right.torque_limit_nm *= v[1];
        d.left.kt_nm_per_a *= v[0];
        d.right.kt_nm_per_a *= v[1];
    }
}

/// Reflected inertia of rotor and gears: × 2^U[−1, 1] per side (default: a factor of 2 either
/// way): no data sheet gives the rotors' inertia, and the estimate's calibration on measured
/// rotors of the same class spreads over about a factor of two (docs/motors.md); the printed
/// gears' infill is not known either. The width is the largest factor.
#[derive(Debug)]
pub(crate) struct RotorInertia;

impl Uncertainty for RotorInertia {
    fn key(&self) -> &'static str {
        "rotor_inertia"
    }
    fn default_width(&self) -> f64 {
        2.0
    }
    fn max_width(&self) -> f64 {
        10.0
    }
    fn inputs(&self) -> &'static [&'static str] {
        &["rotor_inertia_scale_l", "rotor_inertia_scale_r"]
    }
    fn sample(&self, width: f64, u: &[f64]) -> Vec<f64> {
        // A width below 1 is read as its inverse's (the same range); 0 and 1 change nothing.
        let f = if width > 0.0 {
            width.max(1.0 / width)
        } else {
            1.0
        };
        vec![f.powf(u[0]), f.powf(u[1])]
    }
    fn apply(&self, _w: f64, v: &[f64], d: &mut ResolvedDesign, _m: &mut ModelVariation) {
        d.left.reflected_inertia_kgm2 *= v[0];
        d.right.reflected_inertia_kgm2 *= v[1];
    }
}
