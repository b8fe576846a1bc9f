//! Box bounds by a smooth boundary transformation.
//!
//! Choice: the piecewise linear–quadratic transformation that pycma uses by default
//! (`BoundTransform`, "BoxConstraintsLinQuadTransformation"), not a penalty. CMA-ES samples and
//! adapts an unbounded internal point y; the evaluated point is x = T(y), which always lies in
//! the box. T is the identity in the middle of each interval, quadratic near each bound (C¹ at
//! the junctions, flat at the bound), and periodic outside (mirrored), so no sample is ever
//! rejected or projected and the distribution stays Gaussian in the internal space.
//!
//! For an interval [l, u] the quadratic zones have widths
//! a_l = min((u − l)/2, (1 + |l|)/20) and a_u = min((u − l)/2, (1 + |u|)/20) (pycma's values);
//! for [0, 1] that is a_l = 0.05 and a_u = 0.1. With s = y folded into [l − a_l, u + a_u]:
//!
//! - s < l + a_l:          T = l + (s − (l − a_l))² / (4 a_l)
//! - l + a_l ≤ s ≤ u − a_u: T = s
//! - s > u − a_u:          T = u − (s − (u + a_u))² / (4 a_u)
//!
//! Folding: y is reduced modulo the period r = 2 (u − l + a_l + a_u) into [l − a_l, l − a_l + r)
//! and mirrored at u + a_u.

use serde::{Deserialize, Serialize};

use super::CmaesError;

/// The boundary transformation for a box Π [lower_i, upper_i].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BoundTransform {
    lower: Vec<f64>,
    upper: Vec<f64>,
    al: Vec<f64>,
    au: Vec<f64>,
}

impl BoundTransform {
    /// The transformation for the box with the given lower and upper bounds (same length,
    /// finite, lower < upper).
    pub fn new(lower: &[f64], upper: &[f64]) -> Result<Self, CmaesError> {
        if lower.len() != upper.len() {
            return Err(CmaesError::Config(format!(
                "bounds: {} lower bounds but {} upper bounds",
                lower.len(),
                upper.len()
            )));
        }
        for (i, (&l, &u)) in lower.iter().zip(upper).enumerate() {
            if !(l.is_finite() && u.is_finite() && l < u) {
                return Err(CmaesError::Config(format!(
                    "bounds of coordinate {i}: need finite lower < upper, got [{l}, {u}]"
                )));
            }
        }
        let al = lower
            .iter()
            .zip(upper)
            .map(|(&l, &u)| ((u - l) / 2.0).min((1.0 + l.abs()) / 20.0))
            .collect();
        let au = lower
            .iter()
            .zip(upper)
            .map(|(&l, &u)| ((u - l) / 2.0).min((1.0 + u.abs()) / 20.0))
            .collect();
        Ok(BoundTransform {
            lower: lower.to_vec(),
            upper: upper.to_vec(),
            al,
            au,
        })
    }

    /// Number of coordinates.
    pub fn dim(&self) -> usize {
        self.lower.len()
    }

    /// Lower bounds.
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }

    /// Upper bounds.
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }

    /// Whether `x` lies in the box (inclusive).
    pub fn contains(&self, x: &[f64]) -> bool {
        x.len() == self.dim()
            && x.iter()
                .zip(self.lower.iter().zip(&self.upper))
                .all(|(v, (l, u))| v >= l && v <= u)
    }

    /// T_i(y): the point of [lower_i, upper_i] for the internal coordinate `y`.
    pub fn transform_coord(&self, i: usize, y: f64) -> f64 {
        let (l, u, al, au) = (self.lower[i], self.upper[i], self.al[i], self.au[i]);
        if !y.is_finite() {
            // Cannot happen for finite strategy state; keep the result inside the box anyway.
            return if y == f64::INFINITY { u } else { l };
        }
        let start = l - al;
        let period = 2.0 * (u - l + al + au);
        let mut s = start + (y - start).rem_euclid(period);
        if s > u + au {
            s = 2.0 * (u + au) - s;
        }
        let x = if s < l + al {
            l + (s - start).powi(2) / (4.0 * al)
        } else if s > u - au {
            u - (s - (u + au)).powi(2) / (4.0 * au)
        } else {
            s
        };
        x.clamp(l, u)
    }

    /// The internal coordinate that maps to `x ∈ [lower_i, upper_i]` (the inverse of
    /// [`transform_coord`](Self::transform_coord) on its principal branch); used for x0.
    pub fn inverse_coord(&self, i: usize, x: f64) -> f64 {
        let (l, u, al, au) = (self.lower[i], self.upper[i], self.al[i], self.au[i]);
        let x = x.clamp(l, u);
        if x < l + al {
            l - al + 2.0 * (al * (x - l)).sqrt()
        } else if x > u - au {
            u + au - 2.0 * (au * (u - x)).sqrt()
        } else {
            x
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identity_in_the_middle_and_inside_everywhere() {
        let t = BoundTransform::new(&[0.0, -2.0], &[1.0, 5.0]).unwrap();
        assert_eq!(t.transform_coord(0, 0.5), 0.5);
        assert_eq!(t.transform_coord(1, 1.25), 1.25);
        for k in -2000..2000 {
            let y = k as f64 * 0.0137;
            let x0 = t.transform_coord(0, y);
            let x1 = t.transform_coord(1, y * 7.0);
            assert!((0.0..=1.0).contains(&x0), "{y} -> {x0}");
            assert!((-2.0..=5.0).contains(&x1), "{y} -> {x1}");
        }
        assert_eq!(t.transform_coord(0, 1e300), t.transform_coord(0, 1e300));
        assert!((0.0..=1.0).contains(&t.transform_coord(0, -1e17)));
    }

    #[test]
    fn continuous_and_c1_at_the_junctions() {
        let t = BoundTransform::new(&[0.0], &[1.0]).unwrap();
        // Junctions of [0, 1]: 0.05 (lower) and 0.9 (upper); bound values reached at −0.05, 1.1.
        for j in [0.05, 0.9, -0.05, 1.1] {
            let h = 1e-7;
            let left = t.transform_coord(0, j - h);
            let mid = t.transform_coord(0, j);
            let right = t.transform_coord(0, j + h);
            assert!(
                (left - mid).abs() < 2e-7 && (right - mid).abs() < 2e-7,
                "{j}"
            );
        }
        assert!((t.transform_coord(0, -0.05) - 0.0).abs() < 1e-15);
        assert!((t.transform_coord(0, 1.1) - 1.0).abs() < 1e-15);
        // Slope 1 at the junction (C¹): finite-difference derivative on both sides.
        let h = 1e-6;
        let d_in = (t.transform_coord(0, 0.05 + h) - t.transform_coord(0, 0.05)) / h;
        let d_out = (t.transform_coord(0, 0.05) - t.transform_coord(0, 0.05 - h)) / h;
        assert!(
            (d_in - 1.0).abs() < 1e-6 && (d_out - 1.0).abs() < 1e-4,
            "{d_in} {d_out}"
        );
        // Mirror symmetry beyond the lower bound: T(l − a_l − d) = T(l − a_l + d).
        for d in [0.01, 0.03, 0.2] {
            let a = t.transform_coord(0, -0.05 - d);
            let b = t.transform_coord(0, -0.05 + d);
            assert!((a - b).abs() < 1e-12, "{d}: {a} {b}");
        }
    }

    #[test]
    fn inverse_round_trips() {
        let t = BoundTransform::new(&[0.0, 4.0], &[1.0, 25.0]).unwrap();
        for k in 0..=100 {
            let x = k as f64 / 100.0;
            let back = t.transform_coord(0, t.inverse_coord(0, x));
            assert!((back - x).abs() < 1e-12, "{x} {back}");
            let g = 4.0 + 21.0 * x;
            let back = t.transform_coord(1, t.inverse_coord(1, g));
            assert!((back - g).abs() < 1e-12, "{g} {back}");
        }
    }

    #[test]
    fn rejects_bad_boxes() {
        assert!(BoundTransform::new(&[0.0], &[0.0]).is_err());
        assert!(BoundTransform::new(&[0.0], &[f64::INFINITY]).is_err());
        assert!(BoundTransform::new(&[0.0, 1.0], &[1.0]).is_err());
    }
}
