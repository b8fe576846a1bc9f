//! Strategy parameters (population size, recombination weights, learning rates) with their
//! default values and sources.

use serde::{Deserialize, Serialize};

use super::problem::CmaesError;

/// The internal strategy parameters of CMA-ES for a dimension `n` and a population size `λ`.
///
/// All values are derived from `n` and `λ` in [`StrategyParams::new`]; the equation numbers refer
/// to Hansen's tutorial (arXiv 1604.00772, v2), table 1 and section "Active CMA-ES".
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StrategyParams {
    /// Dimension n of the search space.
    pub n: usize,
    /// Population size λ.
    pub lambda: usize,
    /// Number of parents μ = ⌊λ/2⌋ (positive weights).
    pub mu: usize,
    /// Recombination weights w_1..w_λ: the first μ are positive and sum to 1, the rest are the
    /// active (negative) weights, scaled as in the tutorial's eq. 53.
    pub weights: Vec<f64>,
    /// Variance-effective selection mass μ_eff = (Σ w_i⁺)² / Σ (w_i⁺)².
    pub mueff: f64,
    /// Cumulation constant c_σ of the step-size path.
    pub c_sigma: f64,
    /// Step-size damping d_σ.
    pub d_sigma: f64,
    /// Cumulation constant c_c of the rank-one path.
    pub c_c: f64,
    /// Rank-one learning rate c_1.
    pub c1: f64,
    /// Rank-μ learning rate c_μ.
    pub c_mu: f64,
    /// Mean learning rate c_m.
    pub c_m: f64,
    /// E‖N(0, I)‖ ≈ √n (1 − 1/(4n) + 1/(21n²)).
    pub chi_n: f64,
    /// The eigendecomposition of C is refreshed every `eigen_interval` generations.
    pub eigen_interval: u64,
}

/// α_cov = 2 in c_1 and c_μ (tutorial, table 1).
const ALPHA_COV: f64 = 2.0;
/// Offset 1/4 in the numerator of c_μ: pycma's default (`rankmu_offset`), also in the tutorial's
/// 2023 revision; it raises c_μ noticeably for the small μ_eff of default populations.
const RANK_MU_OFFSET: f64 = 0.25;
/// Upper limit 1/2 of c_σ (pycma `_CSA_cs_max`).
const C_SIGMA_MAX: f64 = 0.5;
/// Factor 3 on √((μ_eff − 1)/(n + 1)) in pycma 4.6's d_σ (`_CSA_dampfac_mueff_inner`).
const DAMP_MUEFF_INNER: f64 = 3.0;
/// Dimension 9 over which that factor fades in: 3 (1 − 2^{−n/9}), at least 1 (pycma 4.6
/// `_CSA_dampfac_mueff_attenuation_dimension`).
const DAMP_ATTENUATION_DIM: f64 = 9.0;

/// Which formula gives the step-size damping d_σ.
///
/// The two differ only for large populations (μ_eff > (n + 1)/f_n² + 1 below), so only IPOP and
/// BIPOP restarts and explicit large `popsize`s see a difference.
///
/// The default is the tutorial's. The decision was measured, not assumed: on 10-D Rastrigin with
/// IPOP (x0 = 3·1, σ0 = 2, target 1e-8), over seeds 11–1010, the tutorial's damping needs a
/// median of 56109 evaluations against 62972 with pycma 4.6's (`fivebar cmaes-bench --function
/// rastrigin --dim 10 --runs 1000 --seed 11 [--damping pycma]`; pycma 4.6 itself: 65157 over
/// seeds 1–160). Its runs end sooner at the same success rate per
/// population size. With the default population of dimensions up to 20 both formulas give
/// d_σ = 1 + c_σ, so sphere, ellipsoid, Rosenbrock and the 13-dimensional search of
/// stage2-jump.md §8.3 (λ = 8) are unaffected.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StepSizeDamping {
    /// d_σ = 1 + 2 max(0, √((μ_eff − 1)/(n + 1)) − 1) + c_σ (tutorial, eq. 55).
    #[default]
    Tutorial,
    /// d_σ = 1 + 2 max(0, f_n √((μ_eff − 1)/(n + 1)) − 1) + c_σ with
    /// f_n = max(1, 3 (1 − 2^{−n/9})) (pycma 4.6 `CMAAdaptSigmaCSA.compute_damps`, without
    /// mirrored samples): a larger damping, i.e. a slower step-size change, for large μ_eff.
    Pycma46,
}

impl StepSizeDamping {
    /// The factor f_n on √((μ_eff − 1)/(n + 1)).
    fn mueff_factor(self, n: usize) -> f64 {
        match self {
            StepSizeDamping::Tutorial => 1.0,
            StepSizeDamping::Pycma46 => {
                (DAMP_MUEFF_INNER * (1.0 - 0.5f64.powf(n as f64 / DAMP_ATTENUATION_DIM))).max(1.0)
            }
        }
    }
}

impl std::str::FromStr for StepSizeDamping {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "tutorial" => Ok(StepSizeDamping::Tutorial),
            "pycma" | "pycma46" => Ok(StepSizeDamping::Pycma46),
            _ => Err(format!(
                "unknown step-size damping `{s}` (expected tutorial or pycma)"
            )),
        }
    }
}

impl StrategyParams {
    /// Default population size λ = 4 + ⌊3 ln n⌋ (tutorial, eq. 48).
    pub fn default_popsize(n: usize) -> usize {
        4 + (3.0 * (n as f64).ln()).floor() as usize
    }

    /// The strategy parameters for dimension `n ≥ 1` and population size `λ ≥ 2`, with the
    /// tutorial's step-size damping.
    pub fn new(n: usize, lambda: usize) -> Result<Self, CmaesError> {
        Self::with_damping(n, lambda, StepSizeDamping::Tutorial)
    }

    /// As [`StrategyParams::new`], with the step-size damping formula chosen.
    pub fn with_damping(
        n: usize,
        lambda: usize,
        damping: StepSizeDamping,
    ) -> Result<Self, CmaesError> {
        if n == 0 {
            return Err(CmaesError::Config("dimension must be at least 1".into()));
        }
        if lambda < 2 {
            return Err(CmaesError::Config(format!(
                "population size must be at least 2, got {lambda}"
            )));
        }
        let nf = n as f64;
        let lf = lambda as f64;
        // μ = ⌊λ/2⌋ (tutorial, eq. 49 and table 1).
        let mu = lambda / 2;
        // Preliminary weights w'_i = ln((λ+1)/2) − ln i, i = 1..λ (tutorial, eq. 49). With an
        // odd λ the middle weight is exactly 0.
        let raw: Vec<f64> = (1..=lambda)
            .map(|i| ((lf + 1.0) / 2.0).ln() - (i as f64).ln())
            .collect();
        let pos_sum: f64 = raw[..mu].iter().sum();
        let pos_sq: f64 = raw[..mu].iter().map(|w| w * w).sum();
        let mueff = pos_sum * pos_sum / pos_sq;
        let neg: Vec<f64> = raw[mu..].iter().copied().filter(|w| *w < 0.0).collect();
        let neg_sum: f64 = neg.iter().map(|w| w.abs()).sum();
        let neg_sq: f64 = neg.iter().map(|w| w * w).sum();
        let mueff_neg = if neg_sq > 0.0 {
            neg_sum * neg_sum / neg_sq
        } else {
            0.0
        };

        // Step-size control: c_σ = min(1/2, (μ_eff + 2)/(n + μ_eff + 3)) as in pycma 4.x (the
        // tutorial's eq. 55 has n + μ_eff + 5 in the denominator and no cap), and
        // d_σ = 1 + 2 max(0, f_n √((μ_eff − 1)/(n + 1)) − 1) + c_σ with f_n from `damping`
        // (f_n = 1 is the tutorial's eq. 55).
        let c_sigma = ((mueff + 2.0) / (nf + mueff + 3.0)).min(C_SIGMA_MAX);
        let damp_fn = damping.mueff_factor(n);
        let d_sigma =
            1.0 + 2.0 * (damp_fn * ((mueff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
        // Covariance adaptation (tutorial, eq. 56–58):
        // c_c = (4 + μ_eff/n)/(n + 4 + 2μ_eff/n),
        // c_1 = α_cov/((n + 1.3)² + μ_eff), times min(1, λ/6) as pycma does for tiny populations,
        // c_μ = min(1 − c_1, α_cov (1/4 + μ_eff − 2 + 1/μ_eff)/((n + 2)² + α_cov μ_eff/2)).
        let c_c = (4.0 + mueff / nf) / (nf + 4.0 + 2.0 * mueff / nf);
        let c1 = ALPHA_COV * (lf / 6.0).min(1.0) / ((nf + 1.3).powi(2) + mueff);
        let c_mu = (1.0 - c1).min(
            ALPHA_COV * (RANK_MU_OFFSET + mueff - 2.0 + 1.0 / mueff)
                / ((nf + 2.0).powi(2) + ALPHA_COV * mueff / 2.0),
        );

        // Final weights (tutorial, eq. 53): positive ones normalised to sum 1, negative ones
        // scaled to sum −min(α_μ⁻, α_μeff⁻, α_posdef⁻) with
        // α_μ⁻ = 1 + c_1/c_μ, α_μeff⁻ = 1 + 2μ_eff⁻/(μ_eff + 2),
        // α_posdef⁻ = (1 − c_1 − c_μ)/(n c_μ).
        let alpha_mu = 1.0 + c1 / c_mu;
        let alpha_mueff = 1.0 + 2.0 * mueff_neg / (mueff + 2.0);
        let alpha_posdef = (1.0 - c1 - c_mu) / (nf * c_mu);
        let neg_scale = alpha_mu.min(alpha_mueff).min(alpha_posdef);
        let weights = raw
            .iter()
            .map(|&w| {
                if w >= 0.0 {
                    w / pos_sum
                } else {
                    neg_scale * w / neg_sum
                }
            })
            .collect();

        // E‖N(0, I)‖ (tutorial, p. 28).
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        // Lazy eigendecomposition: every max(1, ⌊1/(10 n (c_1 + c_μ))⌋) generations (tutorial,
        // appendix B.2, "to achieve O(n²) operations per sampled point").
        let eigen_interval = ((1.0 / (10.0 * nf * (c1 + c_mu))).floor() as u64).max(1);

        Ok(StrategyParams {
            n,
            lambda,
            mu,
            weights,
            mueff,
            c_sigma,
            d_sigma,
            c_c,
            c1,
            c_mu,
            // c_m = 1 (tutorial, eq. 54).
            c_m: 1.0,
            chi_n,
            eigen_interval,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_popsize_matches_formula() {
        assert_eq!(StrategyParams::default_popsize(2), 6);
        assert_eq!(StrategyParams::default_popsize(10), 10);
        assert_eq!(StrategyParams::default_popsize(13), 11);
        assert_eq!(StrategyParams::default_popsize(20), 12);
    }

    #[test]
    fn weights_and_rates_are_consistent() {
        for (n, lambda) in [(2, 6), (10, 10), (13, 8), (20, 12), (10, 160), (5, 7)] {
            let p = StrategyParams::new(n, lambda).unwrap();
            let pos: f64 = p.weights[..p.mu].iter().sum();
            assert!((pos - 1.0).abs() < 1e-12, "{n} {lambda}: {pos}");
            assert!(p.weights[..p.mu].windows(2).all(|w| w[0] > w[1]));
            assert!(p.weights[p.mu..].iter().all(|&w| w <= 0.0));
            assert!(p.mueff > 1.0 && p.mueff < p.mu as f64 + 1e-12);
            assert!(p.c1 + p.c_mu <= 1.0);
            // Negative weights sum to −min(α⁻...) so that the decay factor stays ≥ 0.
            let neg: f64 = p.weights[p.mu..].iter().sum();
            assert!(neg < 0.0);
            assert!(1.0 - p.c1 - p.c_mu * (pos + neg) >= 0.0);
        }
        // n = 10, λ = 10: μ_eff = 13.959/4.4073 ≈ 3.1672 (weights ln 5.5 − ln i, by hand).
        let p = StrategyParams::new(10, 10).unwrap();
        assert!((p.mueff - 3.1672).abs() < 1e-3, "{}", p.mueff);
        assert!((p.chi_n - 3.0847).abs() < 1e-3, "{}", p.chi_n);
        // Values of pycma 4.6 for n = 10 (λ = 10 and λ = 160), printed by
        // `CMAEvolutionStrategy(10 * [3], 2, {'popsize': λ})`.
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9 * b.abs();
        assert!(close(p.c_sigma, 0.3196142529106334), "{}", p.c_sigma);
        assert!(close(p.d_sigma, 1.3196142529106334), "{}", p.d_sigma);
        assert!(close(p.c_c, 0.29499038303562225), "{}", p.c_c);
        assert!(close(p.c1, 0.015283824524751714), "{}", p.c1);
        assert!(close(p.c_mu, 0.02355177665041747), "{}", p.c_mu);
        assert!((p.weights[0] - 0.45627).abs() < 1e-5 && (p.weights[9] + 0.54975).abs() < 1e-5);
        let p = StrategyParams::with_damping(10, 160, StepSizeDamping::Pycma46).unwrap();
        assert!(close(p.mueff, 42.38365510043775), "{}", p.mueff);
        assert!(close(p.c_sigma, 0.5), "{}", p.c_sigma);
        assert!(close(p.d_sigma, 5.750205205235628), "{}", p.d_sigma);
        assert!(close(p.c_c, 0.3665286336647937), "{}", p.c_c);
        assert!(close(p.c_mu, 0.43627483407286), "{}", p.c_mu);
        let neg: f64 = p.weights[p.mu..].iter().sum();
        assert!(close(neg, -0.12651785341895064), "{neg}");
    }

    #[test]
    fn step_size_damping_matches_pycma() {
        // (n, λ, d_σ) printed by pycma 4.6 `CMAEvolutionStrategy(n * [0.5], 0.1,
        // {'popsize': λ}).adapt_sigma.damps`: the IPOP populations of the 10-D benchmark,
        // stage2-jump.md §8.3 (n = 13, λ = 8), a default population, a tiny dimension
        // (factor f_n clamped to 1) and a large one.
        let cases = [
            (10, 21, 1.641585118473856),
            (10, 43, 2.736577519845428),
            (10, 87, 4.118905030401488),
            (10, 174, 6.0149709439154675),
            (13, 8, 1.2473190644626972),
            (20, 12, 1.214349977991893),
            (2, 100, 5.384063795785024),
            (50, 400, 7.819602148441351),
        ];
        for (n, lambda, d) in cases {
            let p = StrategyParams::with_damping(n, lambda, StepSizeDamping::Pycma46).unwrap();
            assert!(
                (p.d_sigma - d).abs() < 1e-9 * d,
                "n={n} λ={lambda}: {} vs pycma {d}",
                p.d_sigma
            );
        }
    }

    #[test]
    fn tutorial_damping_differs_only_for_large_populations() {
        // n = 10, λ = 174: μ_eff by hand from the weights, then eq. 55 with pycma's c_σ.
        let p = StrategyParams::new(10, 174).unwrap();
        let expected = 1.0 + 2.0 * (((p.mueff - 1.0) / 11.0).sqrt() - 1.0) + p.c_sigma;
        assert!((p.d_sigma - expected).abs() < 1e-12, "{}", p.d_sigma);
        assert!((p.c_sigma - 0.5).abs() < 1e-15);
        // Independently (Python, the weights ln 87.5 − ln i): μ_eff = 45.964033193728724 and
        // d_σ = 3.543582263908114, against pycma 4.6's 6.01.
        assert!((p.mueff - 45.964033193728724).abs() < 1e-9, "{}", p.mueff);
        assert!(
            (p.d_sigma - 3.543582263908114).abs() < 1e-9,
            "{}",
            p.d_sigma
        );
        // Default populations (and stage2-jump.md's n = 13, λ = 8): both give 1 + c_σ.
        for (n, lambda) in [(10, 10), (13, 8), (13, 11), (20, 12), (2, 6)] {
            let t = StrategyParams::new(n, lambda).unwrap();
            let q = StrategyParams::with_damping(n, lambda, StepSizeDamping::Pycma46).unwrap();
            assert_eq!(t, q, "n={n} λ={lambda}");
            assert!((t.d_sigma - 1.0 - t.c_sigma).abs() < 1e-15);
        }
        assert_eq!("pycma".parse(), Ok(StepSizeDamping::Pycma46));
        assert_eq!("tutorial".parse(), Ok(StepSizeDamping::Tutorial));
        assert!("hansen".parse::<StepSizeDamping>().is_err());
    }

    #[test]
    fn rejects_bad_sizes() {
        assert!(StrategyParams::new(0, 10).is_err());
        assert!(StrategyParams::new(3, 1).is_err());
    }

    #[test]
    fn recombination_weights_of_stage2_jump() {
        // stage2-jump.md §8.3: n = 13, λ = 8 gives μ = 4 with weights 0.530, 0.286, 0.143,
        // 0.041 (3 decimals, ±0.0005), plus active negative weights.
        let p = StrategyParams::new(13, 8).unwrap();
        assert_eq!(p.mu, 4);
        assert_eq!(p.weights.len(), 8);
        for (w, expected) in p.weights.iter().zip([0.530, 0.286, 0.143, 0.041]) {
            assert!((w - expected).abs() < 5e-4, "{w} vs {expected}");
        }
        assert!(p.weights[4..].iter().all(|&w| w < 0.0), "{:?}", p.weights);
    }
}
