//! `pushoff_work_j`: the positive work of the hips over the whole push-off, from its start to
//! takeoff, counted as the reference counts `energy_j` (dt·max(0, u·q̇) per hip) but at every
//! step of the push-off. The published energy counts only the steps in which the base moves
//! up (stage2-jump.md §6.6). `None` without a takeoff.
//!
//! Strict physics rejects a jump whose published energy misses more of this work than
//! [`MAX_UNCOUNTED_SHARE`] of it (or [`MAX_UNCOUNTED`], whichever is larger): its energy is not
//! the energy of its push-off. Searches find such jumps: the legs push while the body sinks or
//! falls forward, and 0.24 m hops report 0.01 J. Over 28 603 physical designs of the searches
//! that found them, 25 487 miss less than 5 % of their work (most nothing), one misses 5–10 %, 135 miss
//! 10–35 %, and 2 962 miss 90 % or more (docs/audit.md, "Jumps that are not jumps").

use super::check::{AuditEvent, AuditStep, Check, Measure};
use crate::sim::jump::Jump;

/// Work the published energy may miss: this much \[J\], or [`MAX_UNCOUNTED_SHARE`] of the
/// push-off's work, whichever is larger (the tolerance of the energy balance, whose
/// distribution sits in the same gap).
pub const MAX_UNCOUNTED: f64 = 0.1;
/// The share of the push-off's work the published energy may miss.
pub const MAX_UNCOUNTED_SHARE: f64 = 0.1;

/// The push-off's work.
#[derive(Debug)]
pub(crate) struct PushoffWork;

#[derive(Default)]
struct Sum {
    work: f64,
    total: Option<f64>,
}

impl Measure for Sum {
    fn step(&mut self, s: &AuditStep<'_>) {
        if let Some(AuditEvent::Takeoff { .. }) = s.event {
            self.total = Some(self.work);
        }
        if s.stance {
            self.work += s.work;
        }
    }

    fn finish(&mut self) -> Option<f64> {
        self.total
    }
}

impl Check for PushoffWork {
    fn key(&self) -> &'static str {
        "pushoff_work_j"
    }
    fn label(&self) -> &'static str {
        "push-off work"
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
    fn limit(&self, value: f64, jump: &Jump) -> Option<(f64, f64)> {
        Some((
            value - jump.energy_j,
            MAX_UNCOUNTED.max(MAX_UNCOUNTED_SHARE * value),
        ))
    }
    fn reason(&self, value: f64, tolerance: f64) -> String {
        format!(
            "energy not counted: the published energy misses more than {tolerance:.2} J of the hips' {value:.2} J of positive push-off work"
        )
    }
    fn rank(&self) -> u32 {
        7
    }
}
