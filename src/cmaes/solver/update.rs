//! `tell`: the update of a CMA-ES instance's distribution from the costs of its last
//! population (tutorial, eq. 41–47, with pycma's active covariance update and step-size
//! clipping), its eigendecomposition, the margin correction of discrete coordinates and the
//! histories of the termination criteria.

use nalgebra::{DMatrix, DVector, SymmetricEigen};

use super::termination::{hist_len, STAGNATION_EVERY, STAGNATION_MAX};
use super::{Best, CmaEs, Pending};
use crate::cmaes::problem::CmaesError;

/// Numerical safeguards (documented constants).
/// Eigenvalues of C below λ_max·1e-16 (below double precision) are lifted by adding a multiple
/// of the identity to C; the `ConditionNumber` criterion (1e14) stops a run before that matters.
const EIGEN_FLOOR: f64 = 1e-16;
/// Iteration cap of the symmetric eigensolver, per dimension (QR sweeps converge in a few per
/// eigenvalue).
const EIGEN_ITER_PER_DIM: usize = 100;
/// The log step-size change per generation is clipped to ±1 (pycma `max_delta_log_sigma`).
const MAX_DELTA_LOG_SIGMA: f64 = 1.0;
/// σ is kept in [σ0·1e-30, σ0·1e30]: far outside anything the termination criteria allow,
/// it only prevents 0 and ∞ from ever entering the state.
const SIGMA_RANGE: f64 = 1e30;
/// Constant term of the h_σ threshold (pycma): ‖p_σ‖²/(1 − (1 − c_σ)^{2g})/n − 1 < 1 + 4/(n + 1).
const H_SIGMA_A: f64 = 1.0;

/// Costs that are not finite are ranked worst and stored as f64::MAX, so that no NaN or ∞ is
/// ever part of the state (the state must serialise exactly).
fn rank_key(f: f64) -> f64 {
    if f.is_nan() || f == f64::INFINITY {
        f64::MAX
    } else if f == f64::NEG_INFINITY {
        f64::MIN
    } else {
        f
    }
}

impl CmaEs {
    /// Update the distribution with the costs of the last `ask`'s points, in the same order.
    /// NaN and +∞ rank worst.
    pub fn tell(&mut self, costs: &[f64]) -> Result<(), CmaesError> {
        let pending = self.pending.take().ok_or(CmaesError::NoPendingAsk)?;
        let lambda = self.params.lambda;
        if costs.len() != lambda {
            let expected = lambda;
            self.pending = Some(pending);
            return Err(CmaesError::CostCount {
                expected,
                got: costs.len(),
            });
        }
        let keys: Vec<f64> = costs.iter().map(|&f| rank_key(f)).collect();
        // Stable sort: ties keep population order, so the ranking is deterministic.
        let mut order: Vec<usize> = (0..lambda).collect();
        order.sort_by(|&i, &j| keys[i].total_cmp(&keys[j]));

        self.generation += 1;
        self.evaluations += lambda as u64;

        // Best so far (finite costs only); `order[0]` is the first minimum in population order.
        let ib = order[0];
        if costs[ib].is_finite() && self.best.as_ref().is_none_or(|b| costs[ib] < b.f) {
            self.best = Some(Best {
                x: pending.x[ib].as_slice().to_vec(),
                f: costs[ib],
            });
            self.best_evaluation = self.evaluations - lambda as u64 + ib as u64 + 1;
        }
        self.update_distribution(&pending, &order);
        if self.generation - self.eigen_generation >= self.params.eigen_interval {
            self.decompose();
        }
        self.apply_margin();
        self.record_histories(&keys, &order);
        Ok(())
    }

    /// Mean, evolution paths, covariance and step size from the samples ranked by `order`
    /// (tutorial, eq. 41–47). The mean and paths before the update are restored if it leaves
    /// the finite range (extreme σ0 or costs): the state must stay finite to be checkpointed
    /// and resumed. C and σ are only replaced once the new values are known to be finite.
    fn update_distribution(&mut self, pending: &Pending, order: &[usize]) {
        let n = self.params.n;
        let nf = n as f64;
        let p = &self.params;
        let before = (self.mean.clone(), self.p_sigma.clone(), self.p_c.clone());

        // Weighted recombination of the μ best steps (tutorial, eq. 41): ⟨y⟩_w = Σ w_i y_{i:λ}.
        let mut y_w = DVector::zeros(n);
        for (rank, &k) in order.iter().take(p.mu).enumerate() {
            y_w.axpy(p.weights[rank], &pending.y[k], 1.0);
        }
        // m ← m + c_m σ A ⟨y⟩_w (eq. 42, with the margin scaling A).
        self.mean += (p.c_m * self.sigma) * self.a.component_mul(&y_w);

        // Step-size path (eq. 43): p_σ ← (1 − c_σ) p_σ + √(c_σ(2 − c_σ) μ_eff) C^{-1/2} ⟨y⟩_w.
        let cs = p.c_sigma;
        self.p_sigma = (1.0 - cs) * &self.p_sigma
            + ((cs * (2.0 - cs) * p.mueff).sqrt()) * (&self.inv_sqrt_c * &y_w);
        let ps_norm = self.p_sigma.norm();
        // h_σ: stall the rank-one path while p_σ is long. pycma's squared form:
        // ‖p_σ‖²/(1 − (1 − c_σ)^{2g})/n − 1 < 1 + 4/(n + 1) (the tutorial's eq. after 45 uses
        // the unsquared norm with threshold (1.4 + 2/(n + 1)) E‖N(0, I)‖; nearly the same).
        let g = self.generation as f64;
        let h_sigma = ps_norm * ps_norm / (1.0 - (1.0 - cs).powf(2.0 * g)) / nf - 1.0
            < H_SIGMA_A + 4.0 / (nf + 1.0);
        let h = if h_sigma { 1.0 } else { 0.0 };
        // Rank-one path (eq. 45): p_c ← (1 − c_c) p_c + h_σ √(c_c(2 − c_c) μ_eff) ⟨y⟩_w.
        let cc = p.c_c;
        self.p_c = (1.0 - cc) * &self.p_c + (h * (cc * (2.0 - cc) * p.mueff).sqrt()) * &y_w;
        let c_new = self.covariance_update(pending, order, h);

        // Cumulative step-size adaptation (eq. 44), log change clipped to ±1 as in pycma.
        let p = &self.params;
        let ds = (cs / p.d_sigma) * (ps_norm / p.chi_n - 1.0);
        let sigma = (self.sigma * ds.clamp(-MAX_DELTA_LOG_SIGMA, MAX_DELTA_LOG_SIGMA).exp())
            .clamp(self.sigma0 / SIGMA_RANGE, self.sigma0 * SIGMA_RANGE);

        let finite = |v: &DVector<f64>| v.iter().all(|x| x.is_finite());
        if sigma.is_finite()
            && finite(&self.mean)
            && finite(&self.p_sigma)
            && finite(&self.p_c)
            && c_new.iter().all(|x| x.is_finite())
        {
            self.c = c_new;
            self.sigma = sigma;
        } else {
            (self.mean, self.p_sigma, self.p_c) = before;
            self.numerical_failure = true;
        }
    }

    /// The new covariance matrix with active weights (eq. 46–47), from the updated rank-one
    /// path and h_σ (`h`, 0 or 1): negative weights are rescaled by n/‖C^{-1/2} y_i‖² so that
    /// the rank-μ update stays bounded.
    fn covariance_update(&self, pending: &Pending, order: &[usize], h: f64) -> DMatrix<f64> {
        let p = &self.params;
        let nf = p.n as f64;
        let cc = p.c_c;
        let delta_h = (1.0 - h) * cc * (2.0 - cc);
        let w_sum: f64 = p.weights.iter().sum();
        let decay = 1.0 + p.c1 * delta_h - p.c1 - p.c_mu * w_sum;
        let mut c_new = decay * &self.c;
        c_new.ger(p.c1, &self.p_c, &self.p_c, 1.0);
        for (rank, &k) in order.iter().enumerate() {
            let w = p.weights[rank];
            if w == 0.0 {
                continue;
            }
            let y = &pending.y[k];
            let w_o = if w > 0.0 {
                w
            } else {
                let m2 = (&self.inv_sqrt_c * y).norm_squared();
                if m2 > 0.0 {
                    w * nf / m2
                } else {
                    w
                }
            };
            c_new.ger(p.c_mu * w_o, y, y, 1.0);
        }
        // Enforce symmetry.
        0.5 * (&c_new + c_new.transpose())
    }

    /// The histories of the termination criteria after a generation whose rank keys are `keys`
    /// (ranked by `order`): its cost range and best, the best-cost history, every 5th
    /// generation's best and median, and the count of flat generations.
    fn record_histories(&mut self, keys: &[f64], order: &[usize]) {
        let (n, lambda) = (self.params.n, self.params.lambda);
        let sorted = |rank: usize| keys[order[rank]];
        let best_k = sorted(0);
        self.last_range = sorted(lambda - 1) - best_k;
        self.last_best = Some(best_k);
        let hist_len = hist_len(n, lambda);
        self.hist_best.push_back(best_k);
        while self.hist_best.len() > hist_len {
            self.hist_best.pop_front();
        }
        if self.generation % STAGNATION_EVERY == 0 {
            // pycma's median of the sorted costs (mean of the middle two for even λ; halves
            // first, so that two f64::MAX keys do not overflow).
            let i = lambda / 2;
            let median_k = if lambda % 2 == 1 {
                sorted(i)
            } else {
                sorted(i - 1) / 2.0 + sorted(i) / 2.0
            };
            self.stag_best.push_back(best_k);
            self.stag_median.push_back(median_k);
            while self.stag_best.len() > STAGNATION_MAX {
                self.stag_best.pop_front();
                self.stag_median.pop_front();
            }
        }
        // pycma: flat unless the best cost is below the one at rank ⌊0.75 λ⌋.
        if best_k < sorted((0.75 * lambda as f64) as usize) {
            self.flat_generations = 0;
        } else {
            self.flat_generations += 1;
        }
    }

    /// Eigendecomposition C = B D² Bᵀ with an iteration cap; on failure the previous
    /// decomposition is kept and the `EigenFailure` criterion fires.
    fn decompose(&mut self) {
        let n = self.params.n;
        self.eigen_generation = self.generation;
        let Some(eig) =
            SymmetricEigen::try_new(self.c.clone(), f64::EPSILON, EIGEN_ITER_PER_DIM * n.max(1))
        else {
            self.eigen_failed = true;
            return;
        };
        let mut ev = eig.eigenvalues;
        let max_ev = ev.max();
        if !(max_ev.is_finite() && max_ev > 0.0) || ev.iter().any(|v| !v.is_finite()) {
            self.eigen_failed = true;
            return;
        }
        let floor = max_ev * EIGEN_FLOOR;
        let min_ev = ev.min();
        if min_ev < floor {
            let shift = floor - min_ev;
            for i in 0..n {
                self.c[(i, i)] += shift;
            }
            ev.add_scalar_mut(shift);
        }
        self.b = eig.eigenvectors;
        self.d = ev.map(f64::sqrt);
        let d_inv = self.d.map(|v| 1.0 / v);
        self.inv_sqrt_c = &self.b * DMatrix::from_diagonal(&d_inv) * self.b.transpose();
    }

    /// Margin correction of every margin-handled discrete coordinate (updates m_j and A_j).
    pub(super) fn apply_margin(&mut self) {
        let Some(alpha) = self.margin else {
            return;
        };
        for d in &self.discrete {
            let j = d.index;
            let sd_c = self.c[(j, j)].sqrt();
            let s = self.sigma * self.a[j] * sd_c;
            let (m, s_new) = crate::cmaes::margin::margin_correct(d, self.mean[j], s, alpha);
            self.mean[j] = m;
            if s_new != s && sd_c > 0.0 {
                self.a[j] = s_new / (self.sigma * sd_c);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::cmaes::{CmaEs, SolverConfig, StopCriteria, Termination};

    #[test]
    fn an_update_that_leaves_the_finite_range_is_undone_and_ends_the_run() {
        // A linear cost from σ0 = 1e300: σ grows every generation until σ·y overflows.
        let mut es = CmaEs::new(&SolverConfig::new(vec![0.0; 3], 1e300, 1)).unwrap();
        let stop = StopCriteria::default();
        let mut reason = None;
        for _ in 0..1000 {
            let xs = es.ask();
            let costs: Vec<f64> = xs.iter().map(|x| x[0]).collect();
            es.tell(&costs).unwrap();
            reason = es.termination(&stop);
            if reason.is_some() {
                break;
            }
        }
        assert_eq!(reason, Some(Termination::NumericalFailure));
        assert_eq!(es.check_state(), Ok(()));
        // JSON has no NaN or ∞ (serde_json writes null): the state reads back.
        let text = serde_json::to_string(&es).unwrap();
        let back: CmaEs = serde_json::from_str(&text).unwrap();
        assert_eq!(back.sigma, es.sigma);
    }
}
