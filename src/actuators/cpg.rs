//! CPG, the compound planetary gearbox (sun meshes the large-stage planet "Big"; the small-stage
//! planet "Small" on the same shaft meshes the fixed ring; carrier output): enumeration,
//! constraints, efficiency, MIT face widths and actuator mass of stage1-actuators.md §6.

use std::f64::consts::PI;

use super::data::{self, pick_bearing, Bearing, CLEARANCE_MM, PLANET_BEARING_WIDTH_MM};
use super::gearbox::{Design, Evaluation, FaceWidths, Gearbox, GearboxType};
use super::inertia::{self, MovingPart, Tube};
use super::mass::{planetary_mass as mass, Volumes};
use super::mesh;
use super::pyfmt::{py_float, round3};
use crate::motors::MotorSpec;

/// The compound planetary gearbox type.
#[derive(Debug)]
pub(crate) struct Cpg;

/// K_g of the reference's search cost for CPG (the paper's text: 1).
pub(crate) const REFERENCE_RATIO_PENALTY: f64 = 10.0;

impl Gearbox for Cpg {
    fn code(&self) -> &'static str {
        "CPG"
    }
    fn window_width(&self) -> f64 {
        1.0
    }
    fn reference_ratio_penalty(&self) -> f64 {
        REFERENCE_RATIO_PENALTY
    }
    fn reference_sweep_max(&self) -> f64 {
        18.0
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
        // The reference's spelling, typo included.
        &[
            "moduleBig",
            "moduleSmall",
            "Ns",
            "NpBig",
            "NpSmall",
            "Nr",
            "numPlanet",
            "fwSunMM",
            "fwPlanetBigMM",
            "fwPanetSmallMM",
            "fwRingMM",
        ]
    }
    fn csv_values(&self, d: &Design, fw: &FaceWidths) -> Vec<String> {
        let mut out = vec![py_float(d.module_mm), py_float(d.module_small_mm)];
        out.extend([d.ns, d.np, d.np_small, d.nr, d.num_planets].map(|v| v.to_string()));
        let ps = fw.planet_small_mm.unwrap_or(f64::NAN);
        out.extend([fw.sun_mm, fw.planet_mm, ps, fw.ring_mm].map(|v| py_float(round3(v))));
        out
    }
    fn teeth_names(&self) -> &'static str {
        "sun, planet big, planet small, ring"
    }
    fn source(&self) -> &'static str {
        include_str!("cpg.rs")
    }
}

/// Maximum gearbox diameter D = f·d_mot \[mm\] (nothing subtracted for CPG).
pub(crate) fn max_diameter(spec: &MotorSpec) -> f64 {
    spec.dia_factor * spec.diameter
}

/// The module values 0.5, 0.6, …, 1.2: +0.1 then rounded to one decimal, so exact decimals.
pub(crate) fn rounded_modules() -> Vec<f64> {
    let mut out = Vec::new();
    let mut m = 0.5f64;
    while m <= 1.2 {
        out.push(m);
        m = ((m + 0.1) * 10.0).round() / 10.0;
    }
    out
}

/// The feasible designs, in the reference's nested order (m_B, m_S, Ns, NpB, NpS, n; §6.1–§6.2).
///
/// The ring-envelope bound and the geometric condition do not depend on NpS or n, so when
/// either fails the inner loops are skipped; this keeps the order of the feasible designs.
pub(crate) fn feasible(spec: &MotorSpec) -> Vec<Design> {
    let d_max = max_diameter(spec);
    let modules = rounded_modules();
    let mut out = Vec::new();
    for &mb in &modules {
        for &ms in &modules {
            let mut ns = 18u32;
            // [FP] the bound expressions are reproduced literally.
            while 2.0 * ((ns as f64 * mb / 2.0) / 1000.0) * 1000.0 <= d_max {
                let mut npb = 28u32;
                while 2.0 * ((npb as f64 * mb / 2.0) / 1000.0) * 1000.0 <= d_max / 2.0 {
                    let (nsf, npbf) = (ns as f64, npb as f64);
                    let envelope_ok = ((nsf * mb * 0.5 + 2.0 * (npbf * mb * 0.5)) * 2.0 / 1000.0)
                        * 1000.0
                        <= d_max;
                    // (Nr − NpS) = Ns + NpB exactly, so the geometric condition is NpS-independent.
                    let geometric_ok = (ns + npb) as f64 * mb == (ns + npb) as f64 * ms;
                    if envelope_ok && geometric_ok {
                        let mut nps = 28u32;
                        while 2.0 * ((nps as f64 * ms / 2.0) / 1000.0) * 1000.0 <= d_max / 2.0 {
                            let nr = ns + npb + nps;
                            for n in 3..=7u32 {
                                if ns % n != 0 || nr % n != 0 {
                                    continue;
                                }
                                let rs = mb * nsf / 2.0;
                                let rpb = mb * npbf / 2.0;
                                if 2.0 * (rs + rpb) * (PI / (2.0 * n as f64)).sin() - rpb - 4.0
                                    < 1.0
                                {
                                    continue;
                                }
                                let (rs2, rpb2, rps2) = (nsf * mb, npbf * mb, nps as f64 * ms);
                                out.push(Design {
                                    gearbox: GearboxType(&Cpg),
                                    module_mm: mb,
                                    module_small_mm: ms,
                                    ns,
                                    np: npb,
                                    np_small: nps,
                                    nr,
                                    nr_small: 0,
                                    num_planets: n,
                                    gear_ratio: ((rs2 + rpb2) * (rps2 + rpb2)) / (rs2 * rps2),
                                });
                            }
                            nps += 1;
                        }
                    }
                    npb += 1;
                }
                ns += 1;
            }
        }
    }
    out
}

/// Intermediate quantities of the sizing (exposed for the check-vector tests).
#[derive(Debug, Clone, Copy)]
pub struct Sizing {
    /// Sun–large-planet tooth force \[N\].
    pub force_sp_n: f64,
    /// Small-planet–ring tooth force \[N\].
    pub force_rp_n: f64,
    /// Sun–large-planet contact ratio.
    pub cr_sp: f64,
    /// Small-planet–ring contact ratio.
    pub cr_pr: f64,
    /// Efficiency.
    pub efficiency: f64,
    /// Face widths after the planet-bearing rule \[mm\].
    pub fw: FaceWidths,
}

/// Efficiency and MIT face widths (§6.4–§6.5) for motor torque `torque_nm`.
pub(crate) fn sizing(d: &Design, torque_nm: f64) -> Sizing {
    let (mb, ms) = (d.module_mm, d.module_small_mm);
    let (ns, npb, nps, nr) = (d.ns, d.np, d.np_small, d.nr);
    let y_sp = mesh::y_coeff((ns + npb) as i64);
    let y_pr = mesh::y_coeff(nr as i64 - nps as i64);
    let sp = mesh::external(
        mb,
        ns,
        mesh::tip_sun(mb, ns, y_sp),
        npb,
        mesh::tip_planet(mb, npb, y_sp),
    );
    let pr = mesh::internal(ms, nps, mesh::tip_planet(ms, nps, y_pr), nr);
    let eta_sp = mesh::eff_external(ns, npb, &sp);
    let eta_pr = mesh::eff_internal(nps, nr, &pr);
    let (nsf, npbf, npsf, nrf) = (ns as f64, npb as f64, nps as f64, nr as f64);
    let efficiency = (nsf * npsf + eta_sp * eta_pr * npbf * nrf) / ((nsf + npbf) * (npsf + npbf));

    let sf = data::data().service_factor;
    let n = d.num_planets as f64;
    let rs = (nsf * mb / 2.0) / 1000.0;
    let rpb = (npbf * mb / 2.0) / 1000.0;
    let rps = (npsf * ms / 2.0) / 1000.0;
    let f_sp = sf * torque_nm / (n * rs);
    let f_rp = sf * torque_nm * rpb / (n * rs * rps);
    let b1 = mesh::mit_width_m(f_sp, sp.ratio(), ns, mb);
    let b2 = mesh::mit_width_m(f_rp, pr.ratio(), nps, ms);
    let fw_sun = b1 * 1000.0;
    let mut fw_pb = b1 * 1000.0;
    let mut fw_ps = b2 * 1000.0;
    let mut fw_ring = b2 * 1000.0;
    // Planet bearing rule: each planet stage must hold one bearing plus clearance.
    let one = PLANET_BEARING_WIDTH_MM + CLEARANCE_MM / 3.0;
    if (b1 + b2) * 1000.0 < 2.0 * one {
        if fw_pb < one {
            fw_pb = one;
        }
        if fw_ps < one {
            fw_ps = one;
        }
        fw_ring = fw_ps;
    }
    Sizing {
        force_sp_n: f_sp,
        force_rp_n: f_rp,
        cr_sp: sp.ratio(),
        cr_pr: pr.ratio(),
        efficiency,
        fw: FaceWidths {
            sun_mm: fw_sun,
            planet_mm: fw_pb,
            planet_small_mm: Some(fw_ps),
            ring_mm: fw_ring,
            ring_small_mm: None,
        },
    }
}

/// The printed-part volumes of a design with face widths `fw` and main bearing `b`.
pub(crate) fn volumes(d: &Design, spec: &MotorSpec, fw: &FaceWidths, b: &Bearing) -> Volumes {
    let m = d.module_mm;
    let n = d.num_planets as f64;
    let d_s = m * d.ns as f64;
    let d_pb = m * d.np as f64;
    let d_ps = m * d.np_small as f64;
    let d_r = m * d.nr as f64;
    let d_mot = spec.diameter;
    let fw_pb = fw.planet_mm;
    let fw_psu = fw.planet_small_mm.expect("CPG has a small planet") + 1.5;

    let g_od = (d.ns + 2 * d.np) as f64 * m;
    let c = if g_od < d_mot {
        5.0
    } else {
        (g_od - d_mot) / 2.0 + 5.0
    };
    let case_id = d_mot + 2.0 * c;
    let case_od = case_id + 5.0;
    let case_h = spec.length + 5.5;
    let v_case = PI * (case_od / 2.0).powi(2) * 4.0
        + PI * ((case_od / 2.0).powi(2) - (case_id / 2.0).powi(2)) * case_h;

    let ring_od = d_r + 10.0;
    let v_ring = PI * ((ring_od / 2.0).powi(2) - (d_r / 2.0).powi(2)) * (fw.ring_mm + 1.5);
    let h_b = 1.25 * m;
    let t = if b.od_mm + 16.0 > d_r + 2.0 * h_b {
        8.0
    } else {
        (d_r + 2.0 * h_b - b.od_mm - 16.0) / 2.0 + 8.0 + 1.5
    };
    let bhs_od = b.od_mm + 2.0 * t;
    let v_bhs = PI * ((bhs_od / 2.0).powi(2) - (b.od_mm / 2.0).powi(2)) * (b.width_mm + 1.5);
    let v_cms = PI * ((case_od / 2.0).powi(2) - ((case_od - 10.0) / 2.0).powi(2)) * (fw_pb + 8.0);
    let v_fil = 0.5 * PI * ((case_od / 2.0).powi(2) - (ring_od / 2.0).powi(2)) * fw.ring_mm;

    let v_car = PI * ((b.id_mm / 2.0).powi(2) - 6.5f64.powi(2)) * (b.width_mm + 1.5)
        + PI * 4.0f64.powi(2) * (fw_pb + fw_psu + 3.0) * (3.0 * n);
    let hub = spec.output_hole_pcd + spec.output_hole_dia + 6.0;
    let v_sun = PI * (hub / 2.0).powi(2) * 4.0
        + PI * (d_s / 2.0).powi(2) * (fw_pb + fw_psu + 8.0)
        + PI * 4.0f64.powi(2) * 8.0;
    let v_p =
        PI * ((d_pb / 2.0).powi(2) - 25.0) * fw_pb + PI * ((d_ps / 2.0).powi(2) - 25.0) * fw_psu;
    let v_sec = PI * ((b.id_mm / 2.0).powi(2) - ((d_s + d_pb - 11.0) / 2.0).powi(2)) * 5.0;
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

/// Actuator axial width \[mm\] (§6.7).
pub(crate) fn width(spec: &MotorSpec, fw: &FaceWidths, b: &Bearing) -> f64 {
    fw.ring_mm + 1.5 + b.width_mm + 1.5 + (fw.planet_mm + 8.0) + 2.0 + spec.length + 4.0 + 1.5 + 4.0
}

/// Main bearing of a design: the table pick for m·(Ns + NpB) + 10.
pub(crate) fn bearing(d: &Design) -> Bearing {
    pick_bearing(d.module_mm * (d.ns + d.np) as f64 + 10.0)
        .expect("the enumerated CPG space never needs a bearing bore above 160 mm")
}

/// The moving parts (§6.6's shapes, with its lengthened small planet fw_PS + 1.5): the sun at
/// motor speed g = 1 + Nr·NpB/(Ns·NpS), the carrier and the secondary carrier at output speed,
/// the carrier's 3n pins (fw_PB + fw_PS + 1.5 + 3 long) and the n planet clusters on the orbit
/// (Ns + NpB)·m/2, turning at 1 − Nr/NpS about their own axes (the small planet rolls on the
/// fixed ring).
pub(crate) fn moving_parts(d: &Design, fw: &FaceWidths, spec: &MotorSpec) -> Vec<MovingPart> {
    let m = d.module_mm;
    let (ns, npb, nps, nr) = (d.ns as f64, d.np as f64, d.np_small as f64, d.nr as f64);
    let (d_s, d_pb, d_ps) = (m * ns, m * npb, m * nps);
    let fw_pb = fw.planet_mm;
    let fw_psu = fw.planet_small_mm.expect("CPG has a small planet") + 1.5;
    let b = bearing(d);
    let orbit = (d_s + d_pb) / 2.0;
    vec![
        inertia::sun(spec, d_s, fw_pb + fw_psu + 8.0, 1.0 + nr * npb / (ns * nps)),
        inertia::planets(
            d.num_planets,
            &[(d_pb, fw_pb), (d_ps, fw_psu)],
            orbit,
            1.0 - nr / nps,
            1.0,
        ),
        MovingPart::coaxial(
            "carrier",
            &[Tube::hollow(b.id_mm / 2.0, 6.5, b.width_mm + 1.5)],
            1.0,
        ),
        inertia::pins(3 * d.num_planets, fw_pb + fw_psu + 3.0, orbit, 1.0),
        MovingPart::coaxial(
            "secondary carrier",
            &[Tube::hollow(b.id_mm / 2.0, (d_s + d_pb - 11.0) / 2.0, 5.0)],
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
    fn modules_are_exact_decimals() {
        assert_eq!(rounded_modules(), [0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2]);
    }

    #[test]
    fn check_vector_u8_30_40_56_126() {
        // stage1-actuators.md §6.7.
        let spec = Motor::U8.spec();
        let d = feasible(spec)
            .into_iter()
            .find(|d| {
                d.module_mm == 0.5 && (d.ns, d.np, d.np_small, d.num_planets) == (30, 40, 56, 3)
            })
            .expect("the check-vector design is feasible");
        assert_eq!(d.nr, 126);
        assert_eq!(d.gear_ratio, 4.0);
        let s = sizing(&d, spec.torque_cont());
        close(s.force_sp_n, 152.78874536821954, 1e-12, "F_sp");
        close(s.force_rp_n, 109.13481812015682, 1e-12, "F_rp");
        close(s.cr_sp, 1.6797259133648086, 1e-13, "CR_sp");
        close(s.cr_pr, 1.9422642372359542, 1e-13, "CR_pr");
        close(s.fw.sun_mm, 8.177293342445497, 1e-12, "fw sun");
        close(s.fw.planet_mm, 8.177293342445497, 1e-12, "fw PB");
        close(
            s.fw.planet_small_mm.unwrap(),
            4.497387090106594,
            1e-12,
            "fw PS",
        );
        close(s.fw.ring_mm, 4.497387090106594, 1e-12, "fw ring");
        close(s.efficiency, 0.9633855501886024, 1e-14, "eta");
        let b = bearing(&d);
        assert_eq!(b.mass_kg, 0.038);
        let v = volumes(&d, spec, &s.fw, &b);
        let pm = data::part_mass;
        close(pm(v.case), 0.08224486368885245, 1e-14, "motor case");
        close(
            pm(v.casing.iter().sum()),
            0.07721237843339036,
            1e-14,
            "gearbox casing",
        );
        close(pm(v.carrier), 0.02882891984502373, 1e-14, "carrier");
        close(pm(v.sun), 0.011070928080627302, 1e-14, "sun");
        close(
            pm(v.secondary),
            0.008136999862154755,
            1e-14,
            "secondary carrier",
        );
        close(pm(v.planet), 0.007362497609539801, 1e-14, "planet cluster");
        close(pm(v.retainer), 0.005505531169673238, 1e-14, "retainer");
        let e = evaluate(&d, spec);
        close(e.mass_kg, 0.5230871139083412, 1e-14, "mass");
        close(e.width_mm, 68.6746804325521, 1e-12, "width");
    }

    #[test]
    fn only_equal_module_pairs_are_feasible() {
        assert!(feasible(Motor::U8.spec())
            .iter()
            .all(|d| d.module_mm == d.module_small_mm));
    }
}
