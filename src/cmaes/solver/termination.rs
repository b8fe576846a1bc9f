//! The tests of a CMA-ES instance's per-run termination criteria (pycma's, with their
//! histories' lengths), in the order [`CmaEs::termination`] applies them.

use std::collections::VecDeque;

use super::stop::{StopCriteria, Termination};
use super::CmaEs;

/// `TolFunHist` needs at least this many recorded best costs (pycma: `len(fit.hist) > 9`).
const TOLFUNHIST_MIN_LEN: usize = 10;

/// Length of the best-cost history of `TolFun`/`TolFunHist`: ⌊10 + 30 n/λ⌋. pycma appends the
/// best cost and drops the oldest while `len(fit.hist) > 10 + 30 N/popsize` (a float), which
/// keeps the largest whole number of entries not above that bound.
pub(super) fn hist_len(n: usize, lambda: usize) -> usize {
    (10.0 + 30.0 * n as f64 / lambda as f64).floor() as usize
}

/// The stagnation histories record every 5th generation (pycma: `countiter % 5 == 0`) ...
pub(super) const STAGNATION_EVERY: u64 = 5;
/// ... and keep at most 20 000 entries (pycma: `len(fit.histbest) > 2e4`).
pub(super) const STAGNATION_MAX: usize = 20_000;

impl CmaEs {
    /// The first per-run termination criterion that holds, if any (checked after `tell`).
    pub fn termination(&self, stop: &StopCriteria) -> Option<Termination> {
        if self.generation == 0 {
            return None;
        }
        let n = self.params.n;
        if self.eigen_failed {
            return Some(Termination::EigenFailure);
        }
        if self.numerical_failure {
            return Some(Termination::NumericalFailure);
        }
        // pycma: `len(fit.hist) > 9`, not a full history.
        let hist_min = self.hist_best.len() >= TOLFUNHIST_MIN_LEN;
        let hist_range = || {
            let max = self.hist_best.iter().copied().fold(f64::MIN, f64::max);
            let min = self.hist_best.iter().copied().fold(f64::MAX, f64::min);
            max - min
        };
        if self.generation > 1 && self.last_range < stop.tol_fun && hist_range() < stop.tol_fun {
            return Some(Termination::TolFun);
        }
        if hist_min && hist_range() < stop.tol_fun_hist {
            return Some(Termination::TolFunHist);
        }
        let tolx = (0..n).all(|i| {
            self.sigma * self.a[i] * self.p_c[i].abs().max(self.c[(i, i)].sqrt()) < stop.tol_x
        });
        if tolx {
            return Some(Termination::TolX);
        }
        if self.sigma * self.d.max() / self.sigma0 > stop.tol_up_sigma {
            return Some(Termination::TolUpSigma);
        }
        if self.condition_number() > stop.tol_condition {
            return Some(Termination::ConditionNumber);
        }
        if stop.no_effect {
            // NoEffectAxis: axis i = g mod n, step 0.1 σ d_i b_i.
            let i = (self.generation % n as u64) as usize;
            let step = (0.1 * self.sigma * self.d[i]) * self.b.column(i);
            if (0..n).all(|k| self.mean[k] + self.a[k] * step[k] == self.mean[k]) {
                return Some(Termination::NoEffectAxis);
            }
            if (0..n).any(|k| {
                self.mean[k] + 0.2 * self.sigma * self.a[k] * self.c[(k, k)].sqrt() == self.mean[k]
            }) {
                return Some(Termination::NoEffectCoord);
            }
        }
        if stop.stagnation && self.stagnated() {
            return Some(Termination::Stagnation);
        }
        if stop.flat_fitness && self.flat_generations as f64 > self.flat_fitness_limit() {
            return Some(Termination::TolFlatFitness);
        }
        None
    }

    /// pycma's default `tolflatfitness`: 1, or 3 + 30 k/n with k discrete coordinates handled
    /// with margin.
    fn flat_fitness_limit(&self) -> f64 {
        if self.margin.is_some() && !self.discrete.is_empty() {
            3.0 + 30.0 * self.discrete.len() as f64 / self.params.n as f64
        } else {
            1.0
        }
    }

    /// pycma's default `tolstagnation` T = int(100 + 100 n^1.5/λ) [generations], evaluated once
    /// per run as pycma does for its default.
    fn stagnation_limit(&self) -> f64 {
        let n = self.params.n as f64;
        let lambda = self.params.lambda as f64;
        (100.0 + 100.0 * n.powf(1.5) / lambda).floor()
    }

    /// pycma's `tolstagnation` test (see [`StopCriteria::stagnation`]).
    fn stagnated(&self) -> bool {
        let n = self.params.n as f64;
        let lambda = self.params.lambda as f64;
        let g = self.generation as f64;
        let t = self.stagnation_limit();
        let entries = self.stag_best.len();
        let l = (t / 10.0).max(entries as f64 / 10.0);
        if l > g {
            return false;
        }
        let l = l as usize;
        let since_best = (self.evaluations - self.best_evaluation) as f64 / lambda;
        if !(g > n * (5.0 + 100.0 / lambda) && since_best > t / 2.0) {
            return false;
        }
        if !(entries > 100 && 2 * l < entries) {
            return false;
        }
        // Newest l entries against the l before them.
        let not_better = |h: &VecDeque<f64>| {
            let newest = h.range(entries - l..).copied().collect();
            let before = h.range(entries - 2 * l..entries - l).copied().collect();
            median(newest) >= median(before)
        };
        not_better(&self.stag_median) && not_better(&self.stag_best)
    }

    /// Best cost of the last generation (non-finite costs as f64::MAX), if any.
    pub fn last_generation_best(&self) -> Option<f64> {
        self.last_best
    }
}

/// Median of a non-empty list (mean of the two middle values for even length).
pub(super) fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cmaes::testfns::BenchFunction;
    use crate::cmaes::{Discrete, DiscreteMode, SolverConfig};

    /// Only the criterion under test: everything else switched off.
    fn only(stagnation: bool, flat_fitness: bool) -> StopCriteria {
        StopCriteria {
            tol_fun: 0.0,
            tol_fun_hist: 0.0,
            tol_x: 0.0,
            tol_condition: f64::INFINITY,
            tol_up_sigma: f64::INFINITY,
            stagnation,
            flat_fitness,
            no_effect: false,
            ..StopCriteria::default()
        }
    }

    #[test]
    fn stagnation_fires_exactly_where_pycmas_rule_says() {
        // n = 4, λ = 8: T = ⌊100 + 100·8/8⌋ = 200. Costs that ignore x: the best ever (0, the
        // first point of generation 1) is never beaten, and the later generations alternate
        // between two patterns, so the windowed medians never improve. pycma's conditions:
        // g > 4 (5 + 100/8) = 70, (8g − 1)/8 > T/2 → g ≥ 101, more than 100 entries of every
        // 5th generation → g ≥ 505, and l = max(20, 101/10) = 20 with 2l < 101.
        let mut es = CmaEs::new(&SolverConfig::new(vec![0.0; 4], 1.0, 3)).unwrap();
        let stop = only(true, false);
        for g in 1..=505u64 {
            es.ask();
            let costs: Vec<f64> = if g == 1 {
                (0..8).map(|i| i as f64).collect()
            } else {
                let b = if g % 2 == 0 { 1.0 } else { 1.5 };
                (0..8).map(|i| b + i as f64).collect()
            };
            es.tell(&costs).unwrap();
            let t = es.termination(&stop);
            if g < 505 {
                assert_eq!(t, None, "generation {g}");
            } else {
                assert_eq!(t, Some(Termination::Stagnation));
            }
        }
        // Costs that keep improving: no stagnation.
        let mut es = CmaEs::new(&SolverConfig::new(vec![0.0; 4], 1.0, 3)).unwrap();
        for g in 1..=600u64 {
            es.ask();
            let base = 1000.0 - g as f64;
            es.tell(&(0..8).map(|i| base + i as f64).collect::<Vec<_>>())
                .unwrap();
            assert_eq!(es.termination(&stop), None, "generation {g}");
        }
    }

    #[test]
    fn flat_fitness_counts_generations_whose_best_ties_rank_three_quarters() {
        let stop = only(false, true);
        // λ = 8: flat when the best equals the cost at rank 6, for more than 1 generation.
        let mut es = CmaEs::new(&SolverConfig::new(vec![0.0; 4], 1.0, 3)).unwrap();
        let flat = [2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 9.0];
        let not_flat = [2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 3.0, 9.0];
        for (costs, expected) in [
            (&flat, None),
            (&not_flat, None),
            (&flat, None),
            (&flat, Some(Termination::TolFlatFitness)),
        ] {
            es.ask();
            es.tell(costs).unwrap();
            assert_eq!(es.termination(&stop), expected);
        }
        // With margin on 2 of 4 coordinates the limit is 3 + 30·2/4 = 18 generations.
        let mut cfg = SolverConfig::new(vec![0.0; 4], 1.0, 3);
        cfg.bounds = Some((vec![-5.0; 4], vec![5.0; 4]));
        cfg.discrete = (0..2)
            .map(|index| Discrete {
                index,
                levels: (-5..=5).map(f64::from).collect(),
            })
            .collect();
        cfg.discrete_mode = DiscreteMode::Margin { alpha: None };
        let mut es = CmaEs::new(&cfg).unwrap();
        for g in 1..=19 {
            es.ask();
            es.tell(&flat).unwrap();
            let expected = (g == 19).then_some(Termination::TolFlatFitness);
            assert_eq!(es.termination(&stop), expected, "generation {g}");
        }
    }

    #[test]
    fn tolfun_history_length_is_pycmas() {
        // pycma keeps at most 10 + 30 N/popsize entries: 40 for (10, 10), 24 for (10, 21)
        // (24.29), 58 for (13, 8) (58.75), 11 for (10, 300) (11.0).
        assert_eq!(hist_len(10, 10), 40);
        assert_eq!(hist_len(10, 21), 24);
        assert_eq!(hist_len(13, 8), 58);
        assert_eq!(hist_len(10, 300), 11);
        // The solver keeps exactly that many.
        let mut cfg = SolverConfig::new(vec![1.0; 10], 0.5, 1);
        cfg.popsize = Some(21);
        let mut es = CmaEs::new(&cfg).unwrap();
        for _ in 0..40 {
            let xs = es.ask();
            let costs: Vec<f64> = xs
                .iter()
                .map(|x| BenchFunction::Sphere.eval(x.as_slice()))
                .collect();
            es.tell(&costs).unwrap();
        }
        assert_eq!(es.hist_best.len(), 24);
    }

    #[test]
    fn median_of_even_and_odd_lists() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(vec![4.0, 1.0, 2.0, 3.0]), 2.5);
    }

    #[test]
    fn termination_defaults_are_pycmas() {
        // stage2-jump.md §8.3: tolfun 1e-11, tolx 1e-11, tolfunhist 1e-12, tolconditioncov
        // 1e14, tolstagnation int(100 + 100·13^1.5/8) = 685, tolflatfitness 1.
        let stop = StopCriteria::default();
        assert_eq!(stop.tol_fun, 1e-11);
        assert_eq!(stop.tol_x, 1e-11);
        assert_eq!(stop.tol_fun_hist, 1e-12);
        assert_eq!(stop.tol_condition, 1e14);
        assert!(stop.stagnation && stop.flat_fitness);
        let mut cfg = SolverConfig::new(vec![0.5; 13], 0.1, 5);
        cfg.popsize = Some(8);
        cfg.bounds = Some((vec![0.0; 13], vec![1.0; 13]));
        let es = CmaEs::new(&cfg).unwrap();
        assert_eq!(es.stagnation_limit(), 685.0);
        assert_eq!(es.flat_fitness_limit(), 1.0);
    }
}
