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

use super::problem::CmaesError;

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
        assert!((0.0..=1.0).contains(&t.transform_coord(0, 1e300)));
        assert!((0.0..=1.0).contains(&t.transform_coord(0, -1e17)));
    }

    /// T(y) worked out by hand from the formula of pycma's BoxConstraintsLinQuadTransformation
    /// with the margin widths the module documents, a = min((u − l)/2, (1 + |bound|)/20)
    /// (pycma's `margin_width1`): x = l + (y − (l − a_l))²/(4 a_l) below l + a_l,
    /// x = u − (y − (u + a_u))²/(4 a_u) above u − a_u, identity between, mirrored at l − a_l and
    /// u + a_u with period 2 (u − l + a_l + a_u). pycma 4.6 itself gives the same numbers with
    /// `cma.transformations.linquad_margin_width = margin_width1` (checked). Note that pycma
    /// 4.6's default is `margin_width2`, max(1, |bound|)/20, which on [0, 1] gives a_u = 0.05
    /// and, for example, T(1.0) = 0.9875 instead of 0.975.
    #[test]
    fn values_of_the_linear_quadratic_formula_worked_out_by_hand() {
        let t = BoundTransform::new(&[0.0, 4.0, -2.0], &[1.0, 25.0, 5.0]).unwrap();
        let cases: [(usize, f64, f64); 23] = [
            // [0, 1]: a_l = min(0.5, 1/20) = 0.05, a_u = min(0.5, 2/20) = 0.1, period 2.3.
            (0, 0.5, 0.5),
            (0, 0.05, 0.05),    // junctions: identity from l + a_l …
            (0, 0.9, 0.9),      // … to u − a_u
            (0, 0.0, 0.0125),   // 0.05²/(4·0.05)
            (0, 0.02, 0.0245),  // 0.07²/0.2
            (0, -0.05, 0.0),    // l − a_l maps to l
            (0, -0.1, 0.0125),  // mirrored at −0.05 onto 0.0
            (0, 0.95, 0.94375), // 1 − 0.15²/0.4
            (0, 1.0, 0.975),    // 1 − 0.1²/0.4
            (0, 1.1, 1.0),      // u + a_u maps to u
            (0, 1.2, 0.975),    // mirrored at 1.1 onto 1.0
            (0, 2.8, 0.5),      // 0.5 + one period
            (0, -1.2, 1.0),     // 1.1 − one period
            (0, 7.0, 0.1),      // 0.1 + three periods
            // [4, 25]: a_l = min(10.5, 5/20) = 0.25, a_u = min(10.5, 26/20) = 1.3.
            (1, 4.0, 4.0625), // 4 + 0.25²/1
            (1, 3.75, 4.0),
            (1, 10.0, 10.0),
            (1, 25.0, 24.675), // 25 − 1.3²/5.2
            (1, 26.3, 25.0),
            // [−2, 5]: a_l = min(3.5, 3/20) = 0.15, a_u = min(3.5, 6/20) = 0.3, period 14.9.
            (2, -2.0, -1.9625), // −2 + 0.15²/0.6
            (2, 5.0, 4.925),    // 5 − 0.3²/1.2
            (2, 5.3, 5.0),
            (2, -9.0, 4.7), // −9 + 14.9 = 5.9, mirrored at 5.3 onto 4.7
        ];
        for (i, y, want) in cases {
            let x = t.transform_coord(i, y);
            assert!((x - want).abs() < 1e-12, "T_{i}({y}) = {x}, want {want}");
        }
        // The inverse on the principal branch: l − a_l + 2√(a_l (x − l)) in the lower zone,
        // u + a_u − 2√(a_u (u − x)) in the upper one.
        for (i, x, want) in [
            (0, 0.0125, 0.0), // −0.05 + 2√(0.05·0.0125)
            (0, 0.975, 1.0),  // 1.1 − 2√(0.1·0.025)
            (0, 0.5, 0.5),
            (1, 4.0625, 4.0),  // 3.75 + 2√(0.25·0.0625)
            (1, 24.675, 25.0), // 26.3 − 2√(1.3·0.325)
            (2, -2.0, -2.15),
        ] {
            let y = t.inverse_coord(i, x);
            assert!((y - want).abs() < 1e-12, "T_{i}⁻¹({x}) = {y}, want {want}");
        }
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
        // Mirror symmetry beyond the lower bound: T(l − a_l ∓ d) = d²/(4 a_l) for d ≤ 2 a_l,
        // and the identity's value beyond (−0.05 + 0.2 = 0.15).
        for (d, want) in [(0.01, 0.0005), (0.03, 0.0045), (0.2, 0.15)] {
            let a = t.transform_coord(0, -0.05 - d);
            let b = t.transform_coord(0, -0.05 + d);
            assert!(
                (a - want).abs() < 1e-12 && (b - want).abs() < 1e-12,
                "{d}: {a} {b}"
            );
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
