//! Statistics of a robustness study: percentiles of the jump, the share of physical jumps, the
//! sensitivity ranking (standardized regression coefficients), and paired comparisons.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::{inputs, Perturbation};
use crate::sim::cost::Energy;
use crate::sim::Evaluation;
use crate::stats::quantile;

/// P5, P10, P50, P90 and P95 of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Percentiles {
    pub p5: f64,
    pub p10: f64,
    pub p50: f64,
    pub p90: f64,
    pub p95: f64,
}

impl Percentiles {
    /// The percentiles of `v` (NumPy's linear interpolation), or `None` if it is empty.
    pub(crate) fn of(v: &[f64]) -> Option<Percentiles> {
        Some(Percentiles {
            p5: quantile(v, 0.05)?,
            p10: quantile(v, 0.10)?,
            p50: quantile(v, 0.50)?,
            p90: quantile(v, 0.90)?,
            p95: quantile(v, 0.95)?,
        })
    }
}

/// The effect of one input on the jump distance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sensitivity {
    /// The input (a column of `robustness.csv`).
    pub input: String,
    /// Its standardized regression coefficient: the change of |X|, in standard deviations of
    /// |X|, for one standard deviation of the input, the others held.
    pub src: f64,
}

/// The summary of one design over all samples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignSummary {
    /// The design's name.
    pub name: String,
    /// Number of samples.
    pub samples: usize,
    /// The unperturbed jump.
    pub unperturbed: Evaluation,
    /// Share of the samples that make a physical jump (feasible in strict physics).
    pub physical_share: f64,
    /// |X| over all samples, a sample without a physical jump counting 0 m \[m\].
    pub distance_m: Percentiles,
    /// Energy over the physical jumps \[J\] (`None`: none): the study's energy (`--energy`).
    pub energy_j: Option<Percentiles>,
    /// The inputs ranked by |SRC|, largest first (inputs that do not vary are left out).
    pub sensitivity: Vec<Sensitivity>,
    /// R² of the linear model behind the SRCs (how much of the spread it explains).
    pub r2: f64,
}

/// |X| of a sample: its distance if it is a physical jump, else 0.
pub(crate) fn physical_distance(e: &Evaluation) -> f64 {
    if e.feasible {
        e.jump.distance_m.abs()
    } else {
        0.0
    }
}

/// The summary of `evals` (one per perturbation of `perts`, same order), its energies `energy`.
pub(crate) fn summarize(
    name: &str,
    unperturbed: &Evaluation,
    perts: &[Perturbation],
    evals: &[Evaluation],
    energy: Energy,
) -> DesignSummary {
    let n = evals.len();
    let x: Vec<f64> = evals.iter().map(physical_distance).collect();
    let e: Vec<f64> = evals
        .iter()
        .filter(|e| e.feasible)
        .map(|e| energy.of(&e.jump))
        .collect();
    let (sensitivity, r2) = src(perts, &x);
    DesignSummary {
        name: name.to_string(),
        samples: n,
        unperturbed: unperturbed.clone(),
        physical_share: e.len() as f64 / n.max(1) as f64,
        distance_m: Percentiles::of(&x).unwrap_or(Percentiles {
            p5: 0.0,
            p10: 0.0,
            p50: 0.0,
            p90: 0.0,
            p95: 0.0,
        }),
        energy_j: Percentiles::of(&e),
        sensitivity,
        r2,
    }
}

/// Standardized regression coefficients of `y` on the perturbation inputs, ranked by magnitude,
/// and the R² of the fit. Inputs that do not vary are left out; with fewer samples than inputs
/// or a constant `y` there is no ranking (and R² is 0).
pub(crate) fn src(perts: &[Perturbation], y: &[f64]) -> (Vec<Sensitivity>, f64) {
    let n = y.len();
    let cols: Vec<(usize, Vec<f64>)> = (0..inputs().len())
        .map(|j| (j, perts.iter().map(|p| p.inputs()[j]).collect::<Vec<f64>>()))
        .collect();
    let standardize = |v: &[f64]| -> Option<Vec<f64>> {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        let sd = (v.iter().map(|a| (a - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt();
        (sd > 1e-12 * m.abs().max(1.0)).then(|| v.iter().map(|a| (a - m) / sd).collect())
    };
    let varying: Vec<(usize, Vec<f64>)> = cols
        .into_iter()
        .filter_map(|(j, c)| standardize(&c).map(|s| (j, s)))
        .collect();
    let Some(ys) = standardize(y) else {
        return (Vec::new(), 0.0);
    };
    let k = varying.len();
    if k == 0 || n <= k + 1 {
        return (Vec::new(), 0.0);
    }
    let a = DMatrix::from_fn(n, k, |i, j| varying[j].1[i]);
    let b = DVector::from_vec(ys.clone());
    let svd = a.clone().svd(true, true);
    let Ok(beta) = svd.solve(&b, 1e-12) else {
        return (Vec::new(), 0.0);
    };
    let resid = &b - &a * &beta;
    let r2 = 1.0 - resid.norm_squared() / b.norm_squared();
    let mut out: Vec<Sensitivity> = varying
        .iter()
        .zip(beta.iter())
        .map(|((j, _), &s)| Sensitivity {
            input: inputs()[*j].to_string(),
            src: s,
        })
        .collect();
    out.sort_by(|p, q| q.src.abs().total_cmp(&p.src.abs()));
    (out, r2)
}

/// A paired comparison of design `b` against design `a` on the same perturbations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Paired {
    /// The design compared.
    pub name: String,
    /// The design it is compared with.
    pub against: String,
    /// Share of the samples in which it jumps farther (physical |X|, failures 0 m).
    pub farther_share: f64,
    /// Median of its |X| minus the other's, sample by sample \[m\].
    pub median_distance_difference_m: f64,
}

/// Compare `b` with `a`, sample by sample.
pub(crate) fn paired(a_name: &str, a: &[Evaluation], b_name: &str, b: &[Evaluation]) -> Paired {
    let d: Vec<f64> = a
        .iter()
        .zip(b)
        .map(|(x, y)| physical_distance(y) - physical_distance(x))
        .collect();
    Paired {
        name: b_name.to_string(),
        against: a_name.to_string(),
        farther_share: d.iter().filter(|v| **v > 0.0).count() as f64 / d.len().max(1) as f64,
        median_distance_difference_m: crate::stats::median(&d).unwrap_or(0.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robustness::Uncertainties;

    #[test]
    fn src_recovers_a_known_linear_dependence() {
        // y = 3·friction − 100·start height: SRC ∝ (3σ_f, −100σ_z)/σ_y.
        let u = Uncertainties::default();
        let perts: Vec<Perturbation> = (0..400).map(|k| u.sample(2, k)).collect();
        let y: Vec<f64> = perts
            .iter()
            .map(|p| {
                3.0 * p.input("friction_scale").unwrap()
                    - 100.0 * p.input("start_height_change_m").unwrap()
            })
            .collect();
        let (s, r2) = src(&perts, &y);
        assert!(r2 > 1.0 - 1e-9, "{r2}");
        assert_eq!(s[0].input, "friction_scale");
        assert_eq!(s[1].input, "start_height_change_m");
        assert!(s[1].src < 0.0);
        // Uniform widths: σ_f = 0.3/√3, σ_z = 0.005/√3, so the SRCs are in the ratio
        // 3·0.3 : 100·0.005 = 0.9 : 0.5 (up to sampling), and the rest are ~0.
        let ratio = s[0].src / -s[1].src;
        assert!((ratio - 1.8).abs() < 0.25, "{ratio}");
        assert!(s[2].src.abs() < 1e-9, "{s:?}");
    }

    #[test]
    fn percentiles_and_pairs() {
        let p = Percentiles::of(&[1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
        // NumPy: percentile([1..5], 5) = 1.2, 50 → 3, 95 → 4.8.
        assert!((p.p5 - 1.2).abs() < 1e-12 && p.p50 == 3.0 && (p.p95 - 4.8).abs() < 1e-12);
        assert_eq!(Percentiles::of(&[]), None);
    }
}
