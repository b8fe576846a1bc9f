//! The inertia a gearbox adds to the joint it drives: its moving parts reflected to the output.
//!
//! A part turning at ω_part = r·ω_out stores ½·I·r²·ω_out², so the output sees I·r². A planet
//! both spins about its own axis and orbits with the carrier: it adds I_spin·r_spin² +
//! m·a²·r_orbit² (a the orbit radius). Each gearbox type lists its moving parts
//! ([`super::Gearbox::moving_parts`]) from the same teeth, modules, face widths and part
//! dimensions its mass model uses (stage1-actuators.md §5.6, §6.6, §7.7), in PLA of the
//! model's density; the fixed parts (ring, casing, motor case) add nothing. The motor's rotor is
//! not a gearbox part: the table adds J_rotor·g² ([`super::TableRow`]). docs/motors.md gives the
//! speed ratios of each type and what is left out (the bought-in bearings).

use std::f64::consts::PI;

use super::data::part_mass;
use crate::motors::MotorSpec;

/// A coaxial solid cylinder or tube of a printed part, in the millimetres of the mass model;
/// `share` is the part of a full turn it fills (½: a half tube).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Tube {
    /// Outer radius \[mm\].
    pub outer_mm: f64,
    /// Inner radius \[mm\] (0: solid).
    pub inner_mm: f64,
    /// Axial height \[mm\].
    pub height_mm: f64,
    /// Share of a full turn [-].
    pub share: f64,
}

impl Tube {
    /// A solid cylinder of radius `r` and height `h` \[mm\].
    pub(crate) fn solid(r: f64, h: f64) -> Tube {
        Tube::hollow(r, 0.0, h)
    }

    /// A tube between radii `outer` and `inner`, height `h` \[mm\].
    pub(crate) fn hollow(outer: f64, inner: f64, h: f64) -> Tube {
        Tube {
            outer_mm: outer,
            inner_mm: inner,
            height_mm: h,
            share: 1.0,
        }
    }

    /// Its mass \[kg\]: the mass model's ρ·V.
    pub(crate) fn mass_kg(&self) -> f64 {
        let (ro, ri) = (self.outer_mm, self.inner_mm);
        part_mass(self.share * PI * (ro * ro - ri * ri) * self.height_mm)
    }

    /// Its moment of inertia about its own axis, ½·m·(r_o² + r_i²) [kg·m²] (a share of a turn
    /// keeps its mass at the same radii).
    pub(crate) fn axial_kgm2(&self) -> f64 {
        let (ro, ri) = (self.outer_mm, self.inner_mm);
        0.5 * self.mass_kg() * (ro * ro + ri * ri) * 1e-6
    }
}

/// One moving part (or a set of equal ones) of a gearbox and how fast it turns.
#[derive(Debug, Clone, PartialEq)]
pub struct MovingPart {
    /// What it is (`sun`, `planet`, `carrier`, …).
    pub name: &'static str,
    /// How many there are.
    pub count: u32,
    /// Mass of one \[kg\].
    pub mass_kg: f64,
    /// Moment of inertia of one about its own axis [kg·m²].
    pub spin_kgm2: f64,
    /// Radius of its axis about the gearbox axis \[m\] (0: coaxial).
    pub orbit_radius_m: f64,
    /// Its absolute angular speed about its own axis per unit output speed [-].
    pub spin_ratio: f64,
    /// The angular speed of its orbit per unit output speed [-] (the carrier's).
    pub orbit_ratio: f64,
}

impl MovingPart {
    /// A coaxial part made of `tubes`, turning at `ratio` times the output.
    pub(crate) fn coaxial(name: &'static str, tubes: &[Tube], ratio: f64) -> MovingPart {
        MovingPart {
            name,
            count: 1,
            mass_kg: tubes.iter().map(Tube::mass_kg).sum(),
            spin_kgm2: tubes.iter().map(Tube::axial_kgm2).sum(),
            orbit_radius_m: 0.0,
            spin_ratio: ratio,
            orbit_ratio: 0.0,
        }
    }

    /// `count` equal parts made of `tubes` on axes `orbit_mm` from the gearbox axis, spinning
    /// at `spin` and orbiting at `orbit` times the output speed.
    pub(crate) fn orbiting(
        name: &'static str,
        count: u32,
        tubes: &[Tube],
        orbit_mm: f64,
        spin: f64,
        orbit: f64,
    ) -> MovingPart {
        MovingPart {
            name,
            count,
            orbit_radius_m: orbit_mm * 1e-3,
            spin_ratio: spin,
            orbit_ratio: orbit,
            ..MovingPart::coaxial(name, tubes, 0.0)
        }
    }

    /// Its inertia reflected to the output, n·(I·r_spin² + m·a²·r_orbit²) [kg·m²].
    pub(crate) fn reflected_kgm2(&self) -> f64 {
        let a = self.orbit_radius_m;
        self.count as f64
            * (self.spin_kgm2 * self.spin_ratio * self.spin_ratio
                + self.mass_kg * a * a * self.orbit_ratio * self.orbit_ratio)
    }
}

/// The inertia all `parts` reflect to the output [kg·m²].
pub(crate) fn reflected_kgm2(parts: &[MovingPart]) -> f64 {
    parts.iter().map(MovingPart::reflected_kgm2).sum()
}

/// The sun with its coupler, shared by the three types: the hub disc that takes the motor's
/// output holes (diameter PCD + hole + 6 mm, 4 mm thick, as the mass model has it), the gear of
/// pitch diameter `d_s` over `gear_h` and the 8 mm shaft (radius 4, 8 long), all at motor
/// speed `g`.
pub(crate) fn sun(spec: &MotorSpec, d_s: f64, gear_h: f64, g: f64) -> MovingPart {
    let hub = spec.output_hole_pcd + spec.output_hole_dia + 6.0;
    MovingPart::coaxial(
        "sun",
        &[
            Tube::solid(hub / 2.0, 4.0),
            Tube::solid(d_s / 2.0, gear_h),
            Tube::solid(4.0, 8.0),
        ],
        g,
    )
}

/// `count` planets (or planet clusters) of the gears `stages`, each (pitch diameter, face width)
/// \[mm\] on the 10 mm planet bore, on the orbit `orbit_mm`, spinning at `spin` and orbiting at
/// `orbit` times the output speed.
pub(crate) fn planets(
    count: u32,
    stages: &[(f64, f64)],
    orbit_mm: f64,
    spin: f64,
    orbit: f64,
) -> MovingPart {
    let tubes: Vec<Tube> = stages
        .iter()
        .map(|&(d, fw)| Tube::hollow(d / 2.0, 5.0, fw))
        .collect();
    MovingPart::orbiting("planet", count, &tubes, orbit_mm, spin, orbit)
}

/// The carrier's pins (radius 4, `h` long, `count` of them) on the planets' orbit `orbit_mm`,
/// turning with the carrier at `ratio`.
pub(crate) fn pins(count: u32, h: f64, orbit_mm: f64, ratio: f64) -> MovingPart {
    MovingPart::orbiting(
        "carrier pins",
        count,
        &[Tube::solid(4.0, h)],
        orbit_mm,
        ratio,
        ratio,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tube_has_the_textbook_inertia() {
        // A PLA (1430 kg/m³) tube of radii 20 and 10 mm, 10 mm high: m = ρ·π·(r_o² − r_i²)·h.
        let t = Tube::hollow(20.0, 10.0, 10.0);
        let m = 1430.0 * PI * (0.02f64.powi(2) - 0.01f64.powi(2)) * 0.01;
        assert!((t.mass_kg() - m).abs() < 1e-15);
        assert!((t.axial_kgm2() - 0.5 * m * (0.02f64.powi(2) + 0.01f64.powi(2))).abs() < 1e-18);
        let half = Tube { share: 0.5, ..t };
        assert!((half.axial_kgm2() - 0.5 * t.axial_kgm2()).abs() < 1e-18);
    }

    #[test]
    fn an_orbiting_part_adds_spin_and_orbit() {
        // 3 planets of 10 g, 1e-6 kg·m² each, 30 mm out, spinning at −2× and orbiting at 1×.
        let p = MovingPart {
            name: "planet",
            count: 3,
            mass_kg: 0.01,
            spin_kgm2: 1e-6,
            orbit_radius_m: 0.03,
            spin_ratio: -2.0,
            orbit_ratio: 1.0,
        };
        let want = 3.0 * (1e-6 * 4.0 + 0.01 * 0.03 * 0.03);
        assert!((p.reflected_kgm2() - want).abs() < 1e-18);
    }
}
