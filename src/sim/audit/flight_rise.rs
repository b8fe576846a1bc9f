//! `flight_rise_m`: how high the robot's centre of mass rises in its flight, above its height
//! where the flight starts ([`super::check::Flight`]); 0 after a takeoff with no flight,
//! `None` without a takeoff.
//!
//! The published feasibility asks a jump of at least [`MIN_HEIGHT`], but counts it from the
//! crouched start pose: a robot meets it by standing up on the ground, and searches found
//! designs that shuffle or fall forward along the floor for most of a second and then leave it
//! for a few steps, the distance made on the ground (docs/audit.md, "Jumps that are not
//! jumps"). Strict physics counts the same minimum in the flight itself.

use super::check::{AuditStep, Check, Flight, Measure};
use crate::sim::cost::MIN_HEIGHT;
use crate::sim::jump::Jump;

/// The flight's rise.
#[derive(Debug)]
pub(crate) struct FlightRise;

struct Rise(Flight);

impl Measure for Rise {
    fn step(&mut self, s: &AuditStep<'_>) {
        self.0.step(s);
    }

    fn finish(&mut self) -> Option<f64> {
        self.0.rise()
    }
}

impl Check for FlightRise {
    fn key(&self) -> &'static str {
        "flight_rise_m"
    }
    fn label(&self) -> &'static str {
        "flight rise"
    }
    fn unit(&self) -> &'static str {
        "m"
    }
    fn digits(&self) -> usize {
        4
    }
    fn measure(&self, _gravity: [f64; 3]) -> Box<dyn Measure> {
        Box::new(Rise(Flight::default()))
    }
    fn limit(&self, value: f64, _jump: &Jump) -> Option<(f64, f64)> {
        // A minimum: the error is 1 tolerance at the minimum and 2 for no rise at all, so that
        // `excess` ranks a shortfall like the other checks' excesses.
        Some((2.0 * MIN_HEIGHT - value, MIN_HEIGHT))
    }
    fn reason(&self, value: f64, _tolerance: f64) -> String {
        format!(
            "not a jump: the COM rises {value:.4} m in flight (at least {MIN_HEIGHT}, the published minimum height)"
        )
    }
    fn rank(&self) -> u32 {
        5
    }
}
