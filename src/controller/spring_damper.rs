//! The virtual-model controller of stage2-jump.md §6.4, the paper's: a spring-damper along the
//! base→foot line plus a torsional spring on the leg angle, mapped to hip torques by τ = JᵀF.

use serde::{Deserialize, Serialize};

use super::api::{Controller, Param, Role, StanceController, StanceInput};

/// The controller kind (parameters K, C, T, l0, α0).
#[derive(Debug)]
pub(crate) struct SpringDamper;

/// Its parameters, in the design file's order. Bounds and x0: stage2-jump.md §8.
pub(crate) const PARAMS: [Param; 5] = [
    Param {
        key: "K",
        doc: "leg spring stiffness [N/m]",
        symbol: "K",
        table_head: "K",
        digits: 1,
        role: Role::Gain,
        bounds_paper: (50.0, 1000.0),
        bounds_reference: (50.0, 1000.0),
        x0: 550.0,
        min: Some(0.0),
    },
    Param {
        key: "C",
        doc: "leg damping [N·s/m]",
        symbol: "C",
        table_head: "C",
        digits: 1,
        role: Role::Gain,
        bounds_paper: (0.0, 10.0),
        bounds_reference: (0.0, 10.0),
        x0: 5.0,
        min: Some(0.0),
    },
    Param {
        key: "T",
        doc: "torsional stiffness on the leg angle [N·m/rad]",
        symbol: "T",
        table_head: "T",
        digits: 1,
        role: Role::Gain,
        bounds_paper: (10.0, 50.0),
        bounds_reference: (10.0, 50.0),
        x0: 30.0,
        min: Some(0.0),
    },
    Param {
        key: "l0",
        doc: "spring rest length [m] (0 is allowed: the published bounds include it)",
        symbol: "l0",
        table_head: "l0 (m)",
        digits: 2,
        role: Role::SetPoint,
        bounds_paper: (0.2, 7.0),
        bounds_reference: (0.0, 10.0),
        x0: 5.0,
        min: Some(0.0),
    },
    Param {
        key: "alpha0",
        doc: "leg-angle set point [rad], from the downward vertical, positive with the foot ahead",
        symbol: "α0",
        table_head: "α0 (rad)",
        digits: 2,
        role: Role::SetPoint,
        bounds_paper: (-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2),
        bounds_reference: (-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2),
        x0: 0.0,
        min: None,
    },
];

const KEYS: [&str; 5] = ["K", "C", "T", "l0", "alpha0"];

impl Controller for SpringDamper {
    fn name(&self) -> &'static str {
        "spring-damper"
    }
    fn params(&self) -> &'static [Param] {
        &PARAMS
    }
    fn keys(&self) -> &'static [&'static str] {
        &KEYS
    }
    fn stance(&self, values: &[f64]) -> Box<dyn StanceController> {
        Box::new(VirtualSpringDamper::from_values(values))
    }
}

/// Intermediate terms of the virtual spring-damper, for inspection and tests.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct VirtualTerms {
    /// Leg length |e − b| \[m\].
    pub length: f64,
    /// Leg-length rate as the reference computes it [m/s].
    pub length_rate: f64,
    /// Leg angle from the downward vertical \[rad\].
    pub alpha: f64,
    /// Spring-damper force along the leg \[N\].
    pub spring_force: f64,
    /// Torsional term T·(α0 − α) [N·m].
    pub torsion: f64,
    /// Virtual force at the foot (world x, y, z) \[N\].
    pub force: [f64; 3],
    /// Hip torques (left, right) = Jᵀ F at the hip dofs [N·m].
    pub torques: [f64; 2],
}

/// The stance law with its values.
///
/// Reference behaviour kept deliberately (each a quirk of the published code):
/// * l̇ is the world velocity of the **left** tip projected on the leg direction, not d|e − b|/dt;
/// * J is the mean of the two open-chain tip Jacobians, not the closed-chain five-bar Jacobian;
/// * gravity compensation is off.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct VirtualSpringDamper {
    /// Leg spring stiffness [N/m].
    pub k: f64,
    /// Leg damping [N·s/m].
    pub c: f64,
    /// Torsional stiffness [N·m/rad].
    pub t: f64,
    /// Spring rest length \[m\].
    pub l0: f64,
    /// Leg-angle set point \[rad\].
    pub alpha0: f64,
}

impl VirtualSpringDamper {
    /// The law for values in the order of [`PARAMS`].
    pub(crate) fn from_values(v: &[f64]) -> VirtualSpringDamper {
        VirtualSpringDamper {
            k: v[0],
            c: v[1],
            t: v[2],
            l0: v[3],
            alpha0: v[4],
        }
    }

    /// All intermediate terms for one input.
    pub(crate) fn terms(&self, s: &StanceInput<'_>) -> VirtualTerms {
        let nv = s.qvel.len();
        let e = [
            (s.left_tip[0] + s.right_tip[0]) / 2.0,
            (s.left_tip[1] + s.right_tip[1]) / 2.0,
            (s.left_tip[2] + s.right_tip[2]) / 2.0,
        ];
        let v = [e[0] - s.base[0], e[1] - s.base[1], e[2] - s.base[2]];
        let length = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let u = [v[0] / length, v[1] / length, v[2] / length];
        // l̇ = u · (J_L · qvel)
        let mut tip_vel = [0.0; 3];
        for (r, tv) in tip_vel.iter_mut().enumerate() {
            *tv = (0..nv).map(|c| s.jac_left[r * nv + c] * s.qvel[c]).sum();
        }
        let length_rate = u[0] * tip_vel[0] + u[1] * tip_vel[1] + u[2] * tip_vel[2];
        let spring_force = self.k * (self.l0 - length) - self.c * length_rate;
        let alpha = u[0].atan2(-u[2]);
        let torsion = self.t * (self.alpha0 - alpha);
        let n = [-u[2], 0.0, u[0]];
        let force = [
            -spring_force * u[0] - (torsion / length) * n[0],
            -spring_force * u[1] - (torsion / length) * n[1],
            -spring_force * u[2] - (torsion / length) * n[2],
        ];
        let mut torques = [0.0; 2];
        for (t, &dof) in torques.iter_mut().zip(&s.hip_dofs) {
            *t = (0..3)
                .map(|r| ((s.jac_left[r * nv + dof] + s.jac_right[r * nv + dof]) / 2.0) * force[r])
                .sum();
        }
        VirtualTerms {
            length,
            length_rate,
            alpha,
            spring_force,
            torsion,
            force,
            torques,
        }
    }
}

impl StanceController for VirtualSpringDamper {
    fn stance_torques(&self, input: &StanceInput<'_>) -> [f64; 2] {
        self.terms(input).torques
    }
}
