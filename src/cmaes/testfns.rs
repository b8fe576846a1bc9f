//! Standard test functions for benchmarking CMA-ES (all with minimum 0).

use std::f64::consts::PI;
use std::fmt;
use std::str::FromStr;

/// Sphere f(x) = Σ x_i², minimum 0 at 0.
pub fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

/// Ellipsoid with condition number 1e6: f(x) = Σ 10^{6 (i−1)/(n−1)} x_i², minimum 0 at 0.
pub fn ellipsoid(x: &[f64]) -> f64 {
    let n = x.len();
    if n == 1 {
        return x[0] * x[0];
    }
    x.iter()
        .enumerate()
        .map(|(i, v)| 10f64.powf(6.0 * i as f64 / (n - 1) as f64) * v * v)
        .sum()
}

/// Rosenbrock f(x) = Σ_{i<n} 100 (x_{i+1} − x_i²)² + (1 − x_i)², minimum 0 at 1.
pub fn rosenbrock(x: &[f64]) -> f64 {
    x.windows(2)
        .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
        .sum()
}

/// Rastrigin f(x) = 10 n + Σ (x_i² − 10 cos 2π x_i), minimum 0 at 0.
pub fn rastrigin(x: &[f64]) -> f64 {
    10.0 * x.len() as f64
        + x.iter()
            .map(|v| v * v - 10.0 * (2.0 * PI * v).cos())
            .sum::<f64>()
}

/// The benchmark functions by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BenchFunction {
    /// [`sphere`]
    Sphere,
    /// [`ellipsoid`]
    Ellipsoid,
    /// [`rosenbrock`]
    Rosenbrock,
    /// [`rastrigin`]
    Rastrigin,
}

impl BenchFunction {
    /// All functions, in the order of the reference table.
    pub const ALL: [BenchFunction; 4] = [
        BenchFunction::Sphere,
        BenchFunction::Ellipsoid,
        BenchFunction::Rosenbrock,
        BenchFunction::Rastrigin,
    ];

    /// Evaluate at `x`.
    pub fn eval(self, x: &[f64]) -> f64 {
        match self {
            BenchFunction::Sphere => sphere(x),
            BenchFunction::Ellipsoid => ellipsoid(x),
            BenchFunction::Rosenbrock => rosenbrock(x),
            BenchFunction::Rastrigin => rastrigin(x),
        }
    }

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            BenchFunction::Sphere => "sphere",
            BenchFunction::Ellipsoid => "ellipsoid",
            BenchFunction::Rosenbrock => "rosenbrock",
            BenchFunction::Rastrigin => "rastrigin",
        }
    }

    /// Default start (x0 = value·1, σ0) of the reference figures: 3·1 and σ0 = 2, except
    /// Rosenbrock 0.1·1 and σ0 = 0.5.
    pub fn default_start(self) -> (f64, f64) {
        match self {
            BenchFunction::Rosenbrock => (0.1, 0.5),
            _ => (3.0, 2.0),
        }
    }
}

impl fmt::Display for BenchFunction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for BenchFunction {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        BenchFunction::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| {
                format!(
                    "unknown function '{s}' (expected sphere, ellipsoid, rosenbrock or rastrigin)"
                )
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values() {
        assert_eq!(sphere(&[1.0, 2.0]), 5.0);
        // Ellipsoid, n = 3: weights 1, 1e3, 1e6.
        assert!((ellipsoid(&[1.0, 1.0, 1.0]) - 1_001_001.0).abs() < 1e-6);
        assert_eq!(rosenbrock(&[1.0; 5]), 0.0);
        assert_eq!(rosenbrock(&[0.0, 0.0]), 1.0);
        assert!(rastrigin(&[0.0; 4]).abs() < 1e-12);
        assert!((rastrigin(&[1.0, 0.0]) - 1.0).abs() < 1e-12);
        assert!((rastrigin(&[0.5]) - 20.25).abs() < 1e-12);
        assert_eq!(
            "rastrigin".parse::<BenchFunction>(),
            Ok(BenchFunction::Rastrigin)
        );
        assert!("griewank".parse::<BenchFunction>().is_err());
    }
}
