//! `ballistic_error_m`: the distance between the COM at the end of the flight's longest
//! contact-free run and where a ballistic flight from its start (COM position, and velocity from
//! `mj_subtreeVel`) puts it. `None` without a flight.

use super::check::{AuditStep, Check, FlightRuns, Measure};
use crate::sim::jump::Jump;

/// Ballistic landing error of the COM: this much \[m\] plus [`MAX_BALLISTIC_ERROR_PER_M`] of the
/// jump's distance (the slides' drag over long flights; the largest error of a quarter-step
/// flight is 0.17 m, in a flight of over a second). From the study of docs/audit.md.
pub(crate) const MAX_BALLISTIC_ERROR: f64 = 0.02;
/// The distance-proportional part of the ballistic tolerance [m per m of jump].
pub(crate) const MAX_BALLISTIC_ERROR_PER_M: f64 = 0.05;

/// The ballistic landing check.
#[derive(Debug)]
pub(crate) struct Ballistic;

struct Flight {
    runs: FlightRuns,
    gravity: [f64; 3],
}

impl Measure for Flight {
    fn step(&mut self, s: &AuditStep<'_>) {
        self.runs.step(s);
    }

    fn finish(&mut self) -> Option<f64> {
        let g = self.gravity;
        let run = self.runs.finish();
        match (run.samples.first(), run.samples.last(), run.v0) {
            (Some(&(ta, xa, za)), Some(&(tb, xb, zb)), Some(v)) => {
                let dt = tb - ta;
                let px = xa + v[0] * dt + 0.5 * g[0] * dt * dt;
                let pz = za + v[2] * dt + 0.5 * g[2] * dt * dt;
                Some((xb - px).hypot(zb - pz))
            }
            _ => None,
        }
    }
}

impl Check for Ballistic {
    fn key(&self) -> &'static str {
        "ballistic_error_m"
    }
    fn label(&self) -> &'static str {
        "ballistic error"
    }
    fn unit(&self) -> &'static str {
        "m"
    }
    fn digits(&self) -> usize {
        4
    }
    fn measure(&self, gravity: [f64; 3]) -> Box<dyn Measure> {
        Box::new(Flight {
            runs: FlightRuns::default(),
            gravity,
        })
    }
    fn limit(&self, value: f64, jump: &Jump) -> Option<(f64, f64)> {
        Some((
            value,
            MAX_BALLISTIC_ERROR + MAX_BALLISTIC_ERROR_PER_M * jump.distance_m.abs(),
        ))
    }
    fn reason(&self, value: f64, tolerance: f64) -> String {
        format!(
            "non-physical: COM lands {value:.3} m from its ballistic flight (at most {tolerance:.3})"
        )
    }
    fn resimulated(&self) -> bool {
        true
    }
    fn rank(&self) -> u32 {
        2
    }
}
