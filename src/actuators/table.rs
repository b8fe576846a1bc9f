//! The selection table of stage1-actuators.md §9 (best gearbox per target ratio and motor), its
//! cache under `results/`, and the Stage-2 lookup of stage2-jump.md §4.3.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::brute_force::{self, TypeRow, TypeSweep};
use super::error::Stage1Error;
use super::gearbox::GearboxType;
use super::variant::{Selection, Variant};
use crate::error::ConfigError;
use crate::motors::Motor;

/// Largest accepted |actual − target| of a candidate row (`MAX_RATIO_ERROR`).
pub(crate) const MAX_RATIO_ERROR: f64 = 0.1;

/// The selection grid: targets t_k = round(min + k·step, 1 decimal), k = 0, 1, … while
/// min + k·step ≤ max (up to a relative 1e-9 of the step).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TargetGrid {
    /// First target ratio [-].
    pub min: f64,
    /// Last target ratio [-].
    pub max: f64,
    /// Step [-], at least 0.1 (targets are rounded to 0.1).
    pub step: f64,
}

impl Default for TargetGrid {
    /// 4.0–35.0 step 0.1: `np.round(np.arange(4, 35.1, 0.1), 1)` of the reference.
    fn default() -> Self {
        TargetGrid {
            min: 4.0,
            max: 35.0,
            step: 0.1,
        }
    }
}

impl TargetGrid {
    /// Check the grid; the error names the offending value.
    pub fn validate(&self) -> Result<(), Stage1Error> {
        let bad = |key, problem: String| {
            Err(Stage1Error::InvalidGrid(ConfigError::new(key, "", problem)))
        };
        if !self.min.is_finite() || self.min <= 0.0 {
            return bad(
                "gr_min",
                format!("must be a positive number, got {}", self.min),
            );
        }
        if !self.max.is_finite() || self.max > 1000.0 {
            return bad(
                "gr_max",
                format!("must be a number up to 1000, got {}", self.max),
            );
        }
        if self.min > self.max {
            return bad(
                "gr_min",
                format!(
                    "({}) must not be larger than {{gr_max}} ({})",
                    self.min, self.max
                ),
            );
        }
        if !self.step.is_finite() || self.step < 0.1 - 1e-12 {
            return bad(
                "gr_step",
                format!(
                    "must be a number of at least 0.1 (targets are rounded to 0.1), got {}",
                    self.step
                ),
            );
        }
        Ok(())
    }

    /// The target ratios (call [`TargetGrid::validate`] first). Rounding to 0.1 can make two
    /// neighbours equal (e.g. min 4.05); such duplicates are dropped.
    pub(crate) fn targets(&self) -> Vec<f64> {
        let n = ((self.max - self.min) / self.step + 1e-9).floor() as usize;
        let mut t: Vec<f64> = (0..=n)
            .map(|k| ((self.min + k as f64 * self.step) * 10.0).round_ties_even() / 10.0)
            .collect();
        t.dedup();
        t
    }
}

/// One row of `actuator_table.csv`: the selected gearbox for one motor and target ratio.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TableRow {
    /// Motor.
    pub motor: Motor,
    /// Target ratio t of the selection grid [-].
    pub target_ratio: f64,
    /// Gear ratio of the selected design [-].
    pub actual_ratio: f64,
    /// Gearbox type.
    pub gearbox: GearboxType,
    /// Actuator mass (motor + gearbox) \[kg\], rounded to 3 decimals as the published table prints it.
    pub mass_kg: f64,
    /// Gearbox efficiency [-], rounded to 3 decimals as the published table prints it.
    pub efficiency: f64,
    /// Motor continuous torque T = I_cont/(Kv·2π/60) [N·m].
    pub motor_torque_nm: f64,
    /// Actuator torque limit η·T·t [N·m] (rounded η, target ratio t).
    pub torque_limit_nm: f64,
    /// Recorded cost of the per-type row (§8; it ranks the candidates).
    pub cost: f64,
    /// |actual_ratio − target_ratio| [-].
    pub ratio_error: f64,
    /// Module of the sun/large stage \[mm\] (SSPG: the module).
    pub module_mm: f64,
    /// Module of the small stage \[mm\] (equal to `module_mm` in every feasible design).
    pub module_small_mm: f64,
    /// Sun teeth.
    pub ns: u32,
    /// Planet teeth (SSPG) or large-planet teeth (CPG, WPG).
    pub np: u32,
    /// Small-planet teeth (CPG, WPG).
    pub np_small: Option<u32>,
    /// Ring teeth (SSPG, CPG) or large fixed ring teeth (WPG).
    pub nr: u32,
    /// Small output ring teeth (WPG).
    pub nr_small: Option<u32>,
    /// Number of planets.
    pub num_planets: u32,
    /// Unrounded actuator mass \[kg\].
    pub mass_kg_unrounded: f64,
    /// Unrounded efficiency [-].
    pub efficiency_unrounded: f64,
    /// The per-type sweep target that produced the row [-].
    pub sweep_target: f64,
    /// Output speed at no load on the rated voltage, V/(Kt·t) [rad/s] (docs/motors.md).
    pub no_load_speed_radps: f64,
    /// Output torque at stall on the rated voltage, η·t·Kt·V/R [N·m]: the voltage's limit at
    /// standstill (at a current V/R far beyond the continuous one; the torque limit is that).
    pub stall_torque_nm: f64,
    /// The motor rotor's own moment of inertia J_rotor [kg·m²] (`models/motors.toml`).
    pub rotor_inertia_kgm2: f64,
    /// The rotor's inertia reflected to the output, J_rotor·t² [kg·m²] (target ratio t, as the
    /// motor model turns the rotor at t times the hip).
    pub rotor_reflected_kgm2: f64,
    /// The gearbox's moving parts reflected to the output [kg·m²], through the design's own
    /// speed ratios ([`super::Gearbox::moving_parts`]).
    pub gearbox_reflected_kgm2: f64,
    /// The actuator's inertia at the output, rotor plus gearbox [kg·m²]: the hip joint's
    /// `armature` in the strict physics.
    pub reflected_inertia_kgm2: f64,
}

impl TableRow {
    fn new(motor: Motor, t: f64, row: &TypeRow) -> TableRow {
        let d = &row.design;
        let spec = motor.spec();
        let torque = spec.torque_cont();
        let eff = row.eff_rounded();
        let opt = |v: u32| (v != 0).then_some(v);
        let parts = d.gearbox.moving_parts(d, &row.eval.face_widths, spec);
        let gearbox_reflected = super::inertia::reflected_kgm2(&parts);
        let rotor_reflected = spec.rotor_inertia * t * t;
        TableRow {
            motor,
            target_ratio: t,
            actual_ratio: d.gear_ratio,
            gearbox: d.gearbox,
            mass_kg: row.mass_rounded(),
            efficiency: eff,
            motor_torque_nm: torque,
            torque_limit_nm: eff * torque * t,
            cost: row.cost,
            ratio_error: (d.gear_ratio - t).abs(),
            module_mm: d.module_mm,
            module_small_mm: d.module_small_mm,
            ns: d.ns,
            np: d.np,
            np_small: opt(d.np_small),
            nr: d.nr,
            nr_small: opt(d.nr_small),
            num_planets: d.num_planets,
            mass_kg_unrounded: row.eval.mass_kg,
            efficiency_unrounded: row.eval.efficiency,
            sweep_target: row.target,
            no_load_speed_radps: spec.rated_voltage / (spec.kt() * t),
            stall_torque_nm: eff * t * spec.kt() * spec.rated_voltage / spec.resistance,
            rotor_inertia_kgm2: spec.rotor_inertia,
            rotor_reflected_kgm2: rotor_reflected,
            gearbox_reflected_kgm2: gearbox_reflected,
            reflected_inertia_kgm2: rotor_reflected + gearbox_reflected,
        }
    }
}

/// The first row (file order) minimising |GR − t|, if its error is ≤ [`MAX_RATIO_ERROR`].
fn nearest(rows: &[TypeRow], t: f64) -> Option<&TypeRow> {
    let mut best: Option<(&TypeRow, f64)> = None;
    for r in rows {
        let e = (r.design.gear_ratio - t).abs();
        if best.is_none_or(|(_, be)| e < be) {
            best = Some((r, e));
        }
    }
    best.filter(|(_, e)| *e <= MAX_RATIO_ERROR).map(|(r, _)| r)
}

/// The lowest-cost row (the first one on a tie).
fn lowest<'a>(rows: impl Iterator<Item = &'a TypeRow>) -> Option<&'a TypeRow> {
    let mut best: Option<&TypeRow> = None;
    for c in rows {
        if best.is_none_or(|b| c.cost < b.cost) {
            best = Some(c);
        }
    }
    best
}

/// The selection for one motor (§9). `sweeps` are this motor's sweeps in type order.
pub(crate) fn select_motor(
    motor: Motor,
    sweeps: &[&TypeSweep],
    targets: &[f64],
    selection: Selection,
) -> Vec<TableRow> {
    let mut out = Vec::new();
    for &t in targets {
        let cands: Vec<&TypeRow> = sweeps.iter().filter_map(|s| nearest(&s.rows, t)).collect();
        let pick = match selection {
            Selection::MinCost => lowest(cands.iter().copied()),
            Selection::Reference => {
                // The published rule: the lowest cost among the main types, a fallback type
                // (WPG) only when none of them has a row.
                let fallback = |c: &&TypeRow| c.design.gearbox.selection_fallback();
                lowest(cands.iter().copied().filter(|c| !fallback(c)))
                    .or_else(|| lowest(cands.iter().copied().filter(fallback)))
            }
        };
        if let Some(row) = pick {
            out.push(TableRow::new(motor, t, row));
        }
    }
    out
}

/// What to build: motors, gearbox types, selection grid, rules.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BuildConfig {
    /// Motors, in output order.
    pub motors: Vec<Motor>,
    /// Gearbox types taking part (in SSPG, CPG, WPG order).
    pub gearboxes: Vec<GearboxType>,
    /// Selection grid.
    pub grid: TargetGrid,
    /// Selection rule.
    pub selection: Selection,
    /// Model variant.
    pub variant: Variant,
}

impl BuildConfig {
    /// All six motors, all three types, the default grid.
    pub fn all(selection: Selection, variant: Variant) -> BuildConfig {
        BuildConfig {
            motors: Motor::ALL.to_vec(),
            gearboxes: GearboxType::all(),
            grid: TargetGrid::default(),
            selection,
            variant,
        }
    }
}

/// Run every motor × type sweep of `cfg` in parallel (results in motor-major, type order, the
/// same for any thread count); `progress` is called once per finished sweep.
pub(crate) fn run_sweeps(
    cfg: &BuildConfig,
    progress: &(dyn Fn(&TypeSweep) + Sync),
) -> Vec<TypeSweep> {
    let jobs: Vec<(Motor, GearboxType)> = cfg
        .motors
        .iter()
        .flat_map(|&m| cfg.gearboxes.iter().map(move |&g| (m, g)))
        .collect();
    jobs.par_iter()
        .map(|&(m, g)| {
            let s = brute_force::sweep(m, g, cfg.variant);
            progress(&s);
            s
        })
        .collect()
}

/// The selection rows of every motor of `cfg` from its sweeps (motor order, then target order).
pub(crate) fn select_all(cfg: &BuildConfig, sweeps: &[TypeSweep]) -> Vec<TableRow> {
    let targets = cfg.grid.targets();
    cfg.motors
        .iter()
        .flat_map(|&m| {
            let mine: Vec<&TypeSweep> = sweeps.iter().filter(|s| s.motor == m).collect();
            select_motor(m, &mine, &targets, cfg.selection)
        })
        .collect()
}

/// The gear-ratio → actuator table, with per-motor row ranges for a cheap lookup.
#[derive(Debug, Clone, PartialEq)]
pub struct ActuatorTable {
    rows: Vec<TableRow>,
    /// Per motor (index order) the indices of its rows, in file order.
    by_motor: [Vec<usize>; 6],
}

impl ActuatorTable {
    /// A table from rows in file order.
    pub(crate) fn from_rows(rows: Vec<TableRow>) -> ActuatorTable {
        let mut by_motor: [Vec<usize>; 6] = Default::default();
        for (i, r) in rows.iter().enumerate() {
            by_motor[r.motor.index() - 1].push(i);
        }
        ActuatorTable { rows, by_motor }
    }

    /// Build the table (all six motors, all three types, grid 4.0–35.0 step 0.1) in memory.
    pub fn build(selection: Selection, variant: Variant) -> Result<ActuatorTable, Stage1Error> {
        let cfg = BuildConfig::all(selection, variant);
        cfg.grid.validate()?;
        let sweeps = run_sweeps(&cfg, &|_| {});
        Ok(ActuatorTable::from_rows(select_all(&cfg, &sweeps)))
    }

    /// Load from the cache under `cache_dir` (e.g. `results/cache`) if it is valid for these
    /// inputs and this program version, else build and write the cache atomically (a temporary
    /// file renamed into place, so concurrent processes never see a partial file; the last
    /// writer wins with identical content).
    ///
    /// The cache only saves the build time, so a cache that cannot be written (read-only working
    /// directory, full disk) does not fail the call: the table is returned with the write error
    /// as [`CacheStatus::NotWritten`], for the caller to report as a warning.
    pub fn load_or_build(
        cache_dir: &Path,
        selection: Selection,
        variant: Variant,
    ) -> Result<(ActuatorTable, CacheStatus), Stage1Error> {
        static LOCK: Mutex<()> = Mutex::new(());
        let _guard = LOCK.lock().unwrap_or_else(|e| e.into_inner());
        let path = cache_path(cache_dir, selection, variant);
        let key = fingerprint(selection, variant);
        if let Ok(text) = std::fs::read_to_string(&path) {
            if let Ok(file) = serde_json::from_str::<CacheFile>(&text) {
                if file.fingerprint == key {
                    return Ok((ActuatorTable::from_rows(file.rows), CacheStatus::Loaded));
                }
            }
        }
        let table = ActuatorTable::build(selection, variant)?;
        let file = CacheFile {
            fingerprint: key,
            selection,
            variant,
            rows: table.rows.clone(),
        };
        let text =
            serde_json::to_string(&file).map_err(|e| Stage1Error::Serialize(e.to_string()))?;
        let written = std::fs::create_dir_all(cache_dir)
            .and_then(|()| crate::fsutil::write_atomic_str(&path, &text));
        let status = match written {
            Ok(()) => CacheStatus::Written,
            Err(source) => CacheStatus::NotWritten(Stage1Error::Write { path, source }),
        };
        Ok((table, status))
    }

    /// [`load_or_build`](Self::load_or_build) under [`DEFAULT_CACHE_DIR`] (relative to
    /// the working directory), the cache the command line and the Python module share. A cache
    /// that could not be written is a warning on stderr (`fivebar: warning: …`), not an error;
    /// a table that cannot be built is one, worded for the user.
    pub fn cached(
        selection: Selection,
        variant: Variant,
    ) -> anyhow::Result<std::sync::Arc<ActuatorTable>> {
        use anyhow::Context;
        let dir = Path::new(DEFAULT_CACHE_DIR);
        let (table, status) = Self::load_or_build(dir, selection, variant)
            .context("cannot build the Stage-1 actuator table")?;
        if let CacheStatus::NotWritten(e) = status {
            eprintln!("fivebar: warning: the Stage-1 table was built but not cached: {e}");
        }
        Ok(std::sync::Arc::new(table))
    }

    /// All rows, in file order (motor by motor, targets ascending).
    pub fn rows(&self) -> &[TableRow] {
        &self.rows
    }

    /// The rows of one motor, in file order.
    pub(crate) fn motor_rows(&self, motor: Motor) -> impl Iterator<Item = &TableRow> {
        self.by_motor[motor.index() - 1]
            .iter()
            .map(|&i| &self.rows[i])
    }

    /// stage2-jump.md §4.3: r = rint(10·g)/10 (ties to even), then among this motor's rows the
    /// one with the smallest |target_ratio − r|, the first in file order on an exact tie.
    /// `None` if the motor has no rows or `gear_ratio` is not finite.
    pub fn lookup(&self, motor: Motor, gear_ratio: f64) -> Option<&TableRow> {
        if !gear_ratio.is_finite() {
            return None;
        }
        let r = (10.0 * gear_ratio).round_ties_even() / 10.0;
        let mut best: Option<(&TableRow, f64)> = None;
        for &i in &self.by_motor[motor.index() - 1] {
            let row = &self.rows[i];
            let e = (row.target_ratio - r).abs();
            if best.is_none_or(|(_, be)| e < be) {
                best = Some((row, e));
            }
        }
        best.map(|(row, _)| row)
    }
}

/// Default cache directory of the Stage-1 table used by Stage 2 ([`ActuatorTable::load_or_build`]).
pub const DEFAULT_CACHE_DIR: &str = "results/cache";

/// What [`ActuatorTable::load_or_build`] did with the cache.
#[derive(Debug)]
pub enum CacheStatus {
    /// The table was read from a valid cache file.
    Loaded,
    /// The table was built and the cache file written.
    Written,
    /// The table was built, but the cache file could not be written.
    NotWritten(Stage1Error),
}

#[derive(Serialize, Deserialize)]
struct CacheFile {
    fingerprint: String,
    selection: Selection,
    variant: Variant,
    rows: Vec<TableRow>,
}

/// The cache file for a selection rule and variant.
pub(crate) fn cache_path(cache_dir: &Path, selection: Selection, variant: Variant) -> PathBuf {
    cache_dir.join(format!("actuator_table-{selection}-{variant}.json"))
}

/// Everything the table depends on: program version, embedded data and the Stage-1 sources (the
/// gearbox types' own files come from [`super::Gearbox::source`]).
const INPUTS: &[&str] = &[
    env!("CARGO_PKG_VERSION"),
    include_str!("../../models/motors.toml"),
    super::data::GEARBOX_TOML,
    include_str!("../motors.rs"),
    include_str!("mod.rs"),
    include_str!("data.rs"),
    include_str!("error.rs"),
    include_str!("gearbox.rs"),
    include_str!("registry.rs"),
    include_str!("inertia.rs"),
    include_str!("mass.rs"),
    include_str!("pyfmt.rs"),
    include_str!("variant.rs"),
    include_str!("mesh.rs"),
    include_str!("brute_force.rs"),
    include_str!("table.rs"),
];

/// Cache key: FNV-1a 64 of the inputs, the rules and the grid.
pub(crate) fn fingerprint(selection: Selection, variant: Variant) -> String {
    let mut h: u64 = 0xcbf29ce484222325;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            h ^= b as u64;
            h = h.wrapping_mul(0x100000001b3);
        }
        h ^= 0xff;
        h = h.wrapping_mul(0x100000001b3);
    };
    for s in INPUTS {
        eat(s.as_bytes());
    }
    for g in super::registry::GEARBOXES {
        eat(g.source().as_bytes());
    }
    let g = TargetGrid::default();
    eat(format!("{selection}|{variant}|{:?}|{:?}|{:?}", g.min, g.max, g.step).as_bytes());
    format!("{h:016x}")
}

/// Consecutive target ranges `[(type, first, last)]` over which each gearbox type is selected
/// (one motor's rows, in order; a gap in the grid starts a new range).
pub(crate) fn selected_segments(rows: &[&TableRow], step: f64) -> Vec<(GearboxType, f64, f64)> {
    let mut out: Vec<(GearboxType, f64, f64)> = Vec::new();
    for r in rows {
        match out.last_mut() {
            Some((g, _, last))
                if *g == r.gearbox && (r.target_ratio - *last - step).abs() < 1e-6 =>
            {
                *last = r.target_ratio;
            }
            _ => out.push((r.gearbox, r.target_ratio, r.target_ratio)),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::OnceLock;

    /// Reference sweeps of all motors and types, computed once for these tests.
    fn sweeps() -> &'static Vec<TypeSweep> {
        static S: OnceLock<Vec<TypeSweep>> = OnceLock::new();
        S.get_or_init(|| {
            run_sweeps(
                &BuildConfig::all(Selection::Reference, Variant::Reference),
                &|_| {},
            )
        })
    }

    fn table(selection: Selection) -> ActuatorTable {
        let cfg = BuildConfig::all(selection, Variant::Reference);
        ActuatorTable::from_rows(select_all(&cfg, sweeps()))
    }

    #[test]
    fn default_grid_is_numpy_rounded_arange() {
        let t = TargetGrid::default().targets();
        assert_eq!(t.len(), 311);
        for (k, v) in t.iter().enumerate() {
            assert_eq!(*v, (40 + k) as f64 / 10.0);
        }
        let g = TargetGrid {
            min: 30.0,
            max: 4.0,
            step: 0.1,
        };
        assert!(g.validate().unwrap_err().to_string().contains("gr_min"));
        for step in [0.0, f64::NAN, 0.05] {
            let g = TargetGrid {
                min: 4.0,
                max: 5.0,
                step,
            };
            assert!(
                g.validate().unwrap_err().to_string().contains("gr_step"),
                "{step}"
            );
        }
    }

    fn row(t: &ActuatorTable, motor: Motor, target: f64) -> &TableRow {
        t.motor_rows(motor)
            .find(|r| r.target_ratio == target)
            .unwrap_or_else(|| panic!("{motor} {target} has a row"))
    }

    #[test]
    fn reference_selection_rows() {
        // §10.2, REF columns: gearbox, actual ratio, mass, efficiency (SSPG/CPG cost too).
        let t = table(Selection::Reference);
        assert_eq!(t.rows().len(), 1830);
        let cases = [
            (
                Motor::U10,
                6.0,
                6.0,
                GearboxType::SSPG,
                0.853,
                0.952,
                Some(-0.3562969814254954),
            ),
            (
                Motor::U8,
                4.0,
                4.0,
                GearboxType::CPG,
                0.523,
                0.963,
                Some(-0.472849571036611),
            ),
            (Motor::U8, 16.2, 16.2, GearboxType::WPG, 0.713, 0.893, None),
            (
                Motor::MN8014,
                4.0,
                4.0,
                GearboxType::SSPG,
                0.739,
                0.962,
                Some(-0.4006232460682331),
            ),
            (
                Motor::MadM6c12,
                21.4,
                21.357142857142858,
                GearboxType::WPG,
                0.769,
                0.871,
                None,
            ),
            (
                Motor::U8,
                5.5,
                5.5,
                GearboxType::SSPG,
                0.542,
                0.953,
                Some(-0.4600186341682135),
            ),
            (
                Motor::U8,
                12.0,
                12.0,
                GearboxType::CPG,
                0.708,
                0.944,
                Some(-0.3990202253774983),
            ),
        ];
        for (motor, target, actual, g, mass, eff, cost) in cases {
            let r = row(&t, motor, target);
            let ctx = format!("{motor} {target}");
            assert_eq!(r.gearbox, g, "{ctx}");
            assert!(
                (r.actual_ratio - actual).abs() < 1e-12,
                "{ctx}: {}",
                r.actual_ratio
            );
            assert_eq!((r.mass_kg, r.efficiency), (mass, eff), "{ctx}");
            if let Some(c) = cost {
                assert!((r.cost - c).abs() < 4.4e-16, "{ctx}: {}", r.cost);
            }
            assert!((r.ratio_error - (actual - target).abs()).abs() < 1e-12);
        }
        // Torque limits η·T·t (§10.2): U8 @ 4.0 → 8.828, U8 @ 16.2 → 33.155 N·m.
        assert!((row(&t, Motor::U8, 4.0).torque_limit_nm - 8.828).abs() < 5e-4);
        assert!((row(&t, Motor::U8, 16.2).torque_limit_nm - 33.155).abs() < 5e-4);
        // SSPG teeth of the paper's Table II pair U10 @ 6.0: [22, 44, 110, 3, 0.6].
        let r = row(&t, Motor::U10, 6.0);
        assert_eq!(
            (r.ns, r.np, r.nr, r.num_planets, r.module_mm),
            (22, 44, 110, 3, 0.6)
        );
        assert_eq!((r.np_small, r.nr_small), (None, None));
    }

    #[test]
    fn u8_reference_segments_and_gaps() {
        // §9 and §10.3.
        let t = table(Selection::Reference);
        let rows: Vec<&TableRow> = t.motor_rows(Motor::U8).collect();
        let targets: Vec<f64> = rows.iter().map(|r| r.target_ratio).collect();
        for gap in [25.4, 27.7, 29.9, 30.1, 30.2, 32.4, 33.9, 34.1] {
            assert!(!targets.contains(&gap), "U8 has no row at {gap}");
        }
        assert_eq!(rows.len(), 311 - 8);
        let wpg_at = |x: f64| row(&t, Motor::U8, x).gearbox == GearboxType::WPG;
        for x in [15.2, 16.1, 16.2, 16.3, 16.6, 16.9, 20.0, 35.0] {
            assert!(wpg_at(x), "WPG at {x}");
        }
        for x in [7.2, 10.0, 15.1, 15.3, 16.0, 16.4, 16.5, 16.7, 16.8] {
            assert_eq!(
                row(&t, Motor::U8, x).gearbox,
                GearboxType::CPG,
                "CPG at {x}"
            );
        }
        // Between 4.0 and 7.2 SSPG and CPG compete by cost; SSPG wins at 5.2, 5.5, 5.7, 5.9–6.1, 7.1.
        for x in [5.2, 5.5, 5.7, 5.9, 6.0, 6.1, 7.1] {
            assert_eq!(
                row(&t, Motor::U8, x).gearbox,
                GearboxType::SSPG,
                "SSPG at {x}"
            );
        }
        let segs = selected_segments(&rows, 0.1);
        assert!(segs.contains(&(GearboxType::CPG, 7.2, 15.1)), "{segs:?}");
    }

    #[test]
    fn min_cost_selection_differs_in_282_rows() {
        // §9: re-running the shipped script (minimum recorded cost) changes 282 of the 1830
        // rows, always from CPG to WPG; §10.2 REGEN columns.
        let reference = table(Selection::Reference);
        let min_cost = table(Selection::MinCost);
        assert_eq!(min_cost.rows().len(), 1830);
        let mut changed = 0;
        for (a, b) in reference.rows().iter().zip(min_cost.rows()) {
            assert_eq!((a.motor, a.target_ratio), (b.motor, b.target_ratio));
            if a.gearbox != b.gearbox {
                assert_eq!((a.gearbox, b.gearbox), (GearboxType::CPG, GearboxType::WPG));
                changed += 1;
            }
        }
        assert_eq!(changed, 282);
        let r = row(&min_cost, Motor::U8, 16.2);
        assert_eq!(r.gearbox, GearboxType::WPG);
        assert!((r.cost - -0.36278800235238506).abs() < 4.4e-16);
        let r = row(&min_cost, Motor::MadM6c12, 21.4);
        assert!((r.cost - -0.3300559083974611).abs() < 4.4e-16);
        // U8 REGEN: WPG cheaper from 13.7 on, CPG at 13.6 and 12.0, SSPG at 6.0.
        assert_eq!(row(&min_cost, Motor::U8, 13.6).gearbox, GearboxType::CPG);
        assert_eq!(row(&min_cost, Motor::U8, 13.7).gearbox, GearboxType::WPG);
        assert_eq!(row(&min_cost, Motor::U8, 12.0).gearbox, GearboxType::CPG);
        assert_eq!(row(&min_cost, Motor::U8, 11.4).gearbox, GearboxType::WPG);
    }

    #[test]
    fn paper_table_ii_pairs() {
        let t = table(Selection::Reference);
        let cases = [
            (Motor::U10, 6.0, GearboxType::SSPG, 0.853, 0.952),
            (Motor::U8, 4.0, GearboxType::CPG, 0.523, 0.963),
            (Motor::U8, 16.2, GearboxType::WPG, 0.713, 0.893),
            (Motor::MadM6c12, 21.4, GearboxType::WPG, 0.769, 0.871),
            (Motor::MN8014, 4.0, GearboxType::SSPG, 0.739, 0.962),
        ];
        for (motor, g_ratio, g, mass, eff) in cases {
            let r = t.lookup(motor, g_ratio).unwrap();
            assert_eq!(
                (r.gearbox, r.mass_kg, r.efficiency),
                (g, mass, eff),
                "{motor} {g_ratio}"
            );
        }
    }

    #[test]
    fn reflected_inertia_of_three_rows_worked_out_by_hand() {
        // The check-vector designs of stage1-actuators.md §5.6 (SSPG), §6.6 (CPG) and §7.9
        // (WPG), all on the U8. The expected gearbox shares were worked out by hand from the
        // spec's part shapes, PLA at 1430 kg/m³, I = ½·m·(r_o² + r_i²) per tube, the planets'
        // orbit by the parallel-axis term, and the speeds from Willis' equation with the output
        // at 1: SSPG sun 4, planets −1 about their axes; CPG sun 4, planets −1.25 (the large
        // planet meshes the sun); WPG sun 16.2, carrier 3.24, planets −5.4, output ring 1.
        let spec = Motor::U8.spec();
        let close = |a: f64, b: f64, what: &str| {
            assert!((a - b).abs() <= 1e-12 * b.abs(), "{what}: {a} vs {b}")
        };
        let share = |d: &crate::actuators::gearbox::Design| {
            let e = d.gearbox.evaluate(d, spec);
            crate::actuators::inertia::reflected_kgm2(&d.gearbox.moving_parts(
                d,
                &e.face_widths,
                spec,
            ))
        };
        let sspg = crate::actuators::sspg::design(0.5, 30, 30, 3);
        close(share(&sspg), 1.9808450490358417e-05, "SSPG");
        // The CPG and WPG check vectors are the table's U8 rows at 4.0 and 16.2: their shares,
        // and the rotor's J·t² (6.33e-5 kg·m² · t²) on top.
        let t = table(Selection::Reference);
        for (target, gearbox, teeth, hand) in [
            (
                4.0,
                GearboxType::CPG,
                [30, 40, 56, 126, 0],
                3.420487397888239e-05,
            ),
            (
                16.2,
                GearboxType::WPG,
                [32, 48, 28, 128, 108],
                0.0009034351988952829,
            ),
        ] {
            let r = row(&t, Motor::U8, target);
            assert_eq!(r.gearbox, gearbox);
            let got = [
                r.ns,
                r.np,
                r.np_small.unwrap_or(0),
                r.nr,
                r.nr_small.unwrap_or(0),
            ];
            assert_eq!((got, r.module_mm), (teeth, 0.5), "{gearbox} {target}");
            close(r.gearbox_reflected_kgm2, hand, gearbox.code());
            close(r.rotor_inertia_kgm2, 6.33e-5, "J_rotor");
            close(r.rotor_reflected_kgm2, 6.33e-5 * target * target, "rotor");
            close(
                r.reflected_inertia_kgm2,
                6.33e-5 * target * target + hand,
                "total",
            );
        }
    }

    #[test]
    fn lookup_rounds_half_even_and_takes_nearest_row() {
        let t = table(Selection::Reference);
        // 6.05 is 6.0499999999999998… in binary: 10·g = 60.5 exactly → ties to even → 6.0.
        assert_eq!(t.lookup(Motor::U10, 6.05).unwrap().target_ratio, 6.0);
        assert_eq!(t.lookup(Motor::U10, 6.04).unwrap().target_ratio, 6.0);
        assert_eq!(t.lookup(Motor::U10, 6.15).unwrap().target_ratio, 6.2);
        // U8 has no row at 25.4: both 25.3 and 25.5 are 0.1 away; the first in file order wins.
        assert_eq!(t.lookup(Motor::U8, 25.4).unwrap().target_ratio, 25.3);
        // Below/above the grid: the end rows.
        assert_eq!(t.lookup(Motor::U8, 1.0).unwrap().target_ratio, 4.0);
        assert_eq!(t.lookup(Motor::U8, 99.0).unwrap().target_ratio, 35.0);
        assert!(t.lookup(Motor::U8, f64::NAN).is_none());
        let only_u8 = ActuatorTable::from_rows(t.motor_rows(Motor::U8).cloned().collect());
        assert!(only_u8.lookup(Motor::U10, 6.0).is_none());
        // Torso mass of the nominal design: 2 × U10 @ 6.0 (stage2-jump.md §9.2).
        let m = t.lookup(Motor::U10, 6.0).unwrap().mass_kg;
        assert_eq!(0.0 + m + m, 1.706);
    }

    #[test]
    fn cache_round_trip_and_invalidation() {
        let dir = tempfile::tempdir().unwrap();
        let load = |dir: &Path| {
            ActuatorTable::load_or_build(dir, Selection::Reference, Variant::Reference).unwrap()
        };
        let (built, status) = load(dir.path());
        assert!(matches!(status, CacheStatus::Written), "{status:?}");
        assert_eq!(built, table(Selection::Reference));
        let path = cache_path(dir.path(), Selection::Reference, Variant::Reference);
        // A valid cache is read back as is: alter one value and see it come back.
        let text = std::fs::read_to_string(&path).unwrap();
        let mut file: CacheFile = serde_json::from_str(&text).unwrap();
        file.rows[0].mass_kg = 9.999;
        std::fs::write(&path, serde_json::to_string(&file).unwrap()).unwrap();
        let (cached, status) = load(dir.path());
        assert!(matches!(status, CacheStatus::Loaded), "{status:?}");
        assert_eq!(cached.rows()[0].mass_kg, 9.999);
        // A stale fingerprint or a corrupt file is rebuilt.
        file.fingerprint = "0000".into();
        std::fs::write(&path, serde_json::to_string(&file).unwrap()).unwrap();
        let (rebuilt, status) = load(dir.path());
        assert_eq!(rebuilt, built);
        assert!(matches!(status, CacheStatus::Written), "{status:?}");
        std::fs::write(&path, "{ not json").unwrap();
        let (rebuilt, status) = load(dir.path());
        assert_eq!(rebuilt, built);
        assert!(matches!(status, CacheStatus::Written), "{status:?}");
        // A cache that cannot be written (its directory is a file) still gives the table.
        let blocked = dir.path().join("not-a-dir");
        std::fs::write(&blocked, "").unwrap();
        let (table_anyway, status) = load(&blocked);
        assert_eq!(table_anyway, built);
        assert!(
            matches!(status, CacheStatus::NotWritten(Stage1Error::Write { .. })),
            "{status:?}"
        );
        assert_ne!(
            fingerprint(Selection::Reference, Variant::Reference),
            fingerprint(Selection::MinCost, Variant::Reference)
        );
    }

    #[test]
    fn results_do_not_depend_on_thread_count() {
        let cfg = BuildConfig::all(Selection::Reference, Variant::Reference);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let one = pool.install(|| run_sweeps(&cfg, &|_| {}));
        let rows_one = select_all(&cfg, &one);
        assert_eq!(rows_one, select_all(&cfg, sweeps()));
    }

    #[test]
    fn max_ratio_error_boundary_is_an_f64_compare() {
        // §9: 6.0 − 5.9 = 0.09999999999999964 is accepted, 5.9 − 5.8 = 0.10000000000000053 is not.
        assert_eq!(6.0 - 5.9, 0.09999999999999964);
        assert_eq!(5.9 - 5.8, 0.10000000000000053);
        let base = sweeps()[0].rows[0].clone();
        let with_ratio = |g: f64| {
            let mut r = base.clone();
            r.design.gear_ratio = g;
            r
        };
        let accepted = [with_ratio(5.9)];
        assert_eq!(
            nearest(&accepted, 6.0).map(|r| r.design.gear_ratio),
            Some(5.9)
        );
        assert!(nearest(&[with_ratio(5.8)], 5.9).is_none());
    }

    /// (target in tenths, selected type) of one motor's rows.
    fn types_by_tenth(t: &ActuatorTable, motor: Motor) -> Vec<(i64, GearboxType)> {
        t.motor_rows(motor)
            .map(|r| ((r.target_ratio * 10.0).round() as i64, r.gearbox))
            .collect()
    }

    /// Every row from `from` (tenths) on is WPG, the row just below is not.
    fn wpg_solid_from(rows: &[(i64, GearboxType)], from: i64, ctx: &str) {
        for &(k, g) in rows {
            if k >= from {
                assert_eq!(g, GearboxType::WPG, "{ctx}: target {k}/10");
            }
        }
        let below = rows.iter().find(|&&(k, _)| k == from - 1);
        assert!(
            matches!(below, Some((_, g)) if *g != GearboxType::WPG),
            "{ctx}: {below:?} at {}/10",
            from - 1
        );
    }

    #[test]
    fn u8_full_segment_lists_both_rules() {
        // §10.3, in tenths of the target. 4.0–7.2: SSPG at 5.2, 5.5, 5.7, 5.9–6.1 and 7.1, CPG
        // elsewhere (both rules).
        let sspg = |k: i64| [52, 55, 57, 59, 60, 61, 71].contains(&k);
        let in_any = |k: i64, ranges: &[(i64, i64)]| ranges.iter().any(|&(a, b)| a <= k && k <= b);
        // Shipped selection: WPG only at 15.2, 16.1–16.3, 16.6 and 16.9–35.0.
        let reference_wpg = [(152, 152), (161, 163), (166, 166), (169, 350)];
        // REGEN (minimum recorded cost): WPG at 11.4, 11.6, 11.9, 12.1–12.3, 12.7–12.9,
        // 13.1–13.5 and from 13.7 up.
        let min_cost_wpg = [
            (114, 114),
            (116, 116),
            (119, 119),
            (121, 123),
            (127, 129),
            (131, 135),
            (137, 350),
        ];
        for (selection, wpg) in [
            (Selection::Reference, &reference_wpg[..]),
            (Selection::MinCost, &min_cost_wpg[..]),
        ] {
            let t = table(selection);
            let rows = types_by_tenth(&t, Motor::U8);
            assert_eq!(rows.len(), 303, "{selection}");
            for (k, g) in rows {
                let expected = if sspg(k) {
                    GearboxType::SSPG
                } else if in_any(k, wpg) {
                    GearboxType::WPG
                } else {
                    GearboxType::CPG
                };
                assert_eq!(g, expected, "{selection} U8 at {k}/10");
            }
        }
    }

    #[test]
    fn other_motors_segment_lists() {
        // §10.3: U10 the same CPG/WPG pattern as U8 (from 7.2 up, where WPG can compete; below,
        // SSPG/CPG costs depend on the motor); U12 CPG to 18.0, then WPG (REGEN: WPG solid from
        // 15.7); MN8014 and VT8020 WPG solid from 17.6 (REGEN 13.7); MAD WPG solid from 17.9
        // (REGEN 16.1).
        let reference = table(Selection::Reference);
        let min_cost = table(Selection::MinCost);
        for (name, t) in [("reference", &reference), ("min-cost", &min_cost)] {
            let u8 = types_by_tenth(t, Motor::U8);
            let u10 = types_by_tenth(t, Motor::U10);
            let mut compared = 0;
            for &(k, g) in u10.iter().filter(|(k, _)| *k >= 72) {
                if let Some(&(_, g8)) = u8.iter().find(|(k8, _)| *k8 == k) {
                    let is_wpg = |g: GearboxType| g == GearboxType::WPG;
                    assert_eq!(is_wpg(g), is_wpg(g8), "{name} U10 vs U8 at {k}/10");
                    compared += 1;
                }
            }
            assert!(compared > 250, "{name}: {compared}");
        }
        let u12 = types_by_tenth(&reference, Motor::U12);
        for &(k, g) in &u12 {
            if k <= 180 {
                assert_ne!(g, GearboxType::WPG, "U12 at {k}/10");
            }
        }
        assert!(u12.contains(&(180, GearboxType::CPG)));
        wpg_solid_from(&u12, 181, "U12 reference");
        wpg_solid_from(&types_by_tenth(&min_cost, Motor::U12), 157, "U12 min-cost");
        for (motor, from_ref, from_min) in [
            (Motor::MN8014, 176, 137),
            (Motor::VT8020, 176, 137),
            (Motor::MadM6c12, 179, 161),
        ] {
            let ctx = |s: &str| format!("{motor} {s}");
            wpg_solid_from(
                &types_by_tenth(&reference, motor),
                from_ref,
                &ctx("reference"),
            );
            wpg_solid_from(
                &types_by_tenth(&min_cost, motor),
                from_min,
                &ctx("min-cost"),
            );
        }
    }
}
