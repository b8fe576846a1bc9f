//! The per-type search of stage1-actuators.md §4: for every target ratio of a sweep, the
//! lowest-cost feasible design inside the ratio window, with the reference's tie-breaking and
//! the type's scan state (WPG's carried-over spacer, §7.8).
//!
//! The feasible set is enumerated once per motor and type and then scanned for every target, in
//! enumeration order (allowed by §4: only the relative order of in-window candidates matters).

use super::gearbox::{base_cost, Design, Evaluation, GearboxType, Scan};
use super::pyfmt::{py_float, round3};
use super::variant::Variant;
use crate::motors::{Motor, MotorSpec};

/// Initial value of the running minimum cost (`MinCost = 100000`).
const INITIAL_MIN_COST: f64 = 100000.0;

/// Ratio penalty K_g of the search cost: the type's reference value (10/10/1 for SSPG, CPG,
/// WPG), or 1 for every type in the paper variant.
pub(crate) fn ratio_penalty(g: GearboxType, variant: Variant) -> f64 {
    match variant {
        Variant::Reference => g.reference_ratio_penalty(),
        Variant::Paper => 1.0,
    }
}

/// Last target of the per-type sweep: the type's reference value (SSPG 7.2, CPG 18.0, WPG 60);
/// 60 for every type in the paper variant, so that each type competes over the whole selection
/// grid.
pub(crate) fn sweep_max(g: GearboxType, variant: Variant) -> f64 {
    match variant {
        Variant::Reference => g.reference_sweep_max(),
        Variant::Paper => 60.0,
    }
}

/// The sweep targets r₀ = 4.0, r_{k+1} = r_k + 0.1 by repeated f64 addition, while r ≤ `max`
/// (\[FP\], §4).
pub(crate) fn sweep_targets(max: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let mut r = 4.0f64;
    while r <= max {
        out.push(r);
        r += 0.1;
    }
    out
}

/// One per-type result row (one target of a sweep), §8.
#[derive(Debug, Clone, PartialEq)]
pub struct TypeRow {
    /// The sweep target r that produced the row.
    pub target: f64,
    /// Number of accepted improvements for this target.
    pub iter: u32,
    /// The winning design.
    pub design: Design,
    /// Its evaluation with its own face widths (the CSV's self-consistent mass and width).
    pub eval: Evaluation,
    /// The recorded `Cost`: SSPG/CPG the search cost (with K_g·|GR − r|); reference WPG
    /// 0.33·M − 0.67·η without a ratio term; paper variant the search cost for every type.
    pub cost: f64,
}

impl TypeRow {
    /// `mass` column: round(M, 3) \[kg\].
    pub(crate) fn mass_rounded(&self) -> f64 {
        round3(self.eval.mass_kg)
    }
    /// `eff` column: round(η, 3).
    pub(crate) fn eff_rounded(&self) -> f64 {
        round3(self.eval.efficiency)
    }
    /// `peakTorque` column: round(T·GR, 3) [N·m] (efficiency not applied).
    pub(crate) fn peak_torque(&self, spec: &MotorSpec) -> f64 {
        round3(spec.torque_cont() * self.design.gear_ratio)
    }
    /// `Torque_Density` column [N·m/kg]: peakTorque/mass from the rounded columns, the quotient
    /// rounded to 3 decimals for CPG and WPG but not for SSPG.
    pub(crate) fn torque_density(&self, spec: &MotorSpec) -> f64 {
        let q = self.peak_torque(spec) / self.mass_rounded();
        if self.design.gearbox.rounds_torque_density() {
            round3(q)
        } else {
            q
        }
    }
}

/// The result of one motor × type sweep.
#[derive(Debug, Clone)]
pub struct TypeSweep {
    /// Motor.
    pub motor: Motor,
    /// Gearbox type.
    pub gearbox: GearboxType,
    /// Size of the feasible set (all constraints passed, before any ratio window).
    pub feasible_count: usize,
    /// Smallest and largest gear ratio of the feasible set.
    pub feasible_ratio_range: Option<(f64, f64)>,
    /// Number of evaluated designs (in-window feasible candidates) over the sweep.
    pub evaluated: usize,
    /// One row per target that has a design, in sweep order.
    pub rows: Vec<TypeRow>,
    /// Wall time of the sweep (enumeration, evaluation, scan) \[s\]; for reports only.
    pub elapsed_s: f64,
}

/// Run the sweep of one type for one motor (§4), reproducing the reference in
/// [`Variant::Reference`].
pub(crate) fn sweep(motor: Motor, g: GearboxType, variant: Variant) -> TypeSweep {
    let start = std::time::Instant::now();
    let spec = motor.spec();
    let designs = g.feasible(spec);
    let scan = g.scan(&designs, spec, variant);
    sweep_scanned(motor, g, variant, &designs, scan, start)
}

/// [`sweep`] over the feasible designs `designs` of `g` with the scan `scan` (a test may pass
/// another scan rule); `start` is when the sweep began.
pub(crate) fn sweep_scanned(
    motor: Motor,
    g: GearboxType,
    variant: Variant,
    designs: &[Design],
    mut scan: Box<dyn Scan + '_>,
    start: std::time::Instant,
) -> TypeSweep {
    let feasible_ratio_range =
        designs
            .iter()
            .map(|d| d.gear_ratio)
            .fold(None, |acc, r| match acc {
                None => Some((r, r)),
                Some((lo, hi)) => Some((f64::min(lo, r), f64::max(hi, r))),
            });
    let w = g.window_width();
    let k = ratio_penalty(g, variant);
    let mut evaluated = 0usize;
    let mut rows = Vec::new();
    for r in sweep_targets(sweep_max(g, variant)) {
        // [FP] lo = r − W/2, hi = lo + W.
        let lo = r - w / 2.0;
        let hi = lo + w;
        scan.new_target();
        let mut min_cost = INITIAL_MIN_COST;
        let mut best: Option<usize> = None;
        let mut iter = 0u32;
        for (i, d) in designs.iter().enumerate() {
            let gr = d.gear_ratio;
            if !(lo <= gr && gr <= hi) {
                continue;
            }
            evaluated += 1;
            let penalty = k * ((gr - r) * (gr - r)).sqrt();
            let cost = scan.base_cost(i) + penalty;
            let accept = if g.accepts_ties() {
                cost <= min_cost
            } else {
                cost < min_cost
            };
            if accept {
                min_cost = cost;
                best = Some(i);
                iter += 1;
                scan.accepted(i);
            }
        }
        if let Some(i) = best {
            let d = designs[i];
            let eval = scan.evaluation(i);
            let mut cost = base_cost(eval.mass_kg, eval.efficiency);
            if g.records_ratio_penalty(variant) {
                cost += k * ((d.gear_ratio - r) * (d.gear_ratio - r)).sqrt();
            }
            rows.push(TypeRow {
                target: r,
                iter,
                design: d,
                eval,
                cost,
            });
        }
    }
    TypeSweep {
        motor,
        gearbox: g,
        feasible_count: designs.len(),
        feasible_ratio_range,
        evaluated,
        rows,
        elapsed_s: start.elapsed().as_secs_f64(),
    }
}

/// The column names of the per-type CSV (§8 names, with a leading `target`): the common ones
/// around the type's own ([`super::Gearbox::csv_columns`]).
pub fn csv_header(g: GearboxType) -> Vec<&'static str> {
    let mut h = vec!["target", "iter", "gearRatio"];
    h.extend(g.csv_columns());
    h.extend([
        "mass",
        "eff",
        "peakTorque",
        "Cost",
        "Torque_Density",
        "Outer_Bearing_mass",
        "Actuator_width",
    ]);
    h
}

/// The fields of one per-type row, formatted as the reference prints them (Python `repr`;
/// face widths, mass, efficiency and peak torque rounded to 3 decimals), in [`csv_header`]
/// order.
pub fn csv_fields(row: &TypeRow, spec: &MotorSpec) -> Vec<String> {
    let d = &row.design;
    let f = py_float;
    let mut out = vec![f(row.target), row.iter.to_string(), f(d.gear_ratio)];
    out.extend(d.gearbox.csv_values(d, &row.eval.face_widths));
    out.extend([
        f(row.mass_rounded()),
        f(row.eff_rounded()),
        f(row.peak_torque(spec)),
        f(row.cost),
        f(row.torque_density(spec)),
        f(row.eval.bearing.mass_kg),
        f(row.eval.width_mm),
    ]);
    out
}

/// The per-type CSV (plain comma-separated, header line first).
pub(crate) fn per_type_csv(sweep: &TypeSweep) -> String {
    let spec = sweep.motor.spec();
    let header = csv_header(sweep.gearbox)
        .iter()
        .map(|h| h.to_string())
        .collect();
    let rows = sweep.rows.iter().map(|row| csv_fields(row, spec));
    crate::fsutil::csv_text(std::iter::once(header).chain(rows))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (motor, SSPG, CPG, WPG) per row of the spec's tables.
    type PerType<T> = [(Motor, T, T, T); 6];

    fn for_each_type<T: Copy>(rows: &PerType<T>, check: impl Fn(Motor, GearboxType, T)) {
        for &(motor, s, c, w) in rows {
            check(motor, GearboxType::SSPG, s);
            check(motor, GearboxType::CPG, c);
            check(motor, GearboxType::WPG, w);
        }
    }

    #[test]
    fn feasible_set_sizes() {
        // §8 checksums.
        let rows: PerType<usize> = [
            (Motor::U8, 1628, 40607, 1535),
            (Motor::U10, 1628, 40607, 1535),
            (Motor::U12, 5585, 128019, 6331),
            (Motor::MN8014, 1749, 43230, 1608),
            (Motor::VT8020, 1969, 48195, 1857),
            (Motor::MadM6c12, 2087, 51382, 2050),
        ];
        for_each_type(&rows, |motor, g, n| {
            assert_eq!(g.feasible(motor.spec()).len(), n, "{motor} {g}");
        });
    }

    #[test]
    fn max_diameter_per_motor() {
        // §2, printed to 0.1 mm (±0.05): SSPG and WPG D = f·d_mot − 2·5, CPG D = f·d_mot.
        let rows: PerType<f64> = [
            (Motor::U8, 76.8, 86.8, 76.8),
            (Motor::U10, 76.8, 86.8, 76.8),
            (Motor::U12, 96.8, 106.8, 96.8),
            (Motor::MN8014, 77.8, 87.8, 77.8),
            (Motor::VT8020, 79.4, 89.4, 79.4),
            (Motor::MadM6c12, 80.0, 90.0, 80.0),
        ];
        for_each_type(&rows, |motor, g, d| {
            let spec = motor.spec();
            let got = g.max_diameter(spec);
            assert!((got - d).abs() <= 0.05, "{motor} {g}: {got} vs {d}");
        });
        // [FP] 86.8 − 10 is exactly the double nearest 76.8.
        assert_eq!(GearboxType::SSPG.max_diameter(Motor::U8.spec()), 76.8);
        assert_eq!(GearboxType::WPG.max_diameter(Motor::U8.spec()), 76.8);
    }

    #[test]
    fn sweep_targets_are_accumulated() {
        let t = sweep_targets(60.0);
        assert_eq!(t[2], 4.199999999999999);
        assert_eq!(t[20], 5.999999999999993);
        assert_eq!(t[140], 17.999999999999986);
        assert_eq!(t.len(), 560);
        // The spec prints the last WPG target as 59.9000000000006 (rounded); its repr is this.
        assert_eq!(*t.last().unwrap(), 59.90000000000058);
        assert_eq!(t.last().unwrap() + 0.1, 60.00000000000058);
        assert_eq!(sweep_targets(7.2).len(), 33);
        assert_eq!(sweep_targets(18.0).len(), 141);
    }

    /// Compare a row with a §10.1 acceptance row (header order, without `target`): integers
    /// and rounded columns exactly as printed, full-precision floats within 4.4e-16 (the spec: what an exact port achieves).
    fn check_row(sweep: &TypeSweep, csv_line: usize, expected: &str) {
        let spec = sweep.motor.spec();
        let row = &sweep.rows[csv_line - 2];
        let got = csv_fields(row, spec);
        let header = csv_header(sweep.gearbox);
        let exp: Vec<&str> = expected.split('|').map(str::trim).collect();
        assert_eq!(
            exp.len(),
            got.len() - 1,
            "{} {}",
            sweep.motor,
            sweep.gearbox
        );
        for (k, e) in exp.iter().enumerate() {
            let name = header[k + 1];
            let g = &got[k + 1];
            let full_precision = matches!(name, "Cost" | "Actuator_width")
                || (name == "Torque_Density" && sweep.gearbox == GearboxType::SSPG);
            let ctx = format!("{} {} line {csv_line} {name}", sweep.motor, sweep.gearbox);
            if full_precision {
                let (gv, ev): (f64, f64) = (g.parse().unwrap(), e.parse().unwrap());
                assert!((gv - ev).abs() <= 4.4e-16, "{ctx}: {g} vs {e}");
            } else {
                assert_eq!(g, e, "{ctx}");
            }
        }
    }

    #[test]
    fn sspg_acceptance_rows() {
        let u10 = sweep(Motor::U10, GearboxType::SSPG, Variant::Reference);
        check_row(&u10, 21, "3 | 6.0 | 0.6 | 22 | 44 | 110 | 3 | 12.927 | 12.927 | 12.927 | 0.853 | 0.952 | 20.626 | -0.3562969814254954 | 24.180539273153578 | 0.05 | 83.92674430140485");
        let mn = sweep(Motor::MN8014, GearboxType::SSPG, Variant::Reference);
        check_row(&mn, 2, "3 | 4.0 | 0.5 | 39 | 39 | 117 | 3 | 12.6 | 12.6 | 12.6 | 0.739 | 0.962 | 19.863 | -0.4006232460682331 | 26.878213802435724 | 0.05 | 72.10043432926071");
        let u8 = sweep(Motor::U8, GearboxType::SSPG, Variant::Reference);
        check_row(&u8, 2, "1 | 4.0 | 0.5 | 30 | 30 | 90 | 3 | 8.325 | 8.325 | 8.325 | 0.524 | 0.952 | 9.167 | -0.4649708105403494 | 17.494274809160306 | 0.031 | 62.82495303825304");
        check_row(&u8, 3, "6 | 4.1 | 0.6 | 40 | 42 | 124 | 4 | 2.922 | 8.0 | 8.0 | 0.633 | 0.964 | 9.397 | -0.4367192566342315 | 14.845181674565561 | 0.103 | 65.5");
        check_row(&u8, 30, "2 | 7.0 | 0.7 | 18 | 45 | 108 | 3 | 8.328 | 8.328 | 8.328 | 0.587 | 0.946 | 16.043 | -0.4402779875531576 | 27.330494037478704 | 0.081 | 64.82783543630066");
        // §8: row counts and the gaps at 5.9 and 6.1.
        assert_eq!(u8.rows.len(), 29);
        assert_eq!(u10.rows.len(), 29);
        assert_eq!(mn.rows.len(), 31);
        let targets: Vec<f64> = u8
            .rows
            .iter()
            .map(|r| (r.target * 10.0).round() / 10.0)
            .collect();
        assert!(!targets.contains(&5.9) && !targets.contains(&6.1) && targets.contains(&6.0));
        assert_eq!(*targets.last().unwrap(), 7.0);
    }

    #[test]
    fn cpg_acceptance_rows() {
        let u8 = sweep(Motor::U8, GearboxType::CPG, Variant::Reference);
        check_row(&u8, 2, "9 | 4.0 | 0.5 | 0.5 | 30 | 40 | 56 | 126 | 3 | 8.177 | 8.177 | 4.497 | 4.497 | 0.523 | 0.963 | 9.167 | -0.47284957103661107 | 17.528 | 0.038 | 68.6746804325521");
        check_row(&u8, 62, "4 | 10.0 | 0.5 | 0.5 | 24 | 56 | 28 | 108 | 3 | 10.876 | 10.876 | 18.535 | 18.535 | 0.64 | 0.943 | 22.918 | -0.4203890611152458 | 35.809 | 0.05 | 85.41177957468119");
        check_row(&u8, 129, "2 | 16.724137931034484 | 0.5 | 0.5 | 21 | 76 | 29 | 126 | 3 | 12.89 | 12.89 | 27.628 | 27.628 | 0.813 | 0.939 | 38.329 | -0.11975699083634728 | 47.145 | 0.103 | 99.51825569698838");
        assert_eq!(u8.rows.len(), 133);
        // The largest U8 CPG ratio appears 6 times (§8).
        let top = u8
            .rows
            .iter()
            .filter(|r| r.design.gear_ratio == 16.724137931034484)
            .count();
        assert_eq!(top, 6);
    }

    #[test]
    fn wpg_acceptance_rows() {
        let u8 = sweep(Motor::U8, GearboxType::WPG, Variant::Reference);
        check_row(&u8, 2, "1 | 11.314285714285715 | 0.5 | 0.5 | 56 | 48 | 28 | 152 | 132 | 4 | 2.797 | 9.918 | 14.405 | 9.918 | 14.405 | 0.757 | 0.903 | 25.93 | -0.35510822350246546 | 34.254 | 0.103 | 92.32338113475015");
        check_row(&u8, 55, "3 | 16.2 | 0.5 | 0.5 | 32 | 48 | 28 | 128 | 108 | 4 | 5.572 | 17.247 | 24.976 | 17.247 | 24.976 | 0.713 | 0.893 | 37.128 | -0.36278800235238506 | 52.073 | 0.038 | 107.22324851431574");
        check_row(&u8, 62, "3 | 16.88888888888889 | 0.5 | 0.5 | 36 | 48 | 30 | 132 | 114 | 3 | 6.369 | 23.339 | 32.217 | 23.339 | 32.217 | 0.78 | 0.887 | 38.706 | -0.3368567269708379 | 49.623 | 0.05 | 120.55620960716509");
        check_row(&u8, 93, "5 | 20.0 | 0.5 | 0.5 | 44 | 44 | 32 | 132 | 120 | 4 | 3.731 | 21.289 | 26.683 | 21.289 | 26.683 | 0.786 | 0.852 | 45.837 | -0.31190394415420697 | 58.317 | 0.05 | 112.97196629942592");
        check_row(&u8, 143, "5 | 25.0 | 0.5 | 0.5 | 24 | 60 | 36 | 144 | 120 | 3 | 10.841 | 31.349 | 42.92 | 31.349 | 42.92 | 0.902 | 0.898 | 57.296 | -0.30413301288671335 | 63.521 | 0.05 | 139.2692867071487");
        assert_eq!(u8.rows.len(), 491);
        assert_eq!(u8.rows.last().unwrap().design.gear_ratio, 59.63636363636363);
        let mad = sweep(Motor::MadM6c12, GearboxType::WPG, Variant::Reference);
        check_row(&mad, 115, "7 | 21.357142857142858 | 0.6 | 0.6 | 28 | 46 | 30 | 120 | 104 | 4 | 4.663 | 17.295 | 23.277 | 17.295 | 23.277 | 0.769 | 0.871 | 49.219 | -0.3300559083974611 | 64.004 | 0.05 | 106.07199083903643");
        assert_eq!(mad.rows.len(), 499);
    }

    #[test]
    fn row_counts_and_evaluated_designs_match_the_reference() {
        // §8: rows per shipped file (first sweep only) and evaluated designs per sweep.
        use Motor::*;
        let (sspg, cpg, wpg) = (GearboxType::SSPG, GearboxType::CPG, GearboxType::WPG);
        let cases = [
            (U8, sspg, 29, 466),
            (U8, cpg, 133, 127593),
            (U8, wpg, 491, 11642),
            (U12, sspg, 31, 1396),
            (MN8014, sspg, 31, 496),
            (VT8020, sspg, 31, 552),
            (MadM6c12, sspg, 31, 579),
            (U10, cpg, 133, 127593),
            (U12, cpg, 141, 375972),
            (MN8014, cpg, 141, 135267),
            (VT8020, cpg, 141, 149359),
            (MadM6c12, cpg, 141, 158284),
            (U10, wpg, 491, 11642),
            (U12, wpg, 522, 51121),
            (MN8014, wpg, 491, 12180),
            (VT8020, wpg, 496, 14197),
            (MadM6c12, wpg, 499, 15772),
        ];
        for (motor, g, rows, evaluated) in cases {
            let s = sweep(motor, g, Variant::Reference);
            assert_eq!(s.rows.len(), rows, "{motor} {g} rows");
            assert_eq!(s.evaluated, evaluated, "{motor} {g} evaluated");
        }
    }

    #[test]
    fn first_and_last_wpg_targets() {
        // §8: WPG rows cover targets 10.9–59.9 for U8, U10 and MN8014, and start at 7.8 (U12),
        // 10.4 (VT8020) and 10.1 (MAD); targets printed to 0.1 (±0.005).
        for (motor, first) in [
            (Motor::U8, 10.9),
            (Motor::U10, 10.9),
            (Motor::MN8014, 10.9),
            (Motor::U12, 7.8),
            (Motor::VT8020, 10.4),
            (Motor::MadM6c12, 10.1),
        ] {
            let s = sweep(motor, GearboxType::WPG, Variant::Reference);
            let t0 = s.rows[0].target;
            assert!((t0 - first).abs() < 0.005, "{motor}: first target {t0}");
            let t1 = s.rows.last().unwrap().target;
            assert!((t1 - 59.9).abs() < 0.005, "{motor}: last target {t1}");
        }
    }

    #[test]
    fn u8_cpg_planets_modules_and_repeated_top_ratio() {
        let u8 = sweep(Motor::U8, GearboxType::CPG, Variant::Reference);
        // §10.3: U8 CPG always uses n = 3 and m ∈ {0.5, 0.6}.
        for r in &u8.rows {
            let d = &r.design;
            assert_eq!(d.num_planets, 3, "target {}", r.target);
            assert!(
                d.module_mm == 0.5 || d.module_mm == 0.6,
                "target {}: m {}",
                r.target,
                d.module_mm
            );
        }
        // §8: GR 16.724137931034484 appears 6 times, on consecutive targets, with Cost
        // −0.1198 … 4.397 (printed to 4 and 3 decimals), rising with every step and by
        // 10 × 0.1 per step once the target is above the ratio.
        let top: Vec<&TypeRow> = u8
            .rows
            .iter()
            .filter(|r| r.design.gear_ratio == 16.724137931034484)
            .collect();
        assert_eq!(top.len(), 6);
        assert!((top[0].cost - -0.1198).abs() < 5e-5, "{}", top[0].cost);
        assert!((top[5].cost - 4.397).abs() < 5e-4, "{}", top[5].cost);
        for w in top.windows(2) {
            assert!((w[1].target - w[0].target - 0.1).abs() < 1e-9);
            assert!(w[1].cost > w[0].cost);
            if w[0].target > w[0].design.gear_ratio {
                assert!((w[1].cost - w[0].cost - 1.0).abs() < 1e-9);
            }
        }
    }
}
