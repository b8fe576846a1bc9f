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
//!
//! Every one can be changed (or set to zero) in a TOML file (`--perturb`, [`Uncertainties`]);
//! with all of them zero every sample reproduces the unperturbed jump exactly.

pub mod outputs;
pub mod stats;

use std::path::Path;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::design::ResolvedDesign;
use crate::sim::cost::CostWeights;
use crate::sim::model::ModelVariation;
use crate::sim::{Evaluation, Scoring};

/// The contact time constant MuJoCo uses when a model gives none [s].
pub const MUJOCO_CONTACT_TIMECONST: f64 = 0.02;

/// How much each quantity may differ between the model and a built robot. Relative widths are
/// fractions (0.1 = ±10 %); zero means "not varied".
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Uncertainties {
    /// Half-width of the sliding-friction factor: μ × U[1 − a, 1 + a].
    pub friction: f64,
    /// Contact time constant: 0.02 s × exp U[−ln(1 + a), ln(1 + a)] (a = 1: a factor of two).
    pub contact_softness: f64,
    /// Half-width of the link-mass factors (thighs, shanks).
    pub link_mass: f64,
    /// Half-width of the actuator-mass factors (per side).
    pub actuator_mass: f64,
    /// Half-width of the efficiency change, absolute (per side; the result is at most 1).
    pub efficiency: f64,
    /// Half-width of the torque-constant factors (per side): the torque limit scales with it.
    pub torque_constant: f64,
    /// Half-width of the start-height change [m].
    pub start_height_m: f64,
    /// Half-width of the change of each link length l1, l2, l3 [m].
    pub link_length_m: f64,
    /// Probability of a one-period control delay.
    pub control_delay: f64,
    /// Probability of the 0.5 ms time step (control held over two steps).
    pub fine_timestep: f64,
}

impl Default for Uncertainties {
    fn default() -> Self {
        Uncertainties {
            friction: 0.3,
            contact_softness: 1.0,
            link_mass: 0.10,
            actuator_mass: 0.05,
            efficiency: 0.02,
            torque_constant: 0.10,
            start_height_m: 0.005,
            link_length_m: 0.0005,
            control_delay: 0.5,
            fine_timestep: 0.5,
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
    pub const NONE: Uncertainties = Uncertainties {
        friction: 0.0,
        contact_softness: 0.0,
        link_mass: 0.0,
        actuator_mass: 0.0,
        efficiency: 0.0,
        torque_constant: 0.0,
        start_height_m: 0.0,
        link_length_m: 0.0,
        control_delay: 0.0,
        fine_timestep: 0.0,
    };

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

    /// Check the ranges: finite, non-negative; relative widths below 1 (friction, masses,
    /// torque constant), probabilities at most 1.
    pub fn validate(&self) -> Result<(), String> {
        let checks: [(&str, f64, f64); 10] = [
            ("friction", self.friction, 0.99),
            ("contact_softness", self.contact_softness, 10.0),
            ("link_mass", self.link_mass, 0.99),
            ("actuator_mass", self.actuator_mass, 0.99),
            ("efficiency", self.efficiency, 0.5),
            ("torque_constant", self.torque_constant, 0.99),
            ("start_height_m", self.start_height_m, 0.1),
            ("link_length_m", self.link_length_m, 0.05),
            ("control_delay", self.control_delay, 1.0),
            ("fine_timestep", self.fine_timestep, 1.0),
        ];
        for (name, v, max) in checks {
            if !v.is_finite() || !(0.0..=max).contains(&v) {
                return Err(format!(
                    "{name} = {} must be between 0 and {max}",
                    crate::error::num(v)
                ));
            }
        }
        Ok(())
    }

    /// The perturbation of sample `k` for `seed` (independent of everything else).
    pub fn sample(&self, seed: u64, k: u64) -> Perturbation {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(k);
        // Every draw is made whatever the width, so that changing one uncertainty leaves the
        // others' values in place.
        let mut u = move || -> f64 { rng.gen::<f64>() * 2.0 - 1.0 };
        let rel = |a: f64, x: f64| 1.0 + a * x;
        let friction = rel(self.friction, u());
        let soft = u();
        let thigh = rel(self.link_mass, u());
        let shank = rel(self.link_mass, u());
        let act = [rel(self.actuator_mass, u()), rel(self.actuator_mass, u())];
        let eff = [self.efficiency * u(), self.efficiency * u()];
        let kt = [
            rel(self.torque_constant, u()),
            rel(self.torque_constant, u()),
        ];
        let dz0 = self.start_height_m * u();
        let dl = [
            self.link_length_m * u(),
            self.link_length_m * u(),
            self.link_length_m * u(),
        ];
        let delay = (u() + 1.0) / 2.0 < self.control_delay;
        let fine = (u() + 1.0) / 2.0 < self.fine_timestep;
        Perturbation {
            friction_scale: friction,
            contact_timeconst: (self.contact_softness > 0.0).then(|| {
                MUJOCO_CONTACT_TIMECONST * ((1.0 + self.contact_softness).ln() * soft).exp()
            }),
            link_mass_scale: [thigh, shank],
            actuator_mass_scale: act,
            efficiency_change: eff,
            torque_constant_scale: kt,
            start_height_change_m: dz0,
            link_length_change_m: dl,
            control_delay: delay,
            fine_timestep: fine,
        }
    }
}

/// One sampled set of differences from the model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Perturbation {
    /// Factor on the sliding friction.
    pub friction_scale: f64,
    /// Contact time constant [s] (`None`: MuJoCo's default, not varied).
    pub contact_timeconst: Option<f64>,
    /// Factors on the thigh and shank masses.
    pub link_mass_scale: [f64; 2],
    /// Factors on the left and right actuator masses.
    pub actuator_mass_scale: [f64; 2],
    /// Change of the left and right gearbox efficiencies.
    pub efficiency_change: [f64; 2],
    /// Factors on the left and right motor torque constants (and torque limits).
    pub torque_constant_scale: [f64; 2],
    /// Change of the start height [m].
    pub start_height_change_m: f64,
    /// Changes of l1, l2, l3 [m].
    pub link_length_change_m: [f64; 3],
    /// One control period of delay.
    pub control_delay: bool,
    /// The 0.5 ms time step.
    pub fine_timestep: bool,
}

/// Names of the perturbation's scalar inputs, in the order of [`Perturbation::inputs`] (the
/// columns of `robustness.csv` and the rows of the sensitivity ranking).
pub const INPUTS: [&str; 16] = [
    "friction_scale",
    "contact_timeconst_s",
    "thigh_mass_scale",
    "shank_mass_scale",
    "actuator_mass_scale_l",
    "actuator_mass_scale_r",
    "efficiency_change_l",
    "efficiency_change_r",
    "torque_constant_scale_l",
    "torque_constant_scale_r",
    "start_height_change_m",
    "l1_change_m",
    "l2_change_m",
    "l3_change_m",
    "control_delay",
    "fine_timestep",
];

impl Perturbation {
    /// The scalar inputs, in the order of [`INPUTS`] (booleans as 0/1).
    pub fn inputs(&self) -> [f64; 16] {
        [
            self.friction_scale,
            self.contact_timeconst.unwrap_or(MUJOCO_CONTACT_TIMECONST),
            self.link_mass_scale[0],
            self.link_mass_scale[1],
            self.actuator_mass_scale[0],
            self.actuator_mass_scale[1],
            self.efficiency_change[0],
            self.efficiency_change[1],
            self.torque_constant_scale[0],
            self.torque_constant_scale[1],
            self.start_height_change_m,
            self.link_length_change_m[0],
            self.link_length_change_m[1],
            self.link_length_change_m[2],
            f64::from(u8::from(self.control_delay)),
            f64::from(u8::from(self.fine_timestep)),
        ]
    }

    /// The design as the perturbed robot is built: lengths, start height, actuator masses,
    /// efficiencies and torque limits changed. Changing a length moves its link mass with it
    /// (through the link-mass table); the start height is clipped as the reference clips it.
    pub fn apply_to(&self, d: &ResolvedDesign) -> ResolvedDesign {
        let mut p = d.clone();
        let legs = &mut p.design.legs;
        legs.l1 += self.link_length_change_m[0];
        legs.l2 += self.link_length_change_m[1];
        legs.l3 += self.link_length_change_m[2];
        let (lo, hi) = ((legs.l1 - legs.l2).abs(), legs.l1 + legs.l2 - 0.01);
        p.z0 = (d.z0 + self.start_height_change_m).max(lo).min(hi);
        for (s, a) in [&mut p.left, &mut p.right].into_iter().enumerate() {
            a.mass_kg *= self.actuator_mass_scale[s];
            a.efficiency = (a.efficiency + self.efficiency_change[s]).min(1.0);
            a.torque_limit_nm *= self.torque_constant_scale[s];
        }
        p
    }

    /// The model-side part of the perturbation.
    pub fn variation(&self) -> ModelVariation {
        ModelVariation {
            substeps: if self.fine_timestep { 2 } else { 1 },
            control_delay: usize::from(self.control_delay),
            friction_scale: self.friction_scale,
            contact_timeconst: self.contact_timeconst,
            link_mass_scale: self.link_mass_scale,
        }
    }
}

/// One design evaluated on one perturbed model, judged in strict physics with `weights`.
pub fn evaluate_perturbed(
    name: &str,
    d: &ResolvedDesign,
    p: &Perturbation,
    weights: &CostWeights,
) -> Evaluation {
    crate::sim::evaluate_varied(
        name,
        &p.apply_to(d),
        &p.variation(),
        &Scoring::strict(*weights),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_depend_on_the_seed_and_index_only() {
        let u = Uncertainties::default();
        assert_eq!(u.sample(3, 7), u.sample(3, 7));
        assert_ne!(u.sample(3, 7), u.sample(3, 8));
        assert_ne!(u.sample(3, 7), u.sample(4, 7));
        // Within their ranges.
        for k in 0..200 {
            let p = u.sample(1, k);
            assert!((0.7..=1.3).contains(&p.friction_scale));
            let tc = p.contact_timeconst.unwrap();
            assert!((0.01..=0.04).contains(&tc), "{tc}");
            assert!(p.start_height_change_m.abs() <= 0.005);
            assert!(p.link_length_change_m.iter().all(|d| d.abs() <= 0.0005));
        }
        // Changing one width leaves the other draws alone.
        let v = Uncertainties { friction: 0.0, ..u };
        let (a, b) = (u.sample(1, 0), v.sample(1, 0));
        assert_eq!(b.friction_scale, 1.0);
        assert_eq!(a.start_height_change_m, b.start_height_change_m);
    }

    #[test]
    fn no_uncertainty_reproduces_the_unperturbed_jump_exactly() {
        let d = crate::test_support::nominal();
        let w = CostWeights::default();
        let plain = crate::sim::evaluate("nominal", &d, &Scoring::strict(w), None);
        for k in 0..3 {
            let p = Uncertainties::NONE.sample(9, k);
            assert_eq!(p.variation(), ModelVariation::REFERENCE);
            assert_eq!(evaluate_perturbed("nominal", &d, &p, &w), plain);
        }
    }

    #[test]
    fn the_applied_design_carries_the_changes() {
        let d = crate::test_support::nominal();
        let p = Perturbation {
            friction_scale: 1.0,
            contact_timeconst: None,
            link_mass_scale: [1.0, 1.0],
            actuator_mass_scale: [1.1, 0.9],
            efficiency_change: [0.05, -0.01],
            torque_constant_scale: [1.05, 1.0],
            start_height_change_m: 0.002,
            link_length_change_m: [0.001, 0.0, 0.0],
            control_delay: false,
            fine_timestep: false,
        };
        let a = p.apply_to(&d);
        assert!((a.left.mass_kg - 0.853 * 1.1).abs() < 1e-12);
        assert!((a.right.mass_kg - 0.853 * 0.9).abs() < 1e-12);
        // 0.952 + 0.05 is capped at 1.
        assert_eq!(a.left.efficiency, 1.0);
        assert!((a.right.efficiency - 0.942).abs() < 1e-12);
        assert!((a.left.torque_limit_nm - 1.05 * d.left.torque_limit_nm).abs() < 1e-12);
        assert!((a.design.legs.l1 - 0.298).abs() < 1e-12);
        assert!((a.z0 - (d.z0 + 0.002)).abs() < 1e-12);
    }
}
