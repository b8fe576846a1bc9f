//! The physics audit of one jump: figures that tell a physical jump from a numerical artefact of
//! the 1 ms step, measured during the episode at almost no cost, and the verdict of strict
//! physics.
//!
//! Each figure is an audit check ([`Check`], one file each), listed in [`CHECKS`]
//! (`registry.rs`):
//!
//! * [`com_accel`]: `com_accel_x_mps2`, `com_accel_z_mps2`, the COM's acceleration over the
//!   flight's longest contact-free run;
//! * [`ballistic`]: `ballistic_error_m`, where the COM lands against its ballistic flight;
//! * [`loop_gap`]: `loop_gap_max_m`, the largest opening of the five-bar loop;
//! * [`energy_balance`]: `energy_balance_j`, the push-off's energy gain beyond the hips' work;
//! * [`total_work`]: `energy_total_j`, the positive actuator work over the whole episode.
//!
//! Every figure is read from the same (one step old) forward pass the episode reads its contacts
//! from, so that the figures of one iteration describe one state. [`timestep`] is the
//! re-simulation at a quarter of the time step (with `--audit timestep`, and for the best design
//! of every search). [`verdict`] turns the figures into strict physics' decision; the thresholds,
//! and the distributions they come from, are documented with each check and in `docs/audit.md`.
//! [`section`] prints an audit, for the terminal and for `summary.md`.

pub mod ballistic;
pub mod check;
pub mod com_accel;
pub mod energy_balance;
pub mod flight_rise;
pub mod flight_time;
pub mod ground_distance;
pub mod hold_chatter;
pub mod loop_gap;
pub mod pushoff_work;
pub mod registry;
pub mod section;
pub mod timestep;
pub mod total_work;

use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::ser::{SerializeMap, Serializer};
use serde::{Deserialize, Serialize};

pub use check::{AuditEvent, AuditStep, Check, Figure, Measure};
pub use com_accel::GRAVITY_Z;
pub use registry::{check_named, CHECKS};
pub use timestep::{timestep_verdict, TimestepCheck};

use crate::sim::built::ModelVariation;
use crate::sim::dc_motor::Drive;
use crate::sim::jump::Jump;

/// How strictly a jump must be physical to count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Physics {
    /// The hips are driven by their DC motors (each control clipped to the current limit and
    /// the voltage envelope at the hip's speed), and a jump that the audit finds non-physical
    /// is infeasible (its figures are still reported).
    #[default]
    Strict,
    /// As strict, with the published ideal torque source instead of the motors, for
    /// comparison.
    StrictIdeal,
    /// The reference's pipeline exactly: the ideal torque source, and the audit is reported and
    /// rejects nothing.
    Reference,
}

impl Physics {
    /// The mode's name, as `--physics` spells it.
    pub fn name(self) -> &'static str {
        match self {
            Physics::Strict => "strict",
            Physics::StrictIdeal => "strict-ideal",
            Physics::Reference => "reference",
        }
    }

    /// Whether a jump the audit finds non-physical is infeasible.
    pub(crate) fn rejects(self) -> bool {
        self != Physics::Reference
    }

    /// How the hips are driven.
    pub fn drive(self) -> Drive {
        match self {
            Physics::Strict => Drive::DcMotor,
            Physics::StrictIdeal | Physics::Reference => Drive::Ideal,
        }
    }

    /// Whether each hip carries its actuator's reflected inertia (rotor and gears) as
    /// `armature`: in both strict modes, not in the reference's model.
    pub fn reflected_inertia(self) -> bool {
        self != Physics::Reference
    }

    /// The model and episode of this physics: the reference's, with the hips driven as
    /// [`Physics::drive`], carrying [`Physics::reflected_inertia`], and the feet on the floor
    /// as [`Physics::feet_on_floor`] says.
    pub fn variation(self) -> ModelVariation {
        self.vary(ModelVariation::REFERENCE)
    }

    /// `v` (a robustness sample's variation, a finer time step) in this physics: its drive,
    /// reflected inertia and start set as [`Physics::variation`] sets them, the rest kept.
    pub(crate) fn vary(self, v: ModelVariation) -> ModelVariation {
        ModelVariation {
            drive: self.drive(),
            reflected_inertia: self.reflected_inertia(),
            feet_on_floor: self.feet_on_floor(),
            ..v
        }
    }

    /// Whether the robot starts standing on the floor, its feet touching it, and its controller
    /// starts at the first step they do: in both strict modes. The reference's feet start 3 cm
    /// inside the floor (stage2-jump.md §5.4), and the floor's push out of that overlap both
    /// starts its jump and powers part of it (docs/audit.md, "The feet start inside the floor").
    pub fn feet_on_floor(self) -> bool {
        self != Physics::Reference
    }
}

/// The audit figures of one jump (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct Audit {
    /// The figures, in the order of their checks ([`CHECKS`]).
    pub figures: Vec<Figure>,
    /// The quarter-time-step re-simulation, when asked for.
    pub timestep: Option<TimestepCheck>,
}

impl Audit {
    /// The audit of a candidate that was never simulated.
    pub(crate) fn unmeasured() -> Audit {
        Audit {
            figures: CHECKS
                .iter()
                .map(|&check| Figure {
                    check,
                    value: check.unmeasured(),
                })
                .collect(),
            timestep: None,
        }
    }

    /// The value of the figure `key` (`None` if it does not exist, or no check has that key).
    pub(crate) fn get(&self, key: &str) -> Option<f64> {
        self.figures
            .iter()
            .find(|f| f.check.key() == key)
            .and_then(|f| f.value)
    }

    /// Set the value of the figure `key` (for tests and what-ifs); false if there is none.
    pub fn set(&mut self, key: &str, value: Option<f64>) -> bool {
        match self.figures.iter_mut().find(|f| f.check.key() == key) {
            Some(f) => {
                f.value = value;
                true
            }
            None => false,
        }
    }

    /// The CSV columns of an audit (`batch`, `samples.csv`, `robustness.csv`): the figures, then
    /// the re-simulation's, in the order of [`Audit::csv_fields`].
    pub fn csv_columns() -> Vec<String> {
        CHECKS
            .iter()
            .map(|c| c.key().to_string())
            .chain(TimestepCheck::csv_columns(CHECKS))
            .collect()
    }

    /// The figures in the order of [`Audit::csv_columns`]; `None` for a figure that does not
    /// exist (e.g. the re-simulation's when it was not asked for).
    pub fn values(&self) -> Vec<Option<f64>> {
        let mut out: Vec<Option<f64>> = self.figures.iter().map(|f| f.value).collect();
        match &self.timestep {
            Some(t) => {
                out.extend(
                    [
                        t.distance_m,
                        t.energy_j,
                        t.distance_change_m,
                        t.energy_change_j,
                    ]
                    .map(Some),
                );
                out.extend(t.figures.iter().map(|f| f.value));
            }
            None => out.extend(std::iter::repeat_n(
                None,
                TimestepCheck::csv_columns(CHECKS).len(),
            )),
        }
        out
    }

    /// The figures as CSV fields ([`Audit::values`] as shortest round-trip decimals; empty for
    /// a figure that does not exist).
    pub fn csv_fields(&self) -> Vec<String> {
        self.values()
            .into_iter()
            .map(|v| v.map_or(String::new(), |v| v.to_string()))
            .collect()
    }
}

impl Serialize for Audit {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let n = self.figures.len() + usize::from(self.timestep.is_some());
        let mut m = s.serialize_map(Some(n))?;
        for f in &self.figures {
            m.serialize_entry(f.check.key(), &f.value)?;
        }
        if let Some(t) = &self.timestep {
            m.serialize_entry("timestep", t)?;
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for Audit {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Audit;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an audit object")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Audit, A::Error> {
                let mut audit = Audit {
                    figures: CHECKS
                        .iter()
                        .map(|&check| Figure { check, value: None })
                        .collect(),
                    timestep: None,
                };
                while let Some(key) = map.next_key::<String>()? {
                    if key == "timestep" {
                        audit.timestep = map.next_value()?;
                    } else if let Some(f) = audit.figures.iter_mut().find(|f| f.check.key() == key)
                    {
                        f.value = map.next_value()?;
                    } else {
                        return Err(de::Error::custom(format!("unknown audit figure `{key}`")));
                    }
                }
                Ok(audit)
            }
        }
        d.deserialize_map(V)
    }
}

/// The figures that fail their check, as (error / tolerance, reason), in the order strict
/// physics names them.
fn failures(a: &Audit, jump: &Jump) -> Vec<(u32, String)> {
    let mut out: Vec<(u32, String)> = a
        .figures
        .iter()
        .filter_map(|f| {
            let v = f.value?;
            let (err, tol) = f.check.limit(v, jump)?;
            (err > tol).then(|| (f.check.rank(), f.check.reason(v, tol)))
        })
        .collect();
    out.sort_by_key(|(rank, _)| *rank);
    out
}

/// Why strict physics rejects the jump `jump` with audit `a`, naming the first failing figure
/// and its value (the lowest [`Check::rank`]), or `None` if the audit passes.
pub fn verdict(a: &Audit, jump: &Jump) -> Option<String> {
    if let Some((_, why)) = failures(a, jump).into_iter().next() {
        return Some(why);
    }
    a.timestep.as_ref().and_then(timestep_verdict)
}

/// How far the jump `jump` with audit `a` is from passing the cheap checks of [`verdict`]: the
/// largest ratio of a figure's error to its tolerance (above 1 when a check fails; 0 without
/// figures). The time-step re-simulation is not included. A multi-objective search ranks
/// non-physical candidates by it, so that it is led back towards physical jumps.
pub fn excess(a: &Audit, jump: &Jump) -> f64 {
    a.figures
        .iter()
        .filter_map(|f| f.check.limit(f.value?, jump))
        .fold(0.0, |r: f64, (err, tol)| r.max(err / tol))
}

/// Accumulates the audit over one episode: one measurement per check.
pub(crate) struct Auditor {
    checks: &'static [&'static dyn Check],
    measures: Vec<Box<dyn Measure>>,
}

impl Auditor {
    /// An auditor of every check of [`CHECKS`].
    pub(crate) fn new(gravity: [f64; 3]) -> Auditor {
        Auditor::with_checks(CHECKS, gravity)
    }

    /// An auditor of the checks `checks`.
    pub(crate) fn with_checks(checks: &'static [&'static dyn Check], gravity: [f64; 3]) -> Auditor {
        Auditor {
            checks,
            measures: checks.iter().map(|c| c.measure(gravity)).collect(),
        }
    }

    /// Record one iteration.
    pub(crate) fn step(&mut self, s: &AuditStep<'_>) {
        for m in &mut self.measures {
            m.step(s);
        }
    }

    /// The figures of the episode.
    pub(crate) fn finish(mut self) -> Audit {
        Audit {
            figures: self
                .checks
                .iter()
                .zip(&mut self.measures)
                .map(|(&check, m)| Figure {
                    check,
                    value: m.finish(),
                })
                .collect(),
            timestep: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn jump(distance_m: f64, energy_j: f64) -> Jump {
        Jump {
            distance_m,
            energy_j,
            ..Jump::NONE
        }
    }

    fn physical() -> Audit {
        let mut a = Audit::unmeasured();
        for (k, v) in [
            ("com_accel_x_mps2", -0.05),
            ("com_accel_z_mps2", -9.80),
            ("ballistic_error_m", 0.005),
            ("loop_gap_max_m", 0.002),
            ("energy_balance_j", -1.0),
            ("energy_total_j", 25.0),
            ("flight_time_s", 0.45),
            ("ground_distance_m", 0.08),
            ("flight_rise_m", 0.25),
            ("pushoff_work_j", 20.5),
            ("hold_flip_share", 0.01),
        ] {
            assert!(a.set(k, Some(v)), "{k}");
        }
        a
    }

    fn with(k: &str, v: f64) -> Audit {
        let mut a = physical();
        a.set(k, Some(v));
        a
    }

    #[test]
    fn each_figure_fails_on_its_own_with_its_value_in_the_reason() {
        let j = jump(1.0, 20.0);
        assert_eq!(verdict(&physical(), &j), None);
        let fails = |a: Audit| verdict(&a, &j).expect("must fail");
        let z = fails(with("com_accel_z_mps2", -9.45));
        assert_eq!(
            z,
            "non-physical: COM z'' -9.45 m/s² in flight (ballistic -9.81 ± 0.3)"
        );
        let x = fails(with("com_accel_x_mps2", 0.31));
        assert_eq!(
            x,
            "non-physical: COM x'' 0.31 m/s² in flight (ballistic 0 ± 0.3)"
        );
        // 0.02 m + 0.05·1 m = 0.07 m allowed.
        assert!(verdict(&with("ballistic_error_m", 0.069), &j).is_none());
        let b = fails(with("ballistic_error_m", 0.071));
        assert!(b.contains("0.071 m") && b.contains("at most 0.070"), "{b}");
        // max(0.1 J, 10 % of 20 J) = 2 J allowed.
        assert!(verdict(&with("energy_balance_j", 1.99), &j).is_none());
        let e = fails(with("energy_balance_j", 2.01));
        assert!(e.contains("2.01 J"), "{e}");
        let g = fails(with("loop_gap_max_m", 0.051));
        assert_eq!(g, "non-physical: the leg loop opens 0.051 m (at most 0.05)");
        // The published minimum height, 0.01 m, counted in the flight.
        assert!(verdict(&with("flight_rise_m", 0.0101), &j).is_none());
        let r = fails(with("flight_rise_m", 0.0099));
        assert_eq!(
            r,
            "not a jump: the COM rises 0.0099 m in flight (at least 0.01, the published minimum height)"
        );
        // The published energy (20 J here) may miss max(0.1 J, 10 %) of the push-off's work.
        assert!(verdict(&with("pushoff_work_j", 22.2), &j).is_none());
        let w = fails(with("pushoff_work_j", 22.3));
        assert_eq!(
            w,
            "energy not counted: the published energy misses more than 2.23 J of the hips' 22.30 J of positive push-off work"
        );
        // A flight time or a ground distance alone is reported, not judged.
        assert!(verdict(&with("flight_time_s", 0.001), &j).is_none());
        assert!(verdict(&with("ground_distance_m", 0.9), &j).is_none());
        // Missing figures (no flight to fit) do not fail.
        let mut none = physical();
        for k in [
            "com_accel_x_mps2",
            "com_accel_z_mps2",
            "ballistic_error_m",
            "energy_balance_j",
        ] {
            none.set(k, None);
        }
        assert_eq!(verdict(&none, &j), None);
    }

    #[test]
    fn the_vertical_fit_is_named_first_and_excess_is_the_worst_ratio() {
        let j = jump(1.0, 20.0);
        let mut a = with("com_accel_x_mps2", 0.9);
        a.set("com_accel_z_mps2", Some(-9.81 + 0.45));
        a.set("loop_gap_max_m", Some(0.2));
        assert!(verdict(&a, &j).unwrap().contains("COM z''"));
        // x: 3, z: 1.5, gap: 4 times its tolerance.
        assert!((excess(&a, &j) - 4.0).abs() < 1e-12);
        assert_eq!(excess(&Audit::unmeasured(), &j), 0.0);
    }

    #[test]
    fn json_and_csv_keep_the_figures_in_column_order() {
        let a = physical();
        let json = serde_json::to_string(&a).unwrap();
        assert_eq!(
            json,
            r#"{"com_accel_x_mps2":-0.05,"com_accel_z_mps2":-9.8,"ballistic_error_m":0.005,"loop_gap_max_m":0.002,"energy_balance_j":-1.0,"energy_total_j":25.0,"flight_time_s":0.45,"ground_distance_m":0.08,"flight_rise_m":0.25,"pushoff_work_j":20.5,"hold_flip_share":0.01}"#
        );
        assert_eq!(serde_json::from_str::<Audit>(&json).unwrap(), a);
        assert!(serde_json::from_str::<Audit>(r#"{"frob": 1}"#).is_err());
        let cols = Audit::csv_columns();
        assert_eq!(cols.len(), 19);
        assert_eq!(cols[8], "flight_rise_m");
        assert_eq!(cols[10], "hold_flip_share");
        assert_eq!(cols[11], "timestep_distance_m");
        assert_eq!(cols[17], "timestep_ballistic_error_m");
        assert_eq!(cols[18], "timestep_hold_flip_share");
        let fields = a.csv_fields();
        assert_eq!(fields.len(), 19);
        assert_eq!(fields[1], "-9.8");
        assert_eq!(fields[8], "0.25");
        assert_eq!(fields[10], "0.01");
        assert_eq!(fields[18], "");
        let un = serde_json::to_string(&Audit::unmeasured()).unwrap();
        assert_eq!(
            un,
            r#"{"com_accel_x_mps2":null,"com_accel_z_mps2":null,"ballistic_error_m":null,"loop_gap_max_m":0.0,"energy_balance_j":null,"energy_total_j":0.0,"flight_time_s":null,"ground_distance_m":null,"flight_rise_m":null,"pushoff_work_j":null,"hold_flip_share":null}"#
        );
    }

    /// A check that is not in [`CHECKS`], defined here: the auditor measures it with the others
    /// and the verdict and the CSV columns follow.
    #[derive(Debug)]
    struct PeakWork;

    struct Peak(f64);

    impl Measure for Peak {
        fn step(&mut self, s: &AuditStep<'_>) {
            self.0 = self.0.max(s.work);
        }
        fn finish(&mut self) -> Option<f64> {
            Some(self.0)
        }
    }

    impl Check for PeakWork {
        fn key(&self) -> &'static str {
            "peak_step_work_j"
        }
        fn label(&self) -> &'static str {
            "peak step work"
        }
        fn unit(&self) -> &'static str {
            "J"
        }
        fn digits(&self) -> usize {
            3
        }
        fn measure(&self, _g: [f64; 3]) -> Box<dyn Measure> {
            Box::new(Peak(0.0))
        }
        fn limit(&self, value: f64, _jump: &Jump) -> Option<(f64, f64)> {
            Some((value, 0.5))
        }
        fn reason(&self, value: f64, tolerance: f64) -> String {
            format!("a step did {value:.1} J (at most {tolerance})")
        }
        fn rank(&self) -> u32 {
            10
        }
    }

    static WITH_PEAK: &[&dyn Check] = &[&com_accel::Z, &PeakWork];

    #[test]
    fn a_check_defined_elsewhere_is_measured_and_judged() {
        let mut auditor = Auditor::with_checks(WITH_PEAK, [0.0, 0.0, -9.81]);
        for (k, work) in [0.1, 0.7, 0.2].into_iter().enumerate() {
            auditor.step(&AuditStep {
                time: k as f64 * 1e-3,
                com: [0.0; 3],
                tips: [[0.0; 3]; 2],
                floor_contact: true,
                floor_force: true,
                in_air: false,
                stance: false,
                work,
                hip_q: [0.0; 2],
                ctrl: [0.0; 2],
                com_velocity: None,
                event: None,
                qvel: &[],
            });
        }
        let a = auditor.finish();
        assert_eq!(a.get("peak_step_work_j"), Some(0.7));
        assert_eq!(a.get("com_accel_z_mps2"), None); // no flight
        assert_eq!(
            verdict(&a, &jump(0.5, 1.0)).as_deref(),
            Some("a step did 0.7 J (at most 0.5)")
        );
    }
}
