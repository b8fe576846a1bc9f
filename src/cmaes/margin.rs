//! Discrete (grid) coordinates: plain rounding, or CMA-ES with margin.
//!
//! CMA-ES with margin: R. Hamano, S. Saito, M. Nomura, S. Shirakawa, "CMA-ES with Margin:
//! Lower-Bounding Marginal Probability for Mixed-Integer Black-Box Optimization", GECCO 2022.
//! A discrete coordinate j has sorted levels v_0 < … < v_{K−1}; a continuous value is encoded as
//! the nearest level (thresholds half-way between levels). Samples are x = m + σ A y with
//! y ~ N(0, C) and a diagonal scaling A (1 for continuous coordinates). After every update the
//! margin correction changes m_j and A_j so that the marginal N(m_j, (σ A_j)² C_jj) puts
//! probability at least α on leaving the level of m_j (α/2 on each side of an inner level, α
//! towards the single neighbour of an edge level). The paper's default margin is α = 1/(n λ).

use serde::{Deserialize, Serialize};

pub use crate::search_space::Discrete;

/// Margin correction of the paper for one discrete coordinate `d`: given the mean `m` and the
/// marginal standard deviation `s = σ A_j √C_jj`, returns the corrected mean and standard
/// deviation.
pub(crate) fn margin_correct(d: &Discrete, m: f64, s: f64, alpha: f64) -> (f64, f64) {
    if !(s > 0.0 && s.is_finite() && m.is_finite()) {
        return (m, s);
    }
    let k = d.level_index(m);
    let k_max = d.levels.len() - 1;
    if k == 0 || k == k_max {
        // Edge level: a single neighbouring threshold t. If the probability to cross it is
        // below α, move the mean towards t until it is exactly α (A unchanged).
        let (t, dir) = if k == 0 {
            (d.threshold(0), 1.0)
        } else {
            (d.threshold(k_max - 1), -1.0)
        };
        let p_cross = norm_cdf(-dir * (t - m) / s);
        if p_cross < alpha {
            return (t - dir * s * norm_ppf(1.0 - alpha), s);
        }
        return (m, s);
    }
    // Inner level between thresholds lo < m ≤ hi (in encoding order).
    let (lo, hi) = (d.threshold(k - 1), d.threshold(k));
    let p_low = norm_cdf((lo - m) / s);
    let p_up = 1.0 - norm_cdf((hi - m) / s);
    let half = alpha / 2.0;
    if p_low >= half && p_up >= half {
        return (m, s);
    }
    let p_mid = 1.0 - p_low - p_up;
    // Raise the tail probabilities to α/2 and take the excess from the components that were
    // above α/2, in proportion to their excess over α/2 (paper, eq. 10–11).
    let pl = p_low.max(half);
    let pu = p_up.max(half);
    let excess = 1.0 - pl - pu - p_mid; // ≤ 0
    let denom = pl + p_mid + pu - 3.0 * half;
    let clamp = |p: f64| p.clamp(1e-12, 0.5 - 1e-12);
    let pl = clamp(pl + excess * (pl - half) / denom);
    let pu = clamp(pu + excess * (pu - half) / denom);
    // Solve lo = m' − s' q_l, hi = m' + s' q_u with q = Φ⁻¹(1 − p).
    let ql = norm_ppf(1.0 - pl);
    let qu = norm_ppf(1.0 - pu);
    let s_new = (hi - lo) / (ql + qu);
    let m_new = (lo * qu + hi * ql) / (ql + qu);
    (m_new, s_new)
}

/// How discrete coordinates are handled.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub enum DiscreteMode {
    /// Plain CMA-ES; the evaluated point is rounded to the nearest level (as the reference does
    /// at decode time).
    #[default]
    Round,
    /// CMA-ES with margin (Hamano et al. 2022); `alpha` is the margin, `None` for the paper's
    /// default 1/(n λ).
    Margin {
        /// Minimum probability of leaving the current level.
        alpha: Option<f64>,
    },
}

/// Standard normal cumulative distribution function Φ(x) = erfc(−x/√2)/2.
pub(crate) fn norm_cdf(x: f64) -> f64 {
    0.5 * erfc(-x / std::f64::consts::SQRT_2)
}

/// Complementary error function, Chebyshev fit with fractional error below 1.2e-7 everywhere
/// (Numerical Recipes, 2nd ed., `erfcc`).
fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let r = t * poly.exp();
    if x >= 0.0 {
        r
    } else {
        2.0 - r
    }
}

/// Inverse of [`norm_cdf`] for p ∈ (0, 1), by bisection on [−40, 40] (monotone, no tuning; used
/// only a few times per generation).
pub(crate) fn norm_ppf(p: f64) -> f64 {
    let (mut lo, mut hi) = (-40.0_f64, 40.0_f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if norm_cdf(mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-13 {
            break;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_cdf_and_quantiles() {
        // Reference values of Φ (tables).
        for (x, p) in [
            (0.0, 0.5),
            (1.0, 0.841_344_746),
            (-1.0, 0.158_655_254),
            (-3.0, 0.001_349_898),
            (1.959_963_985, 0.975),
            (2.575_829_304, 0.995),
        ] {
            assert!((norm_cdf(x) - p).abs() < 2e-7 * p.max(1e-3), "{x}");
        }
        for p in [0.001, 0.025, 0.3, 0.5, 0.9, 0.995] {
            assert!((norm_cdf(norm_ppf(p)) - p).abs() < 1e-9, "{p}");
        }
        assert!((norm_ppf(0.975) - 1.959_963_985).abs() < 1e-5);
    }

    #[test]
    fn encoding_uses_half_way_thresholds() {
        // A grid of six levels on [0, 1]: x = 0, 0.2, …, 1.
        let d = Discrete::uniform(6, 0.0, 1.0, 6);
        assert_eq!(d.levels, vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0]);
        assert_eq!(d.encode(-3.0), 0.0);
        assert_eq!(d.encode(0.099), 0.0);
        assert_eq!(d.encode(0.101), 0.2);
        assert_eq!(d.encode(0.55), 0.6);
        assert_eq!(d.encode(0.95), 1.0);
        assert_eq!(d.encode(7.0), 1.0);
        assert_eq!(d.level_index(0.5), 3);
    }

    #[test]
    fn margin_keeps_the_probability_of_moving() {
        let d = Discrete::grid(0, 0.0, 1.0, 5); // levels 0..4, thresholds 0.5..3.5
        let alpha = 0.02;
        // Inner level, tiny spread: both tails raised to α/2.
        let (m, s) = margin_correct(&d, 2.1, 1e-3, alpha);
        let pl = norm_cdf((1.5 - m) / s);
        let pu = 1.0 - norm_cdf((2.5 - m) / s);
        assert!((pl - alpha / 2.0).abs() < 1e-6 && (pu - alpha / 2.0).abs() < 1e-6);
        assert_eq!(d.level_index(m), 2);
        // Lower edge level, tiny spread: crossing probability raised to α.
        let (m, s) = margin_correct(&d, -0.7, 1e-3, alpha);
        let p = 1.0 - norm_cdf((0.5 - m) / s);
        assert!((p - alpha).abs() < 1e-6 && (s - 1e-3).abs() < 1e-15);
        // Upper edge.
        let (m, s) = margin_correct(&d, 9.0, 0.1, alpha);
        let p = norm_cdf((3.5 - m) / s);
        assert!((p - alpha).abs() < 1e-6);
        // Wide distributions are left alone.
        assert_eq!(margin_correct(&d, 2.1, 0.5, alpha), (2.1, 0.5));
        assert_eq!(margin_correct(&d, 0.2, 0.5, alpha), (0.2, 0.5));
    }
}
