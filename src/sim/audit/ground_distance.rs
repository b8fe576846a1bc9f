//! `ground_distance_m`: how far the robot's centre of mass moves forward between the start of
//! the push-off and takeoff, on the ground. `None` without a takeoff.

use super::check::{AuditEvent, AuditStep, Check, Measure};
use crate::sim::jump::Jump;

/// The push-off's ground distance.
#[derive(Debug)]
pub(crate) struct GroundDistance;

#[derive(Default)]
struct Push {
    x_start: Option<f64>,
    distance: Option<f64>,
}

impl Measure for Push {
    fn step(&mut self, s: &AuditStep<'_>) {
        match s.event {
            Some(AuditEvent::Start { .. }) => self.x_start = Some(s.com[0]),
            Some(AuditEvent::Takeoff { .. }) => {
                self.distance = self.x_start.map(|x0| s.com[0] - x0);
            }
            None => {}
        }
    }

    fn finish(&mut self) -> Option<f64> {
        self.distance
    }
}

impl Check for GroundDistance {
    fn key(&self) -> &'static str {
        "ground_distance_m"
    }
    fn label(&self) -> &'static str {
        "ground distance"
    }
    fn unit(&self) -> &'static str {
        "m"
    }
    fn digits(&self) -> usize {
        3
    }
    fn measure(&self, _gravity: [f64; 3]) -> Box<dyn Measure> {
        Box::new(Push::default())
    }
    fn limit(&self, _value: f64, _jump: &Jump) -> Option<(f64, f64)> {
        None
    }
    fn reason(&self, _value: f64, _tolerance: f64) -> String {
        String::new()
    }
    fn rank(&self) -> u32 {
        u32::MAX
    }
}
