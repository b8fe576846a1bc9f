//! The acceleration of the whole robot's centre of mass in flight (`com_accel_x_mps2`,
//! `com_accel_z_mps2`): a least-squares parabola through its positions (MuJoCo's `subtree_com`
//! of the world body) over the longest contact-free run of the flight (see
//! [`super::check::FlightRuns`]). A free flight accelerates at g, less the drag of the slides'
//! joint damping (0.1 N·s/m). `None` when the run is shorter than [`MIN_FIT_STEPS`].

use super::check::{AuditStep, Check, FlightRuns, Measure};
use crate::sim::jump::Jump;

/// Fewest contact-free flight steps for the COM fit (20 ms at the 1 ms step).
pub const MIN_FIT_STEPS: usize = 20;

/// Gravity the COM fit is compared with [m/s²] (the model's, MuJoCo's default).
pub const GRAVITY_Z: f64 = -9.81;

// Thresholds. Each was set from the distribution of its figure over 10 000 random designs in the
// paper's bounds, replayed in reference physics with the quarter-step re-simulation (docs/audit.md
// has the tables and histograms, `scripts/audit-study` makes them): far outside what a physical
// jump shows, inside what the artefacts show. None was moved to let a design through.

/// Largest accepted |COM x''| in flight [m/s²]. A free flight has none but the slides' joint
/// damping (0.1 N·s/m, ≤ 0.1 m/s² here): 99 % of the flights without hold chatter are within
/// 0.07, and 99 % of the quarter-step flights within 0.07.
pub(crate) const MAX_COM_ACCEL_X: f64 = 0.3;
/// Largest accepted |COM z'' − g_z| in flight [m/s²]: 3 % of g. 99 % of the flights without hold
/// chatter are within 0.063; the chattering in-air hold spreads it from 0.1 to 9 m/s².
pub(crate) const MAX_COM_ACCEL_Z_ERROR: f64 = 0.3;

/// The COM's flight acceleration along one axis.
#[derive(Debug)]
pub(crate) struct ComAccel {
    vertical: bool,
}

/// Horizontal: x'' against 0.
pub(crate) const X: ComAccel = ComAccel { vertical: false };
/// Vertical: z'' against g.
pub(crate) const Z: ComAccel = ComAccel { vertical: true };

struct Fit {
    runs: FlightRuns,
    vertical: bool,
}

impl Measure for Fit {
    fn step(&mut self, s: &AuditStep<'_>) {
        self.runs.step(s);
    }

    fn finish(&mut self) -> Option<f64> {
        let vertical = self.vertical;
        let run = self.runs.finish();
        if run.samples.len() < MIN_FIT_STEPS {
            return None;
        }
        let pts: Vec<(f64, f64)> = run
            .samples
            .iter()
            .map(|&(t, x, z)| (t, if vertical { z } else { x }))
            .collect();
        fitted_acceleration(&pts)
    }
}

impl Check for ComAccel {
    fn key(&self) -> &'static str {
        if self.vertical {
            "com_accel_z_mps2"
        } else {
            "com_accel_x_mps2"
        }
    }
    fn label(&self) -> &'static str {
        if self.vertical {
            "COM z''"
        } else {
            "COM x''"
        }
    }
    fn unit(&self) -> &'static str {
        "m/s²"
    }
    fn digits(&self) -> usize {
        2
    }
    fn measure(&self, _gravity: [f64; 3]) -> Box<dyn Measure> {
        Box::new(Fit {
            runs: FlightRuns::default(),
            vertical: self.vertical,
        })
    }
    fn limit(&self, value: f64, _jump: &Jump) -> Option<(f64, f64)> {
        Some(if self.vertical {
            ((value - GRAVITY_Z).abs(), MAX_COM_ACCEL_Z_ERROR)
        } else {
            (value.abs(), MAX_COM_ACCEL_X)
        })
    }
    fn reason(&self, value: f64, tolerance: f64) -> String {
        if self.vertical {
            format!(
                "non-physical: COM z'' {value:.2} m/s² in flight (ballistic {GRAVITY_Z} ± {tolerance})"
            )
        } else {
            format!("non-physical: COM x'' {value:.2} m/s² in flight (ballistic 0 ± {tolerance})")
        }
    }
    fn resimulated(&self) -> bool {
        true
    }
    fn rank(&self) -> u32 {
        // The vertical fit is named first: a floating robot shows there.
        if self.vertical {
            0
        } else {
            1
        }
    }
}

/// Least-squares parabola y ≈ a + b·t + c·t² through `pts`; returns the second derivative 2c.
/// `t` is centred first, so that the normal equations stay well conditioned.
pub(crate) fn fitted_acceleration(pts: &[(f64, f64)]) -> Option<f64> {
    let n = pts.len();
    if n < 3 {
        return None;
    }
    let tm = pts.iter().map(|p| p.0).sum::<f64>() / n as f64;
    // Sums of powers of the centred time and of y times them.
    let (mut s1, mut s2, mut s3, mut s4) = (0.0, 0.0, 0.0, 0.0);
    let (mut y0, mut y1, mut y2) = (0.0, 0.0, 0.0);
    for &(t, y) in pts {
        let u = t - tm;
        let u2 = u * u;
        s1 += u;
        s2 += u2;
        s3 += u2 * u;
        s4 += u2 * u2;
        y0 += y;
        y1 += y * u;
        y2 += y * u2;
    }
    let a = nalgebra::Matrix3::new(n as f64, s1, s2, s1, s2, s3, s2, s3, s4);
    let rhs = nalgebra::Vector3::new(y0, y1, y2);
    let coef = a.lu().solve(&rhs)?;
    Some(2.0 * coef[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fit_recovers_a_parabola() {
        // y = 1 + 2 t − 4.905 t² sampled every ms for 0.3 s: y'' = −9.81.
        let pts: Vec<(f64, f64)> = (0..300)
            .map(|k| {
                let t = 0.5 + k as f64 * 1e-3;
                (t, 1.0 + 2.0 * t - 4.905 * t * t)
            })
            .collect();
        let a = fitted_acceleration(&pts).unwrap();
        assert!((a - -9.81).abs() < 1e-6, "{a}");
        assert_eq!(fitted_acceleration(&pts[..2]), None);
    }
}
