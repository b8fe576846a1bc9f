//! The design representation shared by the three gearbox types, and the result of evaluating a
//! design (face widths, efficiency, mass, width).

use super::data::Bearing;
use super::GearboxType;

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
