//! WPG, the Wolfrom (3K) gearbox (sun input → large planet; large ring fixed; small planet on the
//! same shaft → small ring = output; floating carrier): enumeration, constraints, efficiency, MIT
//! face widths and actuator mass of stage1-actuators.md §7, including the reference's stale
//! spacer height (§7.8).

use std::f64::consts::PI;

use super::cpg::rounded_modules;
use super::data::{self, pick_bearing, Bearing, CLEARANCE_MM, PLANET_BEARING_WIDTH_MM};
use super::gearbox::{base_cost, Design, Evaluation, FaceWidths, Gearbox, GearboxType, Scan};
use super::inertia::{self, MovingPart, Tube};
use super::mesh;
use super::pyfmt::{py_float, round3};
use super::variant::Variant;
use crate::motors::MotorSpec;

/// The Wolfrom gearbox type.
#[derive(Debug)]
pub(crate) struct Wpg;

/// K_g of the reference's search cost for WPG.
pub(crate) const REFERENCE_RATIO_PENALTY: f64 = 1.0;

/// Initial carried-over WPG spacer face width S \[mm\]: the default gearbox face width (§7.8).
pub(crate) const INITIAL_STALE_FW_MM: f64 = 5.0;

impl Gearbox for Wpg {
    fn code(&self) -> &'static str {
        "WPG"
    }
    fn window_width(&self) -> f64 {
        1.0
    }
    fn reference_ratio_penalty(&self) -> f64 {
        REFERENCE_RATIO_PENALTY
    }
    fn reference_sweep_max(&self) -> f64 {
        60.0
    }
    fn records_ratio_penalty(&self, variant: Variant) -> bool {
        // Reference quirk: the WPG file records 0.33·M − 0.67·η without the ratio term.
        variant == Variant::Paper
    }
    fn selection_fallback(&self) -> bool {
        true
    }
    fn max_diameter(&self, spec: &MotorSpec) -> f64 {
        max_diameter(spec)
    }
    fn feasible(&self, spec: &MotorSpec) -> Vec<Design> {
        feasible(spec)
    }
    fn evaluate(&self, d: &Design, spec: &MotorSpec) -> Evaluation {
        evaluate(d, spec, Spacer::Own)
    }
    fn moving_parts(&self, d: &Design, fw: &FaceWidths, spec: &MotorSpec) -> Vec<MovingPart> {
        moving_parts(d, fw, spec)
    }
    fn scan<'a>(
        &self,
        designs: &'a [Design],
        spec: &'a MotorSpec,
        variant: Variant,
    ) -> Box<dyn Scan + 'a> {
        let rule = match variant {
            Variant::Reference => SpacerRule::Stale,
            Variant::Paper => SpacerRule::Own,
        };
        Box::new(SpacerScan::new(designs, spec, rule))
    }
    fn csv_columns(&self) -> &'static [&'static str] {
        // The reference's spelling, typo included.
        &[
            "moduleBig",
            "moduleSmall",
            "Ns",
            "NpBig",
            "NpSmall",
            "NrBig",
            "NrSmall",
            "numPlanet",
            "fwSunMM",
            "fwPlanetBigMM",
            "fwPanetSmallMM",
            "fwRingBigMM",
            "fwRingSmallMM",
        ]
    }
    fn csv_values(&self, d: &Design, fw: &FaceWidths) -> Vec<String> {
        let mut out = vec![py_float(d.module_mm), py_float(d.module_small_mm)];
        out.extend(
            [d.ns, d.np, d.np_small, d.nr, d.nr_small, d.num_planets].map(|v| v.to_string()),
        );
        let ps = fw.planet_small_mm.unwrap_or(f64::NAN);
        let rs = fw.ring_small_mm.unwrap_or(f64::NAN);
        out.extend([fw.sun_mm, fw.planet_mm, ps, fw.ring_mm, rs].map(|v| py_float(round3(v))));
        out
    }
    fn teeth_names(&self) -> &'static str {
        "sun, planet big, planet small, ring big, ring small"
    }
    fn source(&self) -> &'static str {
        include_str!("wpg.rs")
    }
}

/// Which WPG spacer height the search uses while ranking candidates (§7.8).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum SpacerRule {
    /// The reference: one stale value S per motor sweep, refreshed on acceptance only.
    Stale,
    /// As `Stale`, but S reset to its initial value at every target (§7.8's second variant).
    StaleResetPerTarget,
    /// The candidate's own fw_RS (the consistent model; `Variant::Paper`).
    Own,
}

/// The WPG scan: candidates ranked with the spacer of [`SpacerRule`]; the reported rows are
/// evaluated with their own fw_RS.
pub(crate) struct SpacerScan<'a> {
    designs: &'a [Design],
    spec: &'a MotorSpec,
    rule: SpacerRule,
    stale_fw: f64,
}

impl<'a> SpacerScan<'a> {
    pub(crate) fn new(designs: &'a [Design], spec: &'a MotorSpec, rule: SpacerRule) -> Self {
        SpacerScan {
            designs,
            spec,
            rule,
            stale_fw: INITIAL_STALE_FW_MM,
        }
    }
}

impl Scan for SpacerScan<'_> {
    fn new_target(&mut self) {
        if self.rule == SpacerRule::StaleResetPerTarget {
            self.stale_fw = INITIAL_STALE_FW_MM;
        }
    }
    fn base_cost(&mut self, i: usize) -> f64 {
        let spacer = match self.rule {
            SpacerRule::Stale | SpacerRule::StaleResetPerTarget => Spacer::Stale(self.stale_fw),
            SpacerRule::Own => Spacer::Own,
        };
        let e = evaluate(&self.designs[i], self.spec, spacer);
        base_cost(e.mass_kg, e.efficiency)
    }
    fn accepted(&mut self, i: usize) {
        // §7.8: the state is refreshed only on acceptance, after the cost.
        let s = sizing(&self.designs[i], self.spec.torque_cont());
        self.stale_fw = s.fw.ring_small_mm.expect("WPG has a small ring");
    }
    fn evaluation(&mut self, i: usize) -> Evaluation {
        evaluate(&self.designs[i], self.spec, Spacer::Own)
    }
}

/// Maximum gearbox (large-ring pitch) diameter D = f·d_mot − 2·5 \[mm\].
pub(crate) fn max_diameter(spec: &MotorSpec) -> f64 {
    spec.dia_factor * spec.diameter - 2.0 * data::RING_RADIAL_MM
}

/// Minimum distance term between adjacent planets [mm] (`planetMinDistance`).
const PLANET_MIN_DISTANCE_MM: f64 = 7.5;

/// The feasible designs, in the reference's nested order (m_B, m_S, Ns, NpB, NpS, n; §7.1–§7.2).
///
/// The large-ring bound and the geometric equality do not depend on NpS or n; when either fails
/// the inner loops are skipped, which keeps the order of the feasible designs.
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
                    let nrb = ns + 2 * npb;
                    let ring_ok = 2.0 * ((nrb as f64 * mb / 2.0) / 1000.0) * 1000.0 <= d_max;
                    // (NrS − NpS) = Ns + NpB exactly, so this is NpS-independent.
                    let geometric_ok = (ns + npb) as f64 * mb == (ns + npb) as f64 * ms;
                    if ring_ok && geometric_ok {
                        let mut nps = 28u32;
                        while 2.0 * ((nps as f64 * ms / 2.0) / 1000.0) * 1000.0 <= d_max / 2.0 {
                            let nrs = ns + npb + nps;
                            if (nrb as f64 * mb) > (nrs as f64 * ms) {
                                for n in 3..=7u32 {
                                    if ns % n != 0 || nrs % n != 0 || nrb % n != 0 {
                                        continue;
                                    }
                                    let lhs = 2.0 * (ns + npb) as f64 * mb * (PI / n as f64).sin();
                                    if lhs < 2.0 * mb * npb as f64 + PLANET_MIN_DISTANCE_MM {
                                        continue;
                                    }
                                    out.push(Design {
                                        gearbox: GearboxType(&Wpg),
                                        module_mm: mb,
                                        module_small_mm: ms,
                                        ns,
                                        np: npb,
                                        np_small: nps,
                                        nr: nrb,
                                        nr_small: nrs,
                                        num_planets: n,
                                        gear_ratio: (2 * nrs * npb) as f64
                                            / (ns * (npb - nps)) as f64,
                                    });
                                }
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
    /// Tooth forces \[N\]: sun–large planet, large planet–large ring, small planet–small ring.
    pub forces_n: [f64; 3],
    /// Contact ratios of the same three meshes.
    pub crs: [f64; 3],
    /// Efficiency.
    pub efficiency: f64,
    /// Face widths after the planet-bearing rule \[mm\].
    pub fw: FaceWidths,
}

/// Efficiency and MIT face widths (§7.3–§7.6) for motor torque `torque_nm`.
pub(crate) fn sizing(d: &Design, torque_nm: f64) -> Sizing {
    let (mb, ms) = (d.module_mm, d.module_small_mm);
    let (ns, npb, nps, nrb, nrs) = (d.ns, d.np, d.np_small, d.nr, d.nr_small);
    let i1 = nrb as f64 / ns as f64;
    let i2 = (nrb * nps) as f64 / (npb * nrs) as f64;

    let y_sp = mesh::y_coeff((ns + npb) as i64);
    let da_pb = mesh::tip_planet(mb, npb, y_sp);
    let sp1 = mesh::external(mb, ns, mesh::tip_sun(mb, ns, y_sp), npb, da_pb);
    let pr1 = mesh::internal(mb, npb, da_pb, nrb);
    let pr2 = mesh::internal(ms, nps, mesh::tip_full(ms, nps), nrs);
    let eta_a = mesh::eff_external(ns, npb, &sp1);
    let eta_b = mesh::eff_internal(npb, nrb, &pr1);
    let eta_c = mesh::eff_internal(nps, nrs, &pr2);
    let efficiency =
        ((1.0 + eta_a * eta_b * i1) * (1.0 - i2)) / ((1.0 + i1) * (1.0 - eta_b * eta_c * i2));

    let st = data::data().service_factor * torque_nm * 1000.0;
    let n = d.num_planets as f64;
    let f_sp = st / (n * mb * ns as f64 / 2.0);
    let f_r1 = st * (i1 + i2) / (n * mb * (nrb as f64 / 2.0) * (1.0 - i2));
    let f_r2 = -st * (1.0 + i1) / (n * ms * (nrs as f64 / 2.0) * (1.0 - i2));

    let b_sun = mesh::mit_width_m(f_sp, sp1.ratio(), ns, mb);
    let b_pb1 = b_sun;
    let b_pb2 = mesh::mit_width_m(f_r1, pr1.ratio(), npb, mb);
    let mut b_ps = mesh::mit_width_m(f_r2, pr2.ratio(), nps, ms);
    let mut b_rb = b_pb2;
    let mut b_rs = b_ps;
    let mut b_pb = b_pb1.max(b_pb2);
    let one = PLANET_BEARING_WIDTH_MM + CLEARANCE_MM / 3.0;
    if (b_pb + b_ps) * 1000.0 < 2.0 * one {
        if b_pb * 1000.0 < one {
            b_pb = one / 1000.0;
        }
        if b_ps * 1000.0 < one {
            b_ps = one / 1000.0;
        }
        b_rb = b_pb;
        b_rs = b_ps;
    }
    Sizing {
        forces_n: [f_sp, f_r1, f_r2],
        crs: [sp1.ratio(), pr1.ratio(), pr2.ratio()],
        efficiency,
        fw: FaceWidths {
            sun_mm: b_sun * 1000.0,
            planet_mm: b_pb * 1000.0,
            planet_small_mm: Some(b_ps * 1000.0),
            ring_mm: b_rb * 1000.0,
            ring_small_mm: Some(b_rs * 1000.0),
        },
    }
}

/// Part volumes \[mm³\] of the printed structure (§7.7), grouped as in the spec's breakdown.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Volumes {
    /// Carrier.
    pub carrier: f64,
    /// Motor case.
    pub case: f64,
    /// Gearbox casing: bearing holder, spacer wall, ring 1, case-mount ring, fillet.
    pub casing: [f64; 5],
    /// One planet cluster.
    pub planet: f64,
    /// Secondary carrier.
    pub secondary: f64,
    /// Small-ring bearing shaft.
    pub shaft: f64,
    /// Small (output) ring: ring, cone, disc, bearing holder, output wall, sun-bearing holder.
    pub small_ring: [f64; 6],
    /// Sun with coupler.
    pub sun: f64,
}

/// The printed-part volumes with face widths `fw`, main bearing `b` and spacer height
/// `h_spc_mm` \[mm\].
pub(crate) fn volumes(
    d: &Design,
    spec: &MotorSpec,
    fw: &FaceWidths,
    b: &Bearing,
    h_spc_mm: f64,
) -> Volumes {
    let m = d.module_mm;
    let n = d.num_planets as f64;
    let d_s = m * d.ns as f64;
    let d_p1 = m * d.np as f64;
    let d_p2 = m * d.np_small as f64;
    let d_r1 = m * d.nr as f64;
    let d_r2 = m * d.nr_small as f64;
    let d_mot = spec.diameter;
    let fw_pb = fw.planet_mm;
    let fw_ps = fw.planet_small_mm.expect("WPG has a small planet");
    let fw_rb = fw.ring_mm;
    let fw_rs = fw.ring_small_mm.expect("WPG has a small ring");

    let car_od = (d.ns + d.np) as f64 * m + 8.5 + 3.0;
    let v_car = PI * ((car_od / 2.0).powi(2) - 16.0f64.powi(2)) * 4.0
        + PI * (18.0f64.powi(2) - 16.0f64.powi(2)) * 4.5
        + PI * 4.0f64.powi(2) * (fw_pb + fw_ps + 3.0) * (3.0 * n);

    let r1_od = d_r1 + 10.0;
    let c = if r1_od < d_mot {
        5.0
    } else {
        (r1_od - d_mot) / 2.0 + 5.0
    };
    let case_id = d_mot + 2.0 * c;
    let case_od = case_id + 5.0;
    let v_case = PI * (case_od / 2.0).powi(2) * 4.0
        + PI * ((case_od / 2.0).powi(2) - (case_id / 2.0).powi(2)) * (spec.length + 5.5);

    let q = d_r2 + 10.0 + 3.0;
    let t = if b.od_mm + 16.0 > q {
        8.0
    } else {
        (q - b.od_mm - 16.0) / 2.0 + 8.0 + 1.5
    };
    let v_bhs =
        PI * (((b.od_mm + 2.0 * t) / 2.0).powi(2) - (b.od_mm / 2.0).powi(2)) * (b.width_mm + 1.5);
    let v_spc = PI * (((q + 8.0) / 2.0).powi(2) - (q / 2.0).powi(2)) * h_spc_mm;
    let v_r1 = PI * ((r1_od / 2.0).powi(2) - (d_r1 / 2.0).powi(2)) * fw_rb;
    let v_cms = PI * ((case_od / 2.0).powi(2) - ((case_od - 10.0) / 2.0).powi(2)) * 6.5;
    let v_fil = 0.5 * PI * ((case_od / 2.0).powi(2) - (r1_od / 2.0).powi(2)) * (fw_rb / 2.0);

    let v_p =
        PI * ((d_p1 / 2.0).powi(2) - 25.0) * fw_pb + PI * ((d_p2 / 2.0).powi(2) - 25.0) * fw_ps;
    let s_od = (d.ns + d.np) as f64 * m + 8.0 + 2.0 + 3.0;
    let s_id = d_s + d_p1 - 11.0;
    let v_sec = PI * ((s_od / 2.0).powi(2) - (s_id / 2.0).powi(2)) * 5.0;
    let v_sh = PI * 10.0f64.powi(2) * (b.width_mm + 4.0 + 2.0);

    let r2_od = d_r2 + 10.0;
    let v_r2 = PI * ((r2_od / 2.0).powi(2) - (d_r2 / 2.0).powi(2)) * fw_rs;
    let v_cone = 2.0 * PI * ((r2_od + car_od) / 4.0) * 7.0 * 4.0;
    let v_disc = PI * (((car_od + 8.0) / 2.0).powi(2) - ((b.id_mm - 8.0) / 2.0).powi(2)) * 4.0;
    let v_bh =
        PI * ((b.id_mm / 2.0).powi(2) - ((b.id_mm - 8.0) / 2.0).powi(2)) * (b.width_mm + 1.0);
    let v_wall = PI * ((b.id_mm - 8.0) / 2.0).powi(2) * 5.0;
    let h = b.width_mm + 4.0 - 7.0;
    let v_ssb = 0.5 * PI * (((20.0 + 2.0 * h) / 2.0).powi(2) - 10.0f64.powi(2)) * h;

    let hub = spec.output_hole_pcd + spec.output_hole_dia + 6.0;
    let v_sun = PI * (hub / 2.0).powi(2) * 4.0
        + PI * (d_s / 2.0).powi(2) * (fw_pb + fw_ps + 7.5)
        + PI * 4.0f64.powi(2) * 8.0;
    Volumes {
        carrier: v_car,
        case: v_case,
        casing: [v_bhs, v_spc, v_r1, v_cms, v_fil],
        planet: v_p,
        secondary: v_sec,
        shaft: v_sh,
        small_ring: [v_r2, v_cone, v_disc, v_bh, v_wall, v_ssb],
        sun: v_sun,
    }
}

/// Inner (carrier/small-ring) bearing: the table row with ID 20 [kg].
const INNER_BEARING_KG: f64 = 0.017;
/// Sun-shaft bearing mass [kg].
const SUN_BEARING_KG: f64 = 0.001;

/// Actuator mass \[kg\] from the part volumes (§7.7).
pub(crate) fn mass(d: &Design, spec: &MotorSpec, v: &Volumes, b: &Bearing) -> f64 {
    let n = d.num_planets as f64;
    let [v_bhs, v_spc, v_r1, v_cms, v_fil] = v.casing;
    let [v_r2, v_cone, v_disc, v_bh, v_wall, v_ssb] = v.small_ring;
    let vol = v.carrier
        + v.case
        + v_bhs
        + v_spc
        + v_r1
        + v_cms
        + v_fil
        + n * v.planet
        + v.secondary
        + v.shaft
        + v_r2
        + v_cone
        + v_disc
        + v_bh
        + v_wall
        + v_ssb
        + v.sun;
    INNER_BEARING_KG
        + b.mass_kg
        + spec.mass
        + data::PLANET_BEARING_KG * 2.0 * n
        + SUN_BEARING_KG
        + data::part_mass(vol)
}

/// Actuator axial width \[mm\] (§7.9), with the design's own small-ring face width.
pub(crate) fn width(spec: &MotorSpec, fw: &FaceWidths, b: &Bearing) -> f64 {
    let fw_rs = fw.ring_small_mm.expect("WPG has a small ring");
    fw.planet_mm
        + 1.5
        + (fw_rs + 10.5)
        + b.width_mm
        + 1.5
        + 6.5
        + 2.0
        + spec.length
        + 4.0
        + 1.5
        + 4.0
}

/// Main bearing of a design: the table pick for m·(Ns + NpB) + 5.
pub(crate) fn bearing(d: &Design) -> Bearing {
    pick_bearing(d.module_mm * (d.ns + d.np) as f64 + 5.0)
        .expect("the enumerated WPG space never needs a bearing bore above 160 mm")
}

/// The small-ring face width the spacer wall is sized with: h_spc = fw + 10.5 \[mm\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Spacer {
    /// The design's own fw_RS (consistent model; also the reference's CSV mass).
    Own,
    /// A carried-over value S \[mm\] (the reference's search state, §7.8).
    Stale(f64),
}

/// The moving parts (§7.7's shapes). With I1 = NrB/Ns and I2 = NrB·NpS/(NpB·NrS): the sun at
/// motor speed g = (1 + I1)/(1 − I2); the floating carrier (its plate, inner-bearing step and 3n
/// pins fw_PB + fw_PS + 3 long) and the secondary carrier at 1/(1 − I2); the n planet clusters
/// on the orbit (Ns + NpB)·m/2, orbiting with the carrier and turning at (1 − NrB/NpB)/(1 − I2)
/// about their own axes (the large planet rolls on the fixed large ring); and the output: the
/// small ring with its cone, disc, bearing holder, wall and sun-bearing holder, and the shaft
/// through the inner bearing, at output speed. The WPG spacer wall is part of the fixed casing.
pub(crate) fn moving_parts(d: &Design, fw: &FaceWidths, spec: &MotorSpec) -> Vec<MovingPart> {
    let m = d.module_mm;
    let (ns, npb, nps) = (d.ns as f64, d.np as f64, d.np_small as f64);
    let (nrb, nrs) = (d.nr as f64, d.nr_small as f64);
    let (d_s, d_p1, d_p2, d_r2) = (m * ns, m * npb, m * nps, m * nrs);
    let fw_pb = fw.planet_mm;
    let fw_ps = fw.planet_small_mm.expect("WPG has a small planet");
    let fw_rs = fw.ring_small_mm.expect("WPG has a small ring");
    let b = bearing(d);
    let i1 = nrb / ns;
    let i2 = nrb * nps / (npb * nrs);
    let carrier = 1.0 / (1.0 - i2);
    let orbit = (d_s + d_p1) / 2.0;
    let car_od = (d.ns + d.np) as f64 * m + 8.5 + 3.0;
    let s_od = (d.ns + d.np) as f64 * m + 8.0 + 2.0 + 3.0;
    let r2_od = d_r2 + 10.0;
    let cone_r = (r2_od + car_od) / 4.0;
    let h = b.width_mm + 4.0 - 7.0;
    vec![
        inertia::sun(spec, d_s, fw_pb + fw_ps + 7.5, (1.0 + i1) / (1.0 - i2)),
        inertia::planets(
            d.num_planets,
            &[(d_p1, fw_pb), (d_p2, fw_ps)],
            orbit,
            (1.0 - nrb / npb) * carrier,
            carrier,
        ),
        MovingPart::coaxial(
            "carrier",
            &[
                Tube::hollow(car_od / 2.0, 16.0, 4.0),
                Tube::hollow(18.0, 16.0, 4.5),
            ],
            carrier,
        ),
        inertia::pins(3 * d.num_planets, fw_pb + fw_ps + 3.0, orbit, carrier),
        MovingPart::coaxial(
            "secondary carrier",
            &[Tube::hollow(s_od / 2.0, (d_s + d_p1 - 11.0) / 2.0, 5.0)],
            carrier,
        ),
        MovingPart::coaxial(
            "small ring",
            &[
                Tube::hollow(r2_od / 2.0, d_r2 / 2.0, fw_rs),
                // The cone: a shell 4 thick and 7 high at the mean radius.
                Tube::hollow(cone_r + 2.0, cone_r - 2.0, 7.0),
                Tube::hollow((car_od + 8.0) / 2.0, (b.id_mm - 8.0) / 2.0, 4.0),
                Tube::hollow(b.id_mm / 2.0, (b.id_mm - 8.0) / 2.0, b.width_mm + 1.0),
                Tube::solid((b.id_mm - 8.0) / 2.0, 5.0),
                Tube {
                    share: 0.5,
                    ..Tube::hollow((20.0 + 2.0 * h) / 2.0, 10.0, h)
                },
            ],
            1.0,
        ),
        MovingPart::coaxial("shaft", &[Tube::solid(10.0, b.width_mm + 4.0 + 2.0)], 1.0),
    ]
}

/// Full evaluation of a design for motor `spec`, with the spacer sized as `spacer` says.
pub(crate) fn evaluate(d: &Design, spec: &MotorSpec, spacer: Spacer) -> Evaluation {
    let s = sizing(d, spec.torque_cont());
    let b = bearing(d);
    let fw_rs = match spacer {
        Spacer::Own => s.fw.ring_small_mm.expect("WPG has a small ring"),
        Spacer::Stale(v) => v,
    };
    let v = volumes(d, spec, &s.fw, &b, fw_rs + 10.5);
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
    use crate::actuators::brute_force::{sweep, sweep_scanned};
    use crate::motors::Motor;

    #[test]
    fn wpg_stale_spacer_changes_the_rows_the_spec_counts() {
        // §7.8: with the candidate's own fw_RS during the search the chosen design changes in
        // 49 of 491 U8 rows (U10 81, U12 164, MN8014 102, VT8020 82, MAD 111); with S reset
        // at every target, in 48 U8 rows.
        let changed = |motor: Motor, rule: SpacerRule| {
            let wpg = GearboxType(&Wpg);
            let reference = sweep(motor, wpg, Variant::Reference);
            let spec = motor.spec();
            let designs = feasible(spec);
            let scan = Box::new(SpacerScan::new(&designs, spec, rule));
            let other = sweep_scanned(
                motor,
                wpg,
                Variant::Reference,
                &designs,
                scan,
                std::time::Instant::now(),
            );
            assert_eq!(reference.rows.len(), other.rows.len());
            let n = reference
                .rows
                .iter()
                .zip(&other.rows)
                .filter(|(a, b)| {
                    assert_eq!(a.target, b.target);
                    a.design != b.design
                })
                .count();
            (n, reference.rows.len())
        };
        assert_eq!(changed(Motor::U8, SpacerRule::Own), (49, 491));
        assert_eq!(changed(Motor::U8, SpacerRule::StaleResetPerTarget).0, 48);
        for (motor, n) in [
            (Motor::U10, 81),
            (Motor::U12, 164),
            (Motor::MN8014, 102),
            (Motor::VT8020, 82),
            (Motor::MadM6c12, 111),
        ] {
            assert_eq!(changed(motor, SpacerRule::Own).0, n, "{motor:?}");
        }
    }

    fn close(a: f64, b: f64, tol: f64, what: &str) {
        assert!((a - b).abs() <= tol, "{what}: {a} vs {b}");
    }

    fn find(motor: Motor, m: f64, teeth: (u32, u32, u32), n: u32) -> Design {
        feasible(motor.spec())
            .into_iter()
            .find(|d| d.module_mm == m && (d.ns, d.np, d.np_small) == teeth && d.num_planets == n)
            .expect("design is feasible")
    }

    #[test]
    fn check_vector_u8_32_48_28() {
        // stage1-actuators.md §7.9.
        let spec = Motor::U8.spec();
        let d = find(Motor::U8, 0.5, (32, 48, 28), 4);
        assert_eq!((d.nr, d.nr_small), (128, 108));
        close(d.gear_ratio, 16.2, 1e-13, "GR");
        let s = sizing(&d, spec.torque_cont());
        let f = [107.42958658702936, 408.23242903071144, -515.662015617741];
        for (got, want) in s.forces_n.iter().zip(f) {
            close(*got, want, 1e-11, "force");
        }
        let cr = [1.7036478904614896, 1.9280012209291817, 1.89230309416019];
        for (got, want) in s.crs.iter().zip(cr) {
            close(*got, want, 1e-13, "contact ratio");
        }
        close(s.fw.sun_mm, 5.571735790989344, 1e-12, "fw sun");
        close(s.fw.planet_mm, 17.24713096178445, 1e-12, "fw PB");
        close(s.fw.ring_mm, 17.24713096178445, 1e-12, "fw RB");
        close(
            s.fw.planet_small_mm.unwrap(),
            24.976117552531292,
            1e-12,
            "fw PS",
        );
        close(
            s.fw.ring_small_mm.unwrap(),
            24.976117552531292,
            1e-12,
            "fw RS",
        );
        close(s.efficiency, 0.8925409206267684, 1e-14, "eta");

        let b = bearing(&d);
        assert_eq!(b.mass_kg, 0.038);
        let v = volumes(&d, spec, &s.fw, &b, s.fw.ring_small_mm.unwrap() + 10.5);
        let pm = data::part_mass;
        close(pm(v.carrier), 0.047697144421471854, 1e-14, "carrier");
        close(
            pm(v.casing.iter().sum()),
            0.12995684731197732,
            1e-14,
            "gearbox casing",
        );
        close(pm(v.case), 0.08224486368885245, 1e-14, "motor case");
        close(pm(v.planet), 0.011913310879638149, 1e-14, "planet cluster");
        close(
            pm(v.secondary),
            0.011051494636798175,
            1e-14,
            "secondary carrier",
        );
        close(pm(v.shaft), 0.005840220743023426, 1e-14, "shaft");
        close(
            pm(v.small_ring.iter().sum()),
            0.06456343670604427,
            1e-14,
            "small ring",
        );
        close(pm(v.sun), 0.019763701905249002, 1e-14, "sun");

        let own = evaluate(&d, spec, Spacer::Own);
        close(own.mass_kg, 0.712770952931969, 1e-14, "mass (own fw_RS)");
        let stale = evaluate(&d, spec, Spacer::Stale(5.0));
        close(stale.mass_kg, 0.687284151508058, 1e-14, "mass (S = 5)");
        close(own.width_mm, 107.22324851431574, 1e-12, "width");
    }
}
