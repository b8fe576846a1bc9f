//! The design representation shared by the three gearbox types, and the result of evaluating a
//! design (face widths, efficiency, mass, width).

use super::data::{self, Bearing};
use super::GearboxType;
use crate::motors::MotorSpec;

/// One gearbox design: type, modules [mm], tooth counts, planet count and gear ratio.
///
/// Field meaning per type: SSPG uses `module_mm` (= `module_small_mm`), `ns`, `np`, `nr`;
/// CPG uses `module_mm` = m_B, `module_small_mm` = m_S, `ns`, `np` = NpBig, `np_small` = NpSmall,
/// `nr` (the fixed ring); WPG adds `nr` = NrBig (fixed) and `nr_small` = NrSmall (output).
/// Unused tooth counts are 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Design {
    /// Gearbox type.
    pub gearbox: GearboxType,
    /// Module of the sun/large stage [mm] (SSPG: the module).
    pub module_mm: f64,
    /// Module of the small stage [mm] (SSPG: equal to `module_mm`).
    pub module_small_mm: f64,
    /// Sun teeth.
    pub ns: u32,
    /// Planet teeth (SSPG) or large-planet teeth (CPG, WPG).
    pub np: u32,
    /// Small-planet teeth (CPG, WPG); 0 for SSPG.
    pub np_small: u32,
    /// Ring teeth (SSPG, CPG) or large fixed ring teeth (WPG).
    pub nr: u32,
    /// Small output ring teeth (WPG); 0 otherwise.
    pub nr_small: u32,
    /// Number of planets.
    pub num_planets: u32,
    /// Gear ratio (input speed / output speed).
    pub gear_ratio: f64,
}

/// Face widths [mm] of a design; fields a type does not have are `None`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaceWidths {
    /// Sun face width [mm].
    pub sun_mm: f64,
    /// Planet (SSPG) or large-planet face width [mm].
    pub planet_mm: f64,
    /// Small-planet face width [mm] (CPG, WPG).
    pub planet_small_mm: Option<f64>,
    /// Ring (SSPG, CPG) or large-ring (WPG) face width [mm].
    pub ring_mm: f64,
    /// Small-ring face width [mm] (WPG).
    pub ring_small_mm: Option<f64>,
}

/// The evaluation of a design: everything a per-type result row reports.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// Face widths after the planet-bearing rule [mm].
    pub face_widths: FaceWidths,
    /// Gearbox efficiency η [-], unrounded.
    pub efficiency: f64,
    /// Actuator mass M (motor included) [kg], unrounded.
    pub mass_kg: f64,
    /// The main output bearing.
    pub bearing: Bearing,
    /// Actuator axial width [mm].
    pub width_mm: f64,
}

/// Printed-part volumes [mm³] of an SSPG or CPG actuator (§5.6, §6.6); the two types share the
/// part list, only the shapes differ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Volumes {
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

/// Actuator mass [kg] of an SSPG or CPG from its part volumes (§5.6, §6.6), summed in the
/// reference's order: motor + printed parts + sun bearing + 2 bearings per planet + main bearing.
pub fn planetary_mass(d: &Design, spec: &MotorSpec, v: &Volumes, b: &Bearing) -> f64 {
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
