//! `flight_time_s`: how long the robot's flight lasts, from its first step to the step in which
//! something pushes on the floor again ([`super::check::Flight`]); 0 after a takeoff with no
//! flight, `None` without a takeoff. Reported, not checked: the flight's rise
//! ([`super::flight_rise`]) is the check. (A minimum flight time of a 1 cm ballistic hop,
//! 2·√(2·0.01/9.81) = 0.090 s, was measured as a second check and dropped: it adds nothing to
//! the rise on the designs that game the phase machine, and rejects real hops whose feet reach
//! the floor a few milliseconds before the COM is back at its takeoff height; docs/audit.md.)

use super::check::{AuditStep, Check, Flight, Measure};
use crate::sim::jump::Jump;

/// The flight time.
#[derive(Debug)]
pub(crate) struct FlightTime;

struct Airborne(Flight);

impl Measure for Airborne {
    fn step(&mut self, s: &AuditStep<'_>) {
        self.0.step(s);
    }

    fn finish(&mut self) -> Option<f64> {
        self.0.duration()
    }
}

impl Check for FlightTime {
    fn key(&self) -> &'static str {
        "flight_time_s"
    }
    fn label(&self) -> &'static str {
        "flight time"
    }
    fn unit(&self) -> &'static str {
        "s"
    }
    fn digits(&self) -> usize {
        3
    }
    fn measure(&self, _gravity: [f64; 3]) -> Box<dyn Measure> {
        Box::new(Airborne(Flight::default()))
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
