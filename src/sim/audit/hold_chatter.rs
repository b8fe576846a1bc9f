//! `hold_flip_share`: how often the in-air hold's torque changes sign, the larger of the two
//! hips' shares of the flight's consecutive steps (the phase machine's air phase); `None`
//! without two air steps.
//!
//! The reference holds the hips in the air with a PD of 300/30 N·m/rad, computed at the 1 ms
//! control period from the state one step old. On a hip with little inertia that loop is
//! unstable (kd·dt/J near or above 2): the torque flips sign at nearly every step, the
//! semi-implicit step turns the flipping torque into a net push on the COM (the floating robots
//! of docs/audit.md), and the motors draw tens of joules in the air. With the rotors' and gears'
//! inertia on the hips most holds are smooth, but some low-inertia hips still chatter. A real
//! driver closes its position loop at 10 kHz or more on fresh encoder readings and would hold
//! such a leg still; an oscillation near the 1 ms loop's Nyquist rate is the model's, not the
//! robot's behaviour, so strict physics does not take such a jump as a result.
//!
//! The line: over 4 000 random designs of the paper's Case C bounds (`scripts/random-designs
//! 4000 7`, `fivebar batch`, strict physics), 2 491 have a flight. Their shares have two modes:
//! 2 178 below 0.05 (a smooth hold changes sign a few times as the legs settle) and 20 above
//! 0.8; 10 lie between 0.5 and 0.8. A share above [`MAX_HOLD_FLIP_SHARE`] means the torque flips
//! at least every other step, a 250 Hz oscillation or faster: the line sits in the valley
//! between the modes. It is the reason strict physics gives for 22 of the 4 000 designs
//! (docs/audit.md).

use super::check::{AuditStep, Check, Measure};
use crate::sim::jump::Jump;

/// The largest share of the flight's steps at which a hip's hold torque may change sign.
pub const MAX_HOLD_FLIP_SHARE: f64 = 0.5;

/// The in-air hold's chatter.
#[derive(Debug)]
pub(crate) struct HoldChatter;

#[derive(Default)]
struct Flips {
    steps: usize,
    flips: [usize; 2],
    prev: [f64; 2],
}

impl Measure for Flips {
    fn step(&mut self, s: &AuditStep<'_>) {
        if !s.in_air {
            return;
        }
        // The first air step has no predecessor: its stored torque is 0, which flips nothing.
        for h in 0..2 {
            if s.ctrl[h] * self.prev[h] < 0.0 {
                self.flips[h] += 1;
            }
        }
        self.prev = s.ctrl;
        self.steps += 1;
    }

    fn finish(&mut self) -> Option<f64> {
        if self.steps < 2 {
            return None;
        }
        let most = self.flips[0].max(self.flips[1]);
        Some(most as f64 / (self.steps - 1) as f64)
    }
}

impl Check for HoldChatter {
    fn key(&self) -> &'static str {
        "hold_flip_share"
    }
    fn label(&self) -> &'static str {
        "in-air hold flips"
    }
    fn unit(&self) -> &'static str {
        ""
    }
    fn digits(&self) -> usize {
        3
    }
    fn measure(&self, _gravity: [f64; 3]) -> Box<dyn Measure> {
        Box::new(Flips::default())
    }
    fn limit(&self, value: f64, _jump: &Jump) -> Option<(f64, f64)> {
        Some((value, MAX_HOLD_FLIP_SHARE))
    }
    fn reason(&self, value: f64, tolerance: f64) -> String {
        format!(
            "the in-air hold chatters: a hip torque changes sign on {:.0} % of the flight's steps \
             (at most {:.0} %), an oscillation of the 1 ms control loop, not of the robot",
            100.0 * value,
            100.0 * tolerance
        )
    }
    fn resimulated(&self) -> bool {
        true
    }
    fn rank(&self) -> u32 {
        7
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step(ctrl: [f64; 2], in_air: bool) -> AuditStep<'static> {
        AuditStep {
            time: 0.0,
            com: [0.0; 3],
            tips: [[0.0; 3]; 2],
            floor_contact: false,
            floor_force: false,
            in_air,
            stance: false,
            work: 0.0,
            hip_q: [0.0; 2],
            ctrl,
            com_velocity: None,
            event: None,
            qvel: &[],
        }
    }

    #[test]
    fn counts_sign_changes_between_air_steps_of_the_worse_hip() {
        let mut m = HoldChatter.measure([0.0, 0.0, -9.81]);
        // On the ground a flipping torque does not count.
        m.step(&step([5.0, 1.0], false));
        m.step(&step([-5.0, 1.0], false));
        // Five air steps: the left hip flips 4 times, the right once.
        for (l, r) in [
            (1.0, 1.0),
            (-1.0, 1.0),
            (1.0, -1.0),
            (-1.0, -1.0),
            (1.0, -1.0),
        ] {
            m.step(&step([l, r], true));
        }
        assert_eq!(m.finish(), Some(1.0));
        let mut one = HoldChatter.measure([0.0, 0.0, -9.81]);
        one.step(&step([1.0, 1.0], true));
        assert_eq!(one.finish(), None);
        assert_eq!(HoldChatter.limit(0.6, &Jump::NONE), Some((0.6, 0.5)));
    }
}
