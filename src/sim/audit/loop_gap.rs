//! `loop_gap_max_m`: the largest distance between the two shank tips over the episode (the
//! `connect` constraint keeps them together; it is soft and lets them drift a little).

use super::check::{AuditStep, Check, Measure};
use crate::sim::jump::Jump;

/// Largest accepted tip-to-tip gap of the loop closure \[m\]. The `connect` constraint is soft
/// (solref 0.01 s) and opens under 100-J push-offs: 4.6 cm is the largest gap of a ballistic,
/// chatter-free flight (docs/audit.md).
pub(crate) const MAX_LOOP_GAP: f64 = 0.05;

/// The five-bar loop's largest opening.
#[derive(Debug)]
pub(crate) struct LoopGap;

#[derive(Default)]
struct Gap(f64);

impl Measure for Gap {
    fn step(&mut self, s: &AuditStep<'_>) {
        let [a, b] = s.tips;
        let gap = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
        self.0 = self.0.max(gap);
    }

    fn finish(&mut self) -> Option<f64> {
        Some(self.0)
    }
}

impl Check for LoopGap {
    fn key(&self) -> &'static str {
        "loop_gap_max_m"
    }
    fn label(&self) -> &'static str {
        "loop gap"
    }
    fn unit(&self) -> &'static str {
        "m"
    }
    fn digits(&self) -> usize {
        4
    }
    fn measure(&self, _gravity: [f64; 3]) -> Box<dyn Measure> {
        Box::new(Gap::default())
    }
    fn unmeasured(&self) -> Option<f64> {
        Some(0.0)
    }
    fn limit(&self, value: f64, _jump: &Jump) -> Option<(f64, f64)> {
        Some((value, MAX_LOOP_GAP))
    }
    fn reason(&self, value: f64, tolerance: f64) -> String {
        format!("non-physical: the leg loop opens {value:.3} m (at most {tolerance})")
    }
    fn rank(&self) -> u32 {
        4
    }
}
