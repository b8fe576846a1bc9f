//! The mass model SSPG and CPG share: their printed-part list and the actuator mass summed from
//! it (§5.6, §6.6).

use super::data::{self, Bearing};
use super::gearbox::Design;
use crate::motors::MotorSpec;

/// Printed-part volumes \[mm³\] of an SSPG or CPG actuator (§5.6, §6.6); the two types share the
/// part list, only the shapes differ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Volumes {
    /// Motor case.
    pub case: f64,
    /// Gearbox casing: ring, bearing holder, case-mount ring, large fillet (CPG: may be negative).
    pub casing: [f64; 4],
    /// Carrier.
    pub carrier: f64,
    /// Sun with coupler.
    pub sun: f64,
    /// One planet (CPG: one planet cluster).
    pub planet: f64,
    /// Secondary carrier.
    pub secondary: f64,
    /// Bearing retainer.
    pub retainer: f64,
}

/// Sun-shaft bearing mass of SSPG and CPG [kg].
const SUN_BEARING_KG: f64 = 0.004;

/// Actuator mass \[kg\] of an SSPG or CPG from its part volumes (§5.6, §6.6), summed in the
/// reference's order: motor + printed parts + sun bearing + 2 bearings per planet + main bearing.
pub(crate) fn planetary_mass(d: &Design, spec: &MotorSpec, v: &Volumes, b: &Bearing) -> f64 {
    let n = d.num_planets as f64;
    let [v_ring, v_bhs, v_cms, v_fil] = v.casing;
    let vol = v.case
        + v_ring
        + v_bhs
        + v_cms
        + v_fil
        + v.carrier
        + v.sun
        + n * v.planet
        + v.secondary
        + v.retainer;
    spec.mass
        + data::part_mass(vol)
        + SUN_BEARING_KG
        + data::PLANET_BEARING_KG * 2.0 * n
        + b.mass_kg
}
