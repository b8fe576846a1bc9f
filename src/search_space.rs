//! The search space every solver searches: a box [lower, upper] with optional discrete (grid)
//! coordinates, and the repair that turns a sampled point into the point that is evaluated.
//! The CMA-ES ([`crate::cmaes`], configured with [`crate::cmaes::SolverConfig::with_space`]) and
//! the multi-objective solvers ([`crate::moo`]) take the same [`SearchSpace`]; the co-design
//! problem gives its own ([`crate::codesign::setup::Setup::search_space`]).

use nalgebra::DVector;
use serde::{Deserialize, Serialize};

/// A discrete coordinate of the search space: `index` takes only the values in `levels`
/// (strictly increasing, at least two). Values between levels are encoded to the nearest level.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Discrete {
    /// 0-based coordinate index.
    pub index: usize,
    /// The allowed values, strictly increasing.
    pub levels: Vec<f64>,
}

impl Discrete {
    /// The regular grid lo, lo + step, …, lo + (count − 1)·step on coordinate `index`.
    pub fn grid(index: usize, lo: f64, step: f64, count: usize) -> Self {
        Discrete {
            index,
            levels: (0..count).map(|k| lo + step * k as f64).collect(),
        }
    }

    /// `count` levels spread evenly over [lo, hi] (lo + (hi − lo)·k/(count − 1), so that the
    /// end points are exact), e.g. the motor grid `uniform(6, 0.0, 1.0, 6)` = 0, 0.2, …, 1.
    pub fn uniform(index: usize, lo: f64, hi: f64, count: usize) -> Self {
        let last = count.saturating_sub(1).max(1) as f64;
        Discrete {
            index,
            levels: (0..count)
                .map(|k| lo + (hi - lo) * k as f64 / last)
                .collect(),
        }
    }

    /// Check the coordinate for a space of dimension `n`: in range, at least two levels,
    /// finite and strictly increasing.
    pub fn validate(&self, n: usize) -> Result<(), String> {
        if self.index >= n {
            return Err(format!(
                "discrete coordinate {} is out of range (dimension {n})",
                self.index
            ));
        }
        if self.levels.len() < 2 {
            return Err(format!(
                "discrete coordinate {} needs at least 2 levels, got {}",
                self.index,
                self.levels.len()
            ));
        }
        if self.levels.iter().any(|v| !v.is_finite())
            || self.levels.windows(2).any(|w| w[0] >= w[1])
        {
            return Err(format!(
                "levels of discrete coordinate {} must be finite and strictly increasing",
                self.index
            ));
        }
        Ok(())
    }

    /// Threshold k, half-way between levels k and k + 1.
    pub fn threshold(&self, k: usize) -> f64 {
        0.5 * (self.levels[k] + self.levels[k + 1])
    }

    /// Index of the level that `x` encodes to (nearest level; a value exactly on a threshold
    /// goes to the upper level).
    pub fn level_index(&self, x: f64) -> usize {
        let k_max = self.levels.len() - 1;
        // Number of thresholds ≤ x (thresholds are increasing).
        let mut lo = 0;
        let mut hi = k_max;
        while lo < hi {
            let mid = (lo + hi) / 2;
            if self.threshold(mid) <= x {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// The level that `x` encodes to.
    pub fn encode(&self, x: f64) -> f64 {
        self.levels[self.level_index(x)]
    }
}

/// Box bounds and discrete coordinates (plain data, serialisable).
///
/// A discrete coordinate takes only the values of its `levels` (strictly increasing, inside the
/// box); a sampled value is evaluated at the nearest level ([`Discrete::encode`], a value exactly
/// half-way goes to the upper level). For fivebar's normalised space: lower = 0, upper = 1 for
/// all 13 coordinates, the motor indices with 6 levels 0, 0.2, …, 1 and the gear ratios with
/// their 211-level 0.1 grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SearchSpace {
    /// Lower bounds.
    pub lower: Vec<f64>,
    /// Upper bounds (each > its lower bound).
    pub upper: Vec<f64>,
    /// Discrete coordinates (at most one entry per coordinate).
    #[serde(default)]
    pub discrete: Vec<Discrete>,
}

impl SearchSpace {
    /// The box [lower, upper] with no discrete coordinate.
    pub fn new(lower: Vec<f64>, upper: Vec<f64>) -> Self {
        SearchSpace {
            lower,
            upper,
            discrete: Vec::new(),
        }
    }

    /// The unit box [0, 1]^n.
    pub fn unit(n: usize) -> Self {
        SearchSpace::new(vec![0.0; n], vec![1.0; n])
    }

    /// The same space with these discrete coordinates.
    pub fn with_discrete(mut self, discrete: Vec<Discrete>) -> Self {
        self.discrete = discrete;
        self
    }

    /// Number of coordinates.
    pub fn dim(&self) -> usize {
        self.lower.len()
    }

    /// Width u_i − l_i of each coordinate.
    pub fn widths(&self) -> Vec<f64> {
        self.lower
            .iter()
            .zip(&self.upper)
            .map(|(l, u)| u - l)
            .collect()
    }

    /// Check the space: at least one coordinate, finite bounds with lower < upper, discrete
    /// coordinates in range, given once, with valid levels inside the bounds.
    pub fn validate(&self) -> Result<(), String> {
        let n = self.dim();
        if n == 0 {
            return Err("the search space has no coordinate".into());
        }
        if self.upper.len() != n {
            return Err(format!(
                "{n} lower bounds but {} upper bounds",
                self.upper.len()
            ));
        }
        for (i, (&l, &u)) in self.lower.iter().zip(&self.upper).enumerate() {
            if !(l.is_finite() && u.is_finite() && l < u) {
                return Err(format!(
                    "bounds of coordinate {i}: need finite lower < upper, got [{l}, {u}]"
                ));
            }
        }
        let mut seen = vec![false; n];
        for d in &self.discrete {
            d.validate(n)?;
            if seen[d.index] {
                return Err(format!("discrete coordinate {} is given twice", d.index));
            }
            seen[d.index] = true;
            let (l, u) = (self.lower[d.index], self.upper[d.index]);
            if d.levels[0] < l || d.levels[d.levels.len() - 1] > u {
                return Err(format!(
                    "levels of discrete coordinate {} leave its bounds [{l}, {u}]",
                    d.index
                ));
            }
        }
        Ok(())
    }

    /// Whether `x` lies in the box (inclusive).
    pub fn contains(&self, x: &[f64]) -> bool {
        x.len() == self.dim()
            && x.iter()
                .zip(self.lower.iter().zip(&self.upper))
                .all(|(v, (l, u))| v >= l && v <= u)
    }

    /// The closest point of the box (coordinate-wise clipping; a NaN becomes the lower bound).
    pub fn clip(&self, x: &DVector<f64>) -> DVector<f64> {
        DVector::from_iterator(
            x.len(),
            x.iter().enumerate().map(|(i, &v)| {
                if v.is_nan() {
                    self.lower[i]
                } else {
                    v.clamp(self.lower[i], self.upper[i])
                }
            }),
        )
    }

    /// The point that is evaluated for a sample `x`: clipped to the box, then every discrete
    /// coordinate at its nearest level.
    pub fn repair(&self, x: &DVector<f64>) -> DVector<f64> {
        let mut y = self.clip(x);
        for d in &self.discrete {
            y[d.index] = d.encode(y[d.index]);
        }
        y
    }

    /// ‖x − clip(x)‖²: the squared distance of `x` to the box (0 inside).
    pub fn box_distance_sq(&self, x: &DVector<f64>) -> f64 {
        let c = self.clip(x);
        (x - c).norm_squared()
    }

    /// A uniformly distributed point of the box.
    pub fn sample_uniform(&self, rng: &mut impl rand::Rng) -> DVector<f64> {
        DVector::from_iterator(
            self.dim(),
            (0..self.dim()).map(|i| rng.gen_range(self.lower[i]..=self.upper[i])),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_grids() {
        assert!(Discrete::grid(3, 0.0, 1.0, 4).validate(3).is_err());
        assert!(Discrete::grid(0, 0.0, 1.0, 1).validate(3).is_err());
        assert!(Discrete {
            index: 0,
            levels: vec![0.0, 0.0]
        }
        .validate(3)
        .is_err());
        // Gear-ratio grid of the co-design problem: 4.0, 4.1, …, 25.0 mapped to [0, 1].
        let g = Discrete::uniform(2, 0.0, 1.0, 211);
        assert!(g.validate(3).is_ok());
        assert!((g.levels[1] - 0.1 / 21.0).abs() < 1e-15 && g.levels[210] == 1.0);
    }

    #[test]
    fn repair_clips_then_rounds_to_the_levels() {
        let s = SearchSpace::unit(3).with_discrete(vec![Discrete::uniform(1, 0.0, 1.0, 6)]);
        s.validate().unwrap();
        let x = DVector::from_vec(vec![-0.5, 0.31, 1.7]);
        let y = s.repair(&x);
        assert_eq!(y.as_slice(), &[0.0, 0.4, 1.0]);
        // 0.09 lies below the first threshold (0.1); 1.3 is clipped to 1 first.
        assert_eq!(s.repair(&DVector::from_vec(vec![0.5, 0.09, 0.5]))[1], 0.0);
        assert_eq!(s.repair(&DVector::from_vec(vec![0.5, 1.3, 0.5]))[1], 1.0);
        // Squared distance to the box: 0.5² + 0.7².
        assert!((s.box_distance_sq(&x) - 0.74).abs() < 1e-15);
        assert_eq!(s.box_distance_sq(&DVector::from_vec(vec![0.5; 3])), 0.0);
    }

    #[test]
    fn validation_refuses_bad_spaces() {
        assert!(SearchSpace::unit(0).validate().is_err());
        assert!(SearchSpace::new(vec![0.0], vec![0.0]).validate().is_err());
        assert!(SearchSpace::new(vec![0.0, 0.0], vec![1.0])
            .validate()
            .is_err());
        let twice = SearchSpace::unit(2).with_discrete(vec![
            Discrete::uniform(0, 0.0, 1.0, 3),
            Discrete::uniform(0, 0.0, 1.0, 4),
        ]);
        assert!(twice.validate().is_err());
        let outside = SearchSpace::unit(2).with_discrete(vec![Discrete::uniform(1, 0.0, 2.0, 3)]);
        assert!(outside.validate().is_err());
        let out_of_range =
            SearchSpace::unit(2).with_discrete(vec![Discrete::uniform(2, 0.0, 1.0, 3)]);
        assert!(out_of_range.validate().is_err());
    }
}
