//! `energy_balance_j`: the gain of kinetic + potential energy from the start of the push-off to
//! takeoff, minus the positive work the hip actuators did over the same steps (each step's
//! control times the hip angle it moved). Joint damping and contacts only take energy out, so a
//! push-off powered by its actuators has a balance ≤ 0 up to integration error; a positive one
//! draws on something else (the feet start 3 cm inside the floor in the reference model; strict
//! physics stands them on it).
//! `None` without a takeoff.

use super::check::{AuditEvent, AuditStep, Check, Measure};
use crate::sim::jump::Jump;

/// Mechanical energy the push-off may gain beyond the actuator work: this much \[J\], or
/// [`MAX_ENERGY_BALANCE_SHARE`] of the counted energy, whichever is larger. In the reference's
/// model, push-offs that start after the third step (the feet have settled out of their initial
/// 3 cm overlap with the floor) gain at most 0.53 J and 7.7 % beyond their work; more is energy
/// drawn from that overlap. Standing on the floor (strict physics), 2 617 random jumps gain at
/// most 0.026 J (docs/audit.md).
pub(crate) const MAX_ENERGY_BALANCE: f64 = 0.1;
/// The share of the counted energy (`energy_j`) the push-off may gain beyond its work.
pub(crate) const MAX_ENERGY_BALANCE_SHARE: f64 = 0.1;

/// The push-off's energy balance.
#[derive(Debug)]
pub(crate) struct EnergyBalance;

#[derive(Default)]
struct Balance {
    work_stance: f64,
    prev_ctrl: [f64; 2],
    prev_hip_q: [f64; 2],
    e_start: Option<f64>,
    balance: Option<f64>,
}

impl Measure for Balance {
    fn step(&mut self, s: &AuditStep<'_>) {
        match s.event {
            // The energies are those of the stale states; the work counted is that of the steps
            // between them: from the step before the start's iteration to the step before
            // takeoff's.
            Some(AuditEvent::Start { energy_j }) => {
                self.e_start = Some(energy_j);
                self.work_stance = 0.0;
            }
            Some(AuditEvent::Takeoff { energy_j }) => {
                if let Some(e0) = self.e_start {
                    self.balance = Some((energy_j - e0) - self.work_stance);
                }
            }
            None => {}
        }
        if s.stance {
            // The work the last step really did: its control times the hip angles it moved
            // (the reference's dt·u·q̇ uses the velocity before the step, which the
            // semi-implicit integrator does not move the angles by).
            self.work_stance += (0..2)
                .map(|h| (self.prev_ctrl[h] * (s.hip_q[h] - self.prev_hip_q[h])).max(0.0))
                .sum::<f64>();
        }
        self.prev_ctrl = s.ctrl;
        self.prev_hip_q = s.hip_q;
    }

    fn finish(&mut self) -> Option<f64> {
        self.balance
    }
}

impl Check for EnergyBalance {
    fn key(&self) -> &'static str {
        "energy_balance_j"
    }
    fn label(&self) -> &'static str {
        "energy balance"
    }
    fn unit(&self) -> &'static str {
        "J"
    }
    fn digits(&self) -> usize {
        3
    }
    fn measure(&self, _gravity: [f64; 3]) -> Box<dyn Measure> {
        Box::new(Balance::default())
    }
    fn limit(&self, value: f64, jump: &Jump) -> Option<(f64, f64)> {
        Some((
            value,
            MAX_ENERGY_BALANCE.max(MAX_ENERGY_BALANCE_SHARE * jump.energy_j),
        ))
    }
    fn reason(&self, value: f64, tolerance: f64) -> String {
        format!(
            "non-physical: the push-off gains {value:.2} J more than the actuators put in (at most {tolerance:.2})"
        )
    }
    fn rank(&self) -> u32 {
        3
    }
}
