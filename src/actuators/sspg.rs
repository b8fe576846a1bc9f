//! SSPG, the single-stage planetary gearbox (sun input, ring fixed, carrier output):
//! enumeration, constraints, efficiency, MIT face widths and actuator mass of
//! stage1-actuators.md §5.

use std::f64::consts::PI;

use super::data::{self, pick_bearing, Bearing, CLEARANCE_MM, PLANET_BEARING_WIDTH_MM};
use super::gearbox::{Design, Evaluation, FaceWidths, Gearbox, GearboxType};
use super::inertia::{self, MovingPart, Tube};
use super::mass::{planetary_mass as mass, Volumes};
use super::mesh;
use super::pyfmt::{py_float, round3};
use crate::motors::MotorSpec;

/// The single-stage planetary gearbox type.
#[derive(Debug)]
pub(crate) struct Sspg;

/// K_g of the reference's search cost for SSPG (the paper's text: 1).
pub(crate) const REFERENCE_RATIO_PENALTY: f64 = 10.0;

impl Gearbox for Sspg {
    fn code(&self) -> &'static str {
        "SSPG"
    }
    fn window_width(&self) -> f64 {
        0.1
    }
    fn reference_ratio_penalty(&self) -> f64 {
        REFERENCE_RATIO_PENALTY
    }
    fn reference_sweep_max(&self) -> f64 {
        7.2
    }
    fn accepts_ties(&self) -> bool {
        // Reference quirk: the SSPG scan accepts an equal cost (`<=`), the others do not.
        true
    }
    fn rounds_torque_density(&self) -> bool {
        // Reference quirk: the SSPG file's Torque_Density is the unrounded quotient.
        false
    }
    fn max_diameter(&self, spec: &MotorSpec) -> f64 {
        max_diameter(spec)
    }
    fn feasible(&self, spec: &MotorSpec) -> Vec<Design> {
        feasible(spec)
    }
    fn evaluate(&self, d: &Design, spec: &MotorSpec) -> Evaluation {
        evaluate(d, spec)
    }
    fn moving_parts(&self, d: &Design, fw: &FaceWidths, spec: &MotorSpec) -> Vec<MovingPart> {
        moving_parts(d, fw, spec)
    }
    fn csv_columns(&self) -> &'static [&'static str] {
        &[
            "module",
            "Ns",
            "Np",
            "Nr",
            "numPlanet",
            "fwSunMM",
            "fwPlanetMM",
            "fwRingMM",
        ]
    }
    fn csv_values(&self, d: &Design, fw: &FaceWidths) -> Vec<String> {
        let mut out = vec![py_float(d.module_mm)];
        out.extend([d.ns, d.np, d.nr, d.num_planets].map(|v| v.to_string()));
        out.extend([fw.sun_mm, fw.planet_mm, fw.ring_mm].map(|v| py_float(round3(v))));
        out
    }
    fn teeth_names(&self) -> &'static str {
        "sun, planet, ring"
    }
    fn source(&self) -> &'static str {
        include_str!("sspg.rs")
    }
}

/// Maximum gearbox (ring pitch) diameter D = f·d_mot − 2·5 \[mm\].
pub(crate) fn max_diameter(spec: &MotorSpec) -> f64 {
    spec.dia_factor * spec.diameter - 2.0 * data::RING_RADIAL_MM
}

/// The SSPG with module `m`, sun `ns`, planet `np` and `n` planets: ring Nr = Ns + 2·Np and
/// GR = (Nr + Ns)/Ns (§5.1, §5.3).
pub(crate) fn design(m: f64, ns: u32, np: u32, n: u32) -> Design {
    let nr = ns + 2 * np;
    Design {
        gearbox: GearboxType(&Sspg),
        module_mm: m,
        module_small_mm: m,
        ns,
        np,
        np_small: 0,
        nr,
        nr_small: 0,
        num_planets: n,
        gear_ratio: (nr + ns) as f64 / ns as f64,
    }
}

/// The feasible designs (all constraints passed), in the reference's nested enumeration order
/// (module, Ns, Np, n; §5.1–§5.2).
pub(crate) fn feasible(spec: &MotorSpec) -> Vec<Design> {
    let d_max = max_diameter(spec);
    let mut out = Vec::new();
    // [FP] the module is accumulated by repeated f64 addition, without rounding.
    let mut m = 0.5f64;
    while m <= 1.2 {
        let mut ns = 18u32;
        while 2.0 * (ns as f64 * m / 2.0) <= d_max {
            let mut np = 28u32;
            while 2.0 * (np as f64 * m / 2.0) <= d_max / 2.0 {
                let nr = ns + 2 * np;
                if 2.0 * (nr as f64 * m / 2.0) <= d_max {
                    for n in 3..=7u32 {
                        if (ns + nr) % n != 0 {
                            continue;
                        }
                        let rs = m * ns as f64 / 2.0;
                        let rp = m * np as f64 / 2.0;
                        // Carrier extrusion (radius 4) between two planets, 2 × 1 mm clearance.
                        if 2.0 * (rs + rp) * (PI / (2.0 * n as f64)).sin() - rp - 4.0 < 2.0 {
                            continue;
                        }
                        out.push(design(m, ns, np, n));
                    }
                }
                np += 1;
            }
            ns += 1;
        }
        m += 0.1;
    }
    out
}

/// Intermediate quantities of the sizing (exposed for the check-vector tests).
#[derive(Debug, Clone, Copy)]
pub struct Sizing {
    /// Tangential sun-planet tooth force F_t \[N\].
    pub force_n: f64,
    /// Sun–planet contact ratio.
    pub cr_sp: f64,
    /// Planet–ring contact ratio.
    pub cr_pr: f64,
    /// Efficiency.
    pub efficiency: f64,
    /// Face widths after the planet-bearing rule \[mm\].
    pub fw: FaceWidths,
}

/// Efficiency and MIT face widths (§5.4–§5.5) for motor torque `torque_nm`.
pub(crate) fn sizing(d: &Design, torque_nm: f64) -> Sizing {
    let (m, ns, np, nr) = (d.module_mm, d.ns, d.np, d.nr);
    let y_sp = mesh::y_coeff((ns + np) as i64);
    let da_planet = mesh::tip_planet(m, np, y_sp);
    let sp = mesh::external(m, ns, mesh::tip_sun(m, ns, y_sp), np, da_planet);
    let pr = mesh::internal(m, np, da_planet, nr);
    let eta_sp = mesh::eff_external(ns, np, &sp);
    let eta_pr = mesh::eff_internal(np, nr, &pr);
    let (nr_f, ns_f) = (nr as f64, ns as f64);
    let efficiency = (1.0 + eta_sp * eta_pr * nr_f / ns_f) / (1.0 + nr_f / ns_f);

    let sf = data::data().service_factor;
    let rs_m = (ns_f * m / 2.0) / 1000.0;
    let force_n = sf * torque_nm / (d.num_planets as f64 * rs_m);
    let b = mesh::mit_width_m(force_n, sp.ratio(), ns, m);
    let fw = b * 1000.0;
    let (mut fw_planet, mut fw_ring) = (fw, fw);
    // Planet bearing rule: two planet bearings plus clearance must fit.
    if b * 1000.0 < 2.0 * PLANET_BEARING_WIDTH_MM + CLEARANCE_MM * 2.0 / 3.0 {
        fw_planet = (8.0 / 1000.0) * 1000.0;
        fw_ring = fw_planet;
    }
    Sizing {
        force_n,
        cr_sp: sp.ratio(),
        cr_pr: pr.ratio(),
        efficiency,
        fw: FaceWidths {
            sun_mm: fw,
            planet_mm: fw_planet,
            planet_small_mm: None,
            ring_mm: fw_ring,
            ring_small_mm: None,
        },
    }
}

/// The printed-part volumes of a design with face widths `fw` and main bearing `b`.
pub(crate) fn volumes(d: &Design, spec: &MotorSpec, fw: &FaceWidths, b: &Bearing) -> Volumes {
    let m = d.module_mm;
    let n = d.num_planets as f64;
    let (d_s, d_p, d_r) = (m * d.ns as f64, m * d.np as f64, m * d.nr as f64);
    let d_mot = spec.diameter;

    let ring_od = d_r + 10.0;
    let c = if ring_od < d_mot {
        5.0
    } else {
        (ring_od - d_mot) / 2.0 + 5.0
    };
    let case_id = d_mot + 2.0 * c;
    let case_od = case_id + 5.0;
    let case_h = spec.length + 4.0 + 1.5;
    let v_case = PI * (case_od / 2.0).powi(2) * 4.0
        + PI * ((case_od / 2.0).powi(2) - (case_id / 2.0).powi(2)) * case_h;

    let v_ring = PI * ((ring_od / 2.0).powi(2) - (d_r / 2.0).powi(2)) * (fw.ring_mm + 1.5);
    let h_b = 1.25 * m;
    let t = if b.od_mm + 16.0 > d_r + 2.0 * h_b {
        8.0
    } else {
        (d_r + 2.0 * h_b - b.od_mm - 16.0) / 2.0 + 8.0 + 1.5
    };
    let bhs_od = b.od_mm + 2.0 * t;
    let v_bhs = PI * ((bhs_od / 2.0).powi(2) - (b.od_mm / 2.0).powi(2)) * (b.width_mm + 1.5);
    let v_cms = PI * ((case_od / 2.0).powi(2) - (ring_od / 2.0).powi(2)) * 6.5;
    let v_fil = 0.5 * PI * ((case_od / 2.0).powi(2) - (ring_od / 2.0).powi(2)) * fw.ring_mm;

    let v_car = PI * ((b.id_mm / 2.0).powi(2) - (13.0f64 / 2.0).powi(2)) * (b.width_mm + 1.5)
        + PI * 4.0f64.powi(2) * (fw.planet_mm + 3.0) * (2.0 * n);
    let hub = spec.output_hole_pcd + spec.output_hole_dia + 6.0;
    let v_sun = PI * (hub / 2.0).powi(2) * 4.0
        + PI * (d_s / 2.0).powi(2) * (fw.planet_mm + 8.0)
        + PI * 4.0f64.powi(2) * 8.0;
    let v_p = PI * ((d_p / 2.0).powi(2) - 5.0f64.powi(2)) * fw.planet_mm;
    let v_sec = PI * ((b.id_mm / 2.0).powi(2) - ((d_s + d_p - 11.0) / 2.0).powi(2)) * 5.0;
    let v_ret = PI * ((bhs_od / 2.0).powi(2) - ((b.od_mm - 3.0) / 2.0).powi(2)) * 2.0;
    Volumes {
        case: v_case,
        casing: [v_ring, v_bhs, v_cms, v_fil],
        carrier: v_car,
        sun: v_sun,
        planet: v_p,
        secondary: v_sec,
        retainer: v_ret,
    }
}

/// Actuator axial width \[mm\] (§5.7).
pub(crate) fn width(spec: &MotorSpec, fw: &FaceWidths, b: &Bearing) -> f64 {
    spec.length + 4.0 + 1.5 + 4.0 + 6.5 + b.width_mm + 1.5 + fw.ring_mm + 1.5 + 2.0
}

/// Main bearing of a design: the table pick for m·(Ns + Np) + 10.
pub(crate) fn bearing(d: &Design) -> Bearing {
    pick_bearing(d.module_mm * (d.ns + d.np) as f64 + 10.0)
        .expect("the enumerated SSPG space never needs a bearing bore above 160 mm")
}

/// The moving parts (§5.6's shapes): the sun at motor speed g = 1 + Nr/Ns, the carrier and
/// the secondary carrier at output speed, the carrier's 2n pins (radius 4, fw_planet + 3 long)
/// and the n planets on the orbit (Ns + Np)·m/2, turning at 1 − Nr/Np about their own axes (the
/// ring is fixed: relative to the carrier a planet turns back at Nr/Np).
pub(crate) fn moving_parts(d: &Design, fw: &FaceWidths, spec: &MotorSpec) -> Vec<MovingPart> {
    let m = d.module_mm;
    let (ns, np, nr) = (d.ns as f64, d.np as f64, d.nr as f64);
    let (d_s, d_p) = (m * ns, m * np);
    let b = bearing(d);
    let orbit = (d_s + d_p) / 2.0;
    vec![
        inertia::sun(spec, d_s, fw.planet_mm + 8.0, 1.0 + nr / ns),
        inertia::planets(
            d.num_planets,
            &[(d_p, fw.planet_mm)],
            orbit,
            1.0 - nr / np,
            1.0,
        ),
        MovingPart::coaxial(
            "carrier",
            &[Tube::hollow(b.id_mm / 2.0, 6.5, b.width_mm + 1.5)],
            1.0,
        ),
        inertia::pins(2 * d.num_planets, fw.planet_mm + 3.0, orbit, 1.0),
        MovingPart::coaxial(
            "secondary carrier",
            &[Tube::hollow(b.id_mm / 2.0, (d_s + d_p - 11.0) / 2.0, 5.0)],
            1.0,
        ),
    ]
}

/// Full evaluation of a design for motor `spec`.
pub(crate) fn evaluate(d: &Design, spec: &MotorSpec) -> Evaluation {
    let s = sizing(d, spec.torque_cont());
    let b = bearing(d);
    let v = volumes(d, spec, &s.fw, &b);
    Evaluation {
        face_widths: s.fw,
        efficiency: s.efficiency,
        mass_kg: mass(d, spec, &v, &b),
        bearing: b,
        width_mm: width(spec, &s.fw, &b),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motors::Motor;

    fn close(a: f64, b: f64, tol: f64, what: &str) {
        assert!((a - b).abs() <= tol, "{what}: {a} vs {b}");
    }

    #[test]
    fn module_sequence_carries_float_drift() {
        let spec = Motor::U12.spec();
        let mut ms: Vec<f64> = feasible(spec).iter().map(|d| d.module_mm).collect();
        ms.dedup();
        assert_eq!(
            ms,
            [
                0.5,
                0.6,
                0.7,
                0.7999999999999999,
                0.8999999999999999,
                0.9999999999999999,
                1.0999999999999999,
                1.2
            ]
        );
    }

    #[test]
    fn check_vector_u8_30_30_90() {
        // stage1-actuators.md §5.6.
        let spec = Motor::U8.spec();
        let d = design(0.5, 30, 30, 3);
        assert_eq!(d.nr, 90);
        assert_eq!(d.gear_ratio, 4.0);
        let s = sizing(&d, spec.torque_cont());
        close(s.force_n, 152.78874536821954, 1e-12, "F_t");
        close(s.cr_sp, 1.649932614079178, 1e-13, "CR_sp");
        close(s.cr_pr, 1.9174068675117042, 1e-13, "CR_pr");
        close(s.fw.sun_mm, 8.324953038253039, 1e-12, "fw");
        close(s.fw.planet_mm, 8.324953038253039, 1e-12, "fw planet");
        close(s.efficiency, 0.9521158278957428, 1e-14, "eta");
        let b = bearing(&d);
        assert_eq!(b.mass_kg, 0.031);
        let v = volumes(&d, spec, &s.fw, &b);
        let pm = data::part_mass;
        close(pm(v.case), 0.08224486368885245, 1e-14, "motor case");
        close(
            pm(v.casing.iter().sum()),
            0.11724104406049066,
            1e-14,
            "gearbox casing",
        );
        close(pm(v.carrier), 0.01854526378009802, 1e-14, "carrier");
        close(pm(v.sun), 0.009592691093016921, 1e-14, "sun");
        close(
            pm(v.secondary),
            0.006957724519813486,
            1e-14,
            "secondary carrier",
        );
        close(pm(v.planet), 0.0011687395052572425, 1e-14, "planet");
        close(pm(v.retainer), 0.004993388735285029, 1e-14, "retainer");
        let e = evaluate(&d, spec);
        close(e.mass_kg, 0.5240811943933281, 1e-14, "mass");
        close(e.width_mm, 62.82495303825304, 1e-12, "width");
    }

    #[test]
    fn planet_bearing_rule_u8_4_1() {
        // §5.5 example: U8 4.1 (m 0.6, 40/42/124, n 4) → fwSun 2.922, planet and ring 8.0.
        let spec = Motor::U8.spec();
        let e = evaluate(&design(0.6, 40, 42, 4), spec);
        close(e.face_widths.sun_mm, 2.922, 5e-4, "fw sun");
        assert_eq!(e.face_widths.planet_mm, 8.0);
        assert_eq!(e.face_widths.ring_mm, 8.0);
        assert_eq!(e.width_mm, 65.5);
    }

    #[test]
    fn largest_feasible_ratios_of_u12_and_mad() {
        // §8: a full enumeration finds SSPG designs up to GR 8.667 (U12) and 7.333 (MAD),
        // beyond the 7.2 sweep (printed to 3 decimals, ±0.0005).
        for (motor, max_gr) in [(Motor::U12, 8.667), (Motor::MadM6c12, 7.333)] {
            let top = feasible(motor.spec())
                .iter()
                .map(|d| d.gear_ratio)
                .fold(f64::MIN, f64::max);
            close(top, max_gr, 5e-4, motor.code());
        }
    }
}
