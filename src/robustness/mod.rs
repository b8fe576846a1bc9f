//! How far does a design jump on a real robot? A Monte Carlo over the differences between the
//! model and a built robot (`fivebar robustness`, `optimize --robust`).
//!
//! Each sample is one perturbed model ([`Perturbation`], drawn from [`Uncertainties`]) of the
//! design, simulated for one jump and judged by the strict physics audit. Sample k's perturbation
//! depends only on the seed and k, never on the design or the thread count: several designs are
//! evaluated on the same perturbations (common random numbers), so their comparison is paired,
//! and the results are the same on any number of threads.
//!
//! The default uncertainties and their reasoning:
//!
//! | uncertainty | default | reasoning |
//! |---|---|---|
//! | ground friction | sliding μ × U[0.7, 1.3] | floors and feet vary; the model's μ = 2.0 is a modelling choice, ±30 % covers rubber on concrete to wood |
//! | contact softness | time constant 0.02 s × exp U[−ln 2, ln 2] | MuJoCo's soft-contact time constant stands for foot and floor compliance, known to a factor of two at best |
//! | link masses | × U[0.9, 1.1], thighs and shanks apart | the link-mass fit (`models/link_mass_table.csv`) against a built link: fasteners, wiring, ±10 % |
//! | actuator masses | × U[0.95, 1.05] per side | motor data sheets and the gearbox model: ±5 % |
//! | gearbox efficiency | + U[−0.02, 0.02] per side (at most 1) | the Stage-1 efficiency model against a measured gearbox: ±2 points |
//! | motor torque constant | × U[0.9, 1.1] per side | data-sheet Kt tolerances of hobby motors are ±10 %; the torque limit scales with it |
//! | start height | + U[−5, 5] mm | how precisely a robot is dropped or placed |
//! | link lengths | + U[−0.5, 0.5] mm, l1, l2 and l3 apart | machining and assembly tolerances |
//! | control delay | one 1 ms period with probability 0.5 | a real control loop reads, computes and writes over a bus: one period late is common |
//! | time step | 0.5 ms (control held over 2 steps) with probability 0.5 | the model's own integration error, measured the same way as the other differences |
//! | rotor inertia | each hip's reflected inertia × 2^U[−1, 1] per side | no data sheet gives a rotor inertia; the estimate's calibration spreads over about ×/÷ 2 (docs/motors.md) |
//!
//! Every one can be changed (or set to zero) in a TOML file (`--perturb`, [`Uncertainties`]);
//! with all of them zero every sample reproduces the unperturbed jump exactly. Each is a file of
//! [`uncertainty`] implementing [`Uncertainty`], listed in [`UNCERTAINTIES`] (docs/extending.md).

pub mod analysis;
pub mod outputs;
pub mod uncertainty;

use std::fmt;
use std::path::Path;
use std::sync::OnceLock;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::ser::{SerializeMap, Serializer};
use serde::{Deserialize, Serialize};

pub use uncertainty::contact::MUJOCO_CONTACT_TIMECONST;
pub use uncertainty::Uncertainty;

use crate::design::ResolvedDesign;
use crate::sim::built::ModelVariation;
use crate::sim::{Evaluation, Scoring};
use uncertainty::{actuator, contact, electrical, legs, timing};

/// Every uncertainty, in the order of the uncertainty file, of the random draws and of the
/// inputs ([`inputs`]).
pub static UNCERTAINTIES: &[&dyn Uncertainty] = &[
    &contact::Friction,
    &contact::Softness,
    &legs::LinkMass,
    &actuator::Mass,
    &actuator::Efficiency,
    &actuator::TorqueConstant,
    &legs::StartHeight,
    &legs::LinkLength,
    &timing::ControlDelay,
    &timing::FineTimestep,
    &electrical::SupplySag,
    &electrical::CoilTemperature,
    &actuator::RotorInertia,
];

/// The keys of [`UNCERTAINTIES`], in order.
fn keys() -> &'static [&'static str] {
    static KEYS: OnceLock<Vec<&'static str>> = OnceLock::new();
    KEYS.get_or_init(|| UNCERTAINTIES.iter().map(|u| u.key()).collect())
}

/// The names of the perturbation's scalar inputs, in the order of [`Perturbation::inputs`] (the
/// columns of `robustness.csv` and the rows of the sensitivity ranking).
pub fn inputs() -> &'static [&'static str] {
    static INPUTS: OnceLock<Vec<&'static str>> = OnceLock::new();
    INPUTS.get_or_init(|| {
        UNCERTAINTIES
            .iter()
            .flat_map(|u| u.inputs().iter().copied())
            .collect()
    })
}

/// How much each quantity may differ between the model and a built robot: one width per
/// uncertainty of [`UNCERTAINTIES`] (relative widths are fractions, 0.1 = ±10 %; zero means
/// "not varied"). Read from and written as a table of their keys.
#[derive(Debug, Clone, PartialEq)]
pub struct Uncertainties {
    /// The widths, in the order of [`UNCERTAINTIES`].
    pub widths: Vec<f64>,
}

impl Default for Uncertainties {
    /// Every uncertainty at its documented default.
    fn default() -> Self {
        Uncertainties {
            widths: UNCERTAINTIES.iter().map(|u| u.default_width()).collect(),
        }
    }
}

/// An uncertainty file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum UncertaintyError {
    /// Unreadable or not the expected TOML.
    #[error("{path}: {message}")]
    File { path: String, message: String },
    /// A value out of its range.
    #[error("{0}")]
    Invalid(String),
}

impl Uncertainties {
    /// No uncertainty at all: every sample is the unperturbed model.
    pub fn none() -> Uncertainties {
        Uncertainties {
            widths: vec![0.0; UNCERTAINTIES.len()],
        }
    }

    /// The width of the uncertainty `key`.
    pub fn get(&self, key: &str) -> Option<f64> {
        UNCERTAINTIES
            .iter()
            .position(|u| u.key() == key)
            .map(|i| self.widths[i])
    }

    /// The same uncertainties with the width of `key` set to `width` (`None`: no such key).
    pub fn with(mut self, key: &str, width: f64) -> Option<Uncertainties> {
        let i = UNCERTAINTIES.iter().position(|u| u.key() == key)?;
        self.widths[i] = width;
        Some(self)
    }

    /// Read a TOML file of uncertainties; keys not given keep their default.
    pub fn from_file(path: &Path) -> Result<Uncertainties, UncertaintyError> {
        let p = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| UncertaintyError::File {
            path: p.clone(),
            message: format!("cannot read: {e}"),
        })?;
        let u: Uncertainties = toml::from_str(&text).map_err(|e| UncertaintyError::File {
            path: p.clone(),
            message: crate::error::one_line(e.message()),
        })?;
        u.validate()
            .map_err(|m| UncertaintyError::Invalid(format!("{p}: {m}")))?;
        Ok(u)
    }

    /// Check the ranges: finite, non-negative, at most each uncertainty's largest width.
    pub fn validate(&self) -> Result<(), String> {
        for (u, &v) in UNCERTAINTIES.iter().zip(&self.widths) {
            let max = u.max_width();
            if !v.is_finite() || !(0.0..=max).contains(&v) {
                return Err(format!(
                    "{} = {} must be between 0 and {max}",
                    u.key(),
                    crate::error::num(v)
                ));
            }
        }
        Ok(())
    }

    /// The perturbation of sample `k` for `seed` (independent of everything else): one uniform
    /// draw in [−1, 1] per input, in the order of [`inputs`], from the `k`-th stream of a
    /// ChaCha8 generator seeded with `seed`.
    pub(crate) fn sample(&self, seed: u64, k: u64) -> Perturbation {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(k);
        let mut values = Vec::with_capacity(inputs().len());
        for (u, &w) in UNCERTAINTIES.iter().zip(&self.widths) {
            let draws: Vec<f64> = (0..u.inputs().len())
                .map(|_| rng.gen::<f64>() * 2.0 - 1.0)
                .collect();
            values.extend(u.sample(w, &draws));
        }
        Perturbation {
            widths: self.widths.clone(),
            values,
        }
    }
}

impl Serialize for Uncertainties {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.widths.len()))?;
        for (u, w) in UNCERTAINTIES.iter().zip(&self.widths) {
            m.serialize_entry(u.key(), w)?;
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for Uncertainties {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Uncertainties;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a table of uncertainties")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Uncertainties, A::Error> {
                let mut u = Uncertainties::default();
                let mut seen = vec![false; UNCERTAINTIES.len()];
                while let Some(key) = map.next_key::<String>()? {
                    let i = keys()
                        .iter()
                        .position(|k| *k == key)
                        .ok_or_else(|| de::Error::unknown_field(&key, keys()))?;
                    if std::mem::replace(&mut seen[i], true) {
                        return Err(de::Error::duplicate_field(keys()[i]));
                    }
                    u.widths[i] = map.next_value()?;
                }
                Ok(u)
            }
        }
        d.deserialize_map(V)
    }
}

/// One sampled set of differences from the model: the value of every input, and the widths it
/// was drawn with.
#[derive(Debug, Clone, PartialEq)]
pub struct Perturbation {
    /// The widths of [`UNCERTAINTIES`] the sample was drawn with.
    pub widths: Vec<f64>,
    /// The inputs' values, in the order of [`inputs`] (events as 0/1).
    pub values: Vec<f64>,
}

impl Perturbation {
    /// The scalar inputs, in the order of [`inputs`].
    pub fn inputs(&self) -> &[f64] {
        &self.values
    }

    /// The value of the input `name`.
    pub fn input(&self, name: &str) -> Option<f64> {
        inputs()
            .iter()
            .position(|n| *n == name)
            .map(|i| self.values[i])
    }

    /// Each uncertainty with its width and its values.
    fn entries(&self) -> impl Iterator<Item = (&'static dyn Uncertainty, f64, &[f64])> + '_ {
        let mut at = 0;
        UNCERTAINTIES.iter().zip(&self.widths).map(move |(&u, &w)| {
            let n = u.inputs().len();
            let v = &self.values[at..at + n];
            at += n;
            (u, w, v)
        })
    }

    /// The design and the model as the perturbed robot is built. The start height is clipped as
    /// the reference clips it, to the changed legs.
    pub(crate) fn apply(&self, d: &ResolvedDesign) -> (ResolvedDesign, ModelVariation) {
        let mut p = d.clone();
        let mut model = ModelVariation::REFERENCE;
        for (u, w, v) in self.entries() {
            u.apply(w, v, &mut p, &mut model);
        }
        let legs = &p.design.legs;
        let (lo, hi) = ((legs.l1 - legs.l2).abs(), legs.l1 + legs.l2 - 0.01);
        p.z0 = p.z0.max(lo).min(hi);
        (p, model)
    }

    /// Set the value of the input `name` (for tests and what-ifs); false if there is none.
    pub fn set_input(&mut self, name: &str, value: f64) -> bool {
        match inputs().iter().position(|n| *n == name) {
            Some(i) => {
                self.values[i] = value;
                true
            }
            None => false,
        }
    }
}

/// One design evaluated on one perturbed model, scored by `scoring` (a physics that rejects
/// non-physical jumps: strict, or strict with the ideal source for comparison).
pub(crate) fn evaluate_perturbed(
    name: &str,
    d: &ResolvedDesign,
    p: &Perturbation,
    scoring: &Scoring,
) -> Evaluation {
    let (built, model) = p.apply(d);
    crate::sim::evaluate_varied(name, &built, &model, scoring)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::cost::CostWeights;

    #[test]
    fn samples_depend_on_the_seed_and_index_only() {
        let u = Uncertainties::default();
        assert_eq!(u.sample(3, 7), u.sample(3, 7));
        assert_ne!(u.sample(3, 7), u.sample(3, 8));
        assert_ne!(u.sample(3, 7), u.sample(4, 7));
        // 16 inputs of the model and the hips, 3 of the motors' electrical side and 2 of the
        // rotors.
        assert_eq!(inputs().len(), 21);
        assert_eq!(u.sample(3, 7).values.len(), 21);
        // Within their ranges.
        for k in 0..200 {
            let p = u.sample(1, k);
            let x = |n: &str| p.input(n).unwrap();
            assert!((0.7..=1.3).contains(&x("friction_scale")));
            let tc = x("contact_timeconst_s");
            assert!((0.01..=0.04).contains(&tc), "{tc}");
            assert!(x("start_height_change_m").abs() <= 0.005);
            for l in ["l1_change_m", "l2_change_m", "l3_change_m"] {
                assert!(x(l).abs() <= 0.0005);
            }
            // A sag of up to 15 %, a coil up to 60 K warmer.
            assert!((0.85..=1.0).contains(&x("supply_scale")));
            for t in ["coil_temperature_rise_l_k", "coil_temperature_rise_r_k"] {
                assert!((0.0..=60.0).contains(&x(t)));
            }
            // Reflected inertia within a factor of two either way.
            for r in ["rotor_inertia_scale_l", "rotor_inertia_scale_r"] {
                assert!((0.5..=2.0).contains(&x(r)), "{}", x(r));
            }
        }
        // Changing one width leaves the other draws alone.
        let v = u.clone().with("friction", 0.0).unwrap();
        let (a, b) = (u.sample(1, 0), v.sample(1, 0));
        assert_eq!(b.input("friction_scale"), Some(1.0));
        assert_eq!(
            a.input("start_height_change_m"),
            b.input("start_height_change_m")
        );
    }

    #[test]
    fn no_uncertainty_reproduces_the_unperturbed_jump_exactly() {
        let d = crate::test_support::nominal();
        let w = CostWeights::default();
        let plain = crate::sim::evaluate("nominal", &d, &Scoring::strict(w), None);
        for k in 0..3 {
            let p = Uncertainties::none().sample(9, k);
            let (built, model) = p.apply(&d);
            assert_eq!(model, ModelVariation::REFERENCE);
            assert_eq!(built, d);
            assert_eq!(
                evaluate_perturbed("nominal", &d, &p, &Scoring::strict(w)),
                plain
            );
        }
    }

    #[test]
    fn the_applied_design_carries_the_changes() {
        let d = crate::test_support::nominal();
        let mut p = Uncertainties::none().sample(0, 0);
        for (name, v) in [
            ("actuator_mass_scale_l", 1.1),
            ("actuator_mass_scale_r", 0.9),
            ("efficiency_change_l", 0.05),
            ("efficiency_change_r", -0.01),
            ("torque_constant_scale_l", 1.05),
            ("start_height_change_m", 0.002),
            ("l1_change_m", 0.001),
        ] {
            assert!(p.set_input(name, v), "{name}");
        }
        let (a, model) = p.apply(&d);
        assert_eq!(model, ModelVariation::REFERENCE);
        assert!((a.left.mass_kg - 0.853 * 1.1).abs() < 1e-12);
        assert!((a.right.mass_kg - 0.853 * 0.9).abs() < 1e-12);
        // 0.952 + 0.05 is capped at 1.
        assert_eq!(a.left.efficiency, 1.0);
        assert!((a.right.efficiency - 0.942).abs() < 1e-12);
        assert!((a.left.torque_limit_nm - 1.05 * d.left.torque_limit_nm).abs() < 1e-12);
        assert!((a.design.legs.l1 - 0.298).abs() < 1e-12);
        assert!((a.z0 - (d.z0 + 0.002)).abs() < 1e-12);
    }

    #[test]
    fn the_file_reads_keys_of_the_list_and_refuses_others() {
        let u: Uncertainties = toml::from_str("friction = 0.1\nfine_timestep = 0\n").unwrap();
        assert_eq!(u.get("friction"), Some(0.1));
        assert_eq!(u.get("fine_timestep"), Some(0.0));
        assert_eq!(u.get("link_mass"), Some(0.1));
        let e = toml::from_str::<Uncertainties>("wind = 3\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("unknown field `wind`") && e.contains("`friction`"),
            "{e}"
        );
        assert_eq!(
            Uncertainties::default()
                .with("link_mass", -0.1)
                .unwrap()
                .validate(),
            Err("link_mass = -0.1 must be between 0 and 0.99".to_string())
        );
        // summary.json keeps the keys in the list's order.
        let json = serde_json::to_string(&Uncertainties::default()).unwrap();
        assert!(json.starts_with(r#"{"friction":0.3,"contact_softness":1.0,"link_mass":0.1,"#));
    }
}
