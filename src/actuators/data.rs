//! Stage-1 constants: the gear-mesh, material and cost data of `models/gearbox.toml` (embedded at
//! compile time) and the fixed 3D-printing design constants of stage1-actuators.md §3.8, shared
//! by every gearbox type (a type's own constants, such as its ratio penalty K_g, are in its
//! file).

use std::sync::OnceLock;

use serde::Deserialize;

/// The embedded `models/gearbox.toml` (also part of the cache fingerprint).
pub(crate) const GEARBOX_TOML: &str = include_str!("../../models/gearbox.toml");

/// One main output bearing: bore, outer diameter and width \[mm\], mass \[kg\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bearing {
    /// Bore (inner diameter) \[mm\].
    pub id_mm: f64,
    /// Outer diameter \[mm\].
    pub od_mm: f64,
    /// Width \[mm\].
    pub width_mm: f64,
    /// Mass \[kg\].
    pub mass_kg: f64,
}

/// The data of `models/gearbox.toml`.
#[derive(Debug, Clone)]
pub(crate) struct GearboxData {
    /// Pressure angle α \[deg\].
    pub pressure_angle_deg: f64,
    /// Friction coefficient μ [-].
    pub friction: f64,
    /// MIT factor of safety [-].
    pub fos: f64,
    /// Service factor on the motor torque [-].
    pub service_factor: f64,
    /// Gear and structure density [kg/m³].
    pub density: f64,
    /// Allowable bending stress \[Pa\].
    pub allowable_stress: f64,
    /// Cost weight of the actuator mass [1/kg].
    pub k_mass: f64,
    /// Cost weight of the efficiency (negative) [-].
    pub k_eff: f64,
    /// Main bearing table, in selection order.
    pub bearings: Vec<Bearing>,
}

#[derive(Deserialize)]
struct File {
    mesh: MeshSection,
    mit: MitSection,
    material: MaterialSection,
    cost: CostSection,
    bearings: BearingSection,
}
#[derive(Deserialize)]
struct MeshSection {
    pressure_angle_deg: f64,
    friction: f64,
}
#[derive(Deserialize)]
struct MitSection {
    fos: f64,
    service_factor: f64,
}
#[derive(Deserialize)]
struct MaterialSection {
    density: f64,
    allowable_stress: f64,
}
#[derive(Deserialize)]
struct CostSection {
    k_mass: f64,
    k_eff: f64,
}
#[derive(Deserialize)]
struct BearingSection {
    rows: Vec<[f64; 4]>,
}

/// The embedded gearbox data (parsed once; the unit tests check that it parses).
pub(crate) fn data() -> &'static GearboxData {
    static DATA: OnceLock<GearboxData> = OnceLock::new();
    DATA.get_or_init(|| {
        let f: File = toml::from_str(GEARBOX_TOML)
            .expect("models/gearbox.toml is embedded and checked by tests");
        GearboxData {
            pressure_angle_deg: f.mesh.pressure_angle_deg,
            friction: f.mesh.friction,
            fos: f.mit.fos,
            service_factor: f.mit.service_factor,
            density: f.material.density,
            allowable_stress: f.material.allowable_stress,
            k_mass: f.cost.k_mass,
            k_eff: f.cost.k_eff,
            bearings: f
                .bearings
                .rows
                .iter()
                .map(|r| Bearing {
                    id_mm: r[0],
                    od_mm: r[1],
                    width_mm: r[2],
                    mass_kg: r[3],
                })
                .collect(),
        }
    })
}

/// The first bearing of the table (top to bottom) with bore ≥ `id_required_mm` (§3.7). `None`
/// above the largest bore (160 mm), which the enumerated design space never reaches.
pub(crate) fn pick_bearing(id_required_mm: f64) -> Option<Bearing> {
    data()
        .bearings
        .iter()
        .copied()
        .find(|b| b.id_mm >= id_required_mm)
}

/// Mass \[kg\] of a printed part of volume `v_mm3` \[mm³\] (ρ·V·1e-9).
pub(crate) fn part_mass(v_mm3: f64) -> f64 {
    data().density * v_mm3 * 1e-9
}

// Fixed design constants of §3.8 [mm unless noted], shared by the three types.

/// Ring radial thickness; also the radial width subtracted (twice) from the SSPG/WPG diameter bound.
pub(crate) const RING_RADIAL_MM: f64 = 5.0;
/// Clearance used throughout the printed structure.
pub(crate) const CLEARANCE_MM: f64 = 1.5;
/// Planet bearing width (two per planet).
pub(crate) const PLANET_BEARING_WIDTH_MM: f64 = 3.5;
/// Mass of one planet bearing \[kg\] (two per planet).
pub(crate) const PLANET_BEARING_KG: f64 = 0.001;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_data_parses() {
        let d = data();
        assert_eq!(d.bearings.len(), 30);
        assert!((d.allowable_stress - 70.0e6).abs() < 1e-6);
    }

    #[test]
    fn bearing_pick_is_first_row_with_large_enough_bore() {
        // ID_required in (25, 28] picks the 0.096 kg 28-mm bearing (§3.7: not monotone in mass).
        let b = pick_bearing(25.5).unwrap();
        assert_eq!((b.id_mm, b.mass_kg), (28.0, 0.096));
        let b = pick_bearing(30.0).unwrap();
        assert_eq!(
            (b.id_mm, b.od_mm, b.width_mm, b.mass_kg),
            (30.0, 42.0, 7.0, 0.024)
        );
        let b = pick_bearing(20.0).unwrap();
        assert_eq!((b.od_mm, b.width_mm, b.mass_kg), (32.0, 7.0, 0.017));
        assert!(pick_bearing(160.5).is_none());
    }
}
