//! `energy_total_j`: positive actuator work over the whole episode, flight and the hold before
//! the start included, counted as the reference counts `energy_j` (dt·max(0, u·q̇) per hip). A
//! figure for comparison with `energy_j` (the push-off only); it is not checked.

use super::check::{AuditStep, Check, Measure};
use crate::sim::jump::Jump;

/// The whole episode's positive actuator work.
#[derive(Debug)]
pub(crate) struct TotalWork;

#[derive(Default)]
struct Sum(f64);

impl Measure for Sum {
    fn step(&mut self, s: &AuditStep<'_>) {
        self.0 += s.work;
    }

    fn finish(&mut self) -> Option<f64> {
        Some(self.0)
    }
}

impl Check for TotalWork {
    fn key(&self) -> &'static str {
        "energy_total_j"
    }
    fn label(&self) -> &'static str {
        "total work"
    }
    fn unit(&self) -> &'static str {
        "J"
    }
    fn digits(&self) -> usize {
        3
    }
    fn measure(&self, _gravity: [f64; 3]) -> Box<dyn Measure> {
        Box::new(Sum::default())
    }
    fn unmeasured(&self) -> Option<f64> {
        Some(0.0)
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
