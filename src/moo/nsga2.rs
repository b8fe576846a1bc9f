//! NSGA-II: K. Deb, A. Pratap, S. Agarwal, T. Meyarivan, "A fast and elitist multiobjective
//! genetic algorithm: NSGA-II", IEEE TEC 6(2), 2002, with the operators and defaults of pymoo
//! 0.6 (`pymoo.algorithms.moo.nsga2.NSGA2`), the usual baseline:
//!
//! - initial population uniform in the box;
//! - mating: binary tournaments on random permutations of the population (pymoo's
//!   `TournamentSelection` with pressure 2, `comp_by_dom_and_crowding`): if either contestant
//!   is infeasible the smaller violation wins; otherwise the dominating one, then the larger
//!   crowding distance; remaining ties are decided at random;
//! - SBX (Deb & Agrawal 1995, bounded form as in pymoo's `cross_sbx`): per mating with
//!   probability 0.9, per variable with probability 0.5, distribution index η_c = 15, the two
//!   children assigned to the two offspring at random per variable (pymoo's prob_bin 0.5),
//!   variables closer than 1e-14 not crossed, children clipped to the box;
//! - polynomial mutation (Deb & Goyal 1996, pymoo's `mut_pm`): per offspring with probability
//!   0.9 (pymoo's `PolynomialMutation(prob=0.9)`), per variable with probability min(0.5, 1/n),
//!   distribution index η_m = 20;
//! - duplicate elimination (pymoo's default): an offspring equal to a population member or to
//!   an earlier offspring of the same generation is discarded and mating repeats, at most
//!   [`MAX_MATING_ROUNDS`] times;
//! - (N + N) survival by constrained-domination levels, the level that does not fit sorted by
//!   crowding distance (descending).
//!
//! Departures from pymoo, for determinism and a simpler state: ties in survival are broken by
//! index (pymoo: at random); the crowding distances of the tournaments are computed on the
//! current population's fronts (pymoo keeps the values from the survival, computed on the
//! merged population). Discrete coordinates are evaluated at their nearest level; the genotype
//! stays continuous.

use nalgebra::DVector;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::api::MoSolver;
use super::error::MooError;
use super::fitness::{constrained_levels, Fitness};
use super::pareto::{crowding_distance, dominates, Archive};
use crate::search_space::SearchSpace;

/// How many times mating is repeated to replace duplicate offspring (pymoo's `Mating`
/// `n_max_iterations` = 100).
pub const MAX_MATING_ROUNDS: usize = 100;
/// Variables of two parents closer than this are not crossed (pymoo's `cross_sbx` eps).
const SBX_EPS: f64 = 1e-14;

/// Configuration of an NSGA-II run (plain data, serialisable).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Nsga2Config {
    /// Box and discrete coordinates.
    pub space: SearchSpace,
    /// Number of objectives (≥ 1).
    pub objectives: usize,
    /// Population size N (≥ 2); N offspring per generation.
    pub pop_size: usize,
    /// Seed of the random number generator.
    pub seed: u64,
    /// Probability that a mating is crossed (pymoo 0.9).
    pub crossover_prob: f64,
    /// Probability that a variable of a crossed mating is crossed (pymoo 0.5).
    pub crossover_var_prob: f64,
    /// SBX distribution index η_c (pymoo 15).
    pub crossover_eta: f64,
    /// Probability that an offspring is mutated (pymoo 0.9).
    pub mutation_prob: f64,
    /// Probability that a variable of a mutated offspring is mutated; `None` for pymoo's
    /// min(0.5, 1/n).
    pub mutation_var_prob: Option<f64>,
    /// Polynomial-mutation distribution index η_m (pymoo 20).
    pub mutation_eta: f64,
    /// Initial points (at most N, inside the box); the rest are uniform in the box.
    #[serde(default)]
    pub initial: Vec<Vec<f64>>,
}

impl Nsga2Config {
    /// pymoo's NSGA-II defaults: two objectives, N = 100, SBX (0.9, 0.5, η 15), PM (0.9,
    /// 1/n, η 20).
    pub fn new(space: SearchSpace, seed: u64) -> Self {
        Nsga2Config {
            space,
            objectives: 2,
            pop_size: 100,
            seed,
            crossover_prob: 0.9,
            crossover_var_prob: 0.5,
            crossover_eta: 15.0,
            mutation_prob: 0.9,
            mutation_var_prob: None,
            mutation_eta: 20.0,
            initial: Vec::new(),
        }
    }

    fn resolved_mutation_var_prob(&self) -> f64 {
        self.mutation_var_prob
            .unwrap_or_else(|| (1.0 / self.space.dim() as f64).min(0.5))
    }
}

/// A population member: genotype, the point evaluated, its fitness.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Member {
    x: DVector<f64>,
    evaluated: DVector<f64>,
    fitness: Fitness,
}

/// The NSGA-II solver: owns the population, the pending offspring, the archive and the RNG.
/// Serialisable; a deserialised solver continues exactly where it was.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Nsga2 {
    config: Nsga2Config,
    population: Vec<Member>,
    /// Genotypes of the last `ask`.
    pending: Option<Vec<DVector<f64>>>,
    rng: ChaCha8Rng,
    archive: Archive,
    generation: u64,
    evaluations: u64,
    /// Offspring that were duplicates of others and discarded (not evaluated).
    duplicates: u64,
}

fn prob_ok(p: f64) -> bool {
    (0.0..=1.0).contains(&p)
}

impl Nsga2 {
    /// A new solver for `config`.
    pub fn new(config: &Nsga2Config) -> Result<Self, MooError> {
        config.space.validate().map_err(MooError::Config)?;
        if config.objectives == 0 {
            return Err(MooError::Config("objectives must be at least 1".into()));
        }
        if config.pop_size < 2 {
            return Err(MooError::Config("pop_size must be at least 2".into()));
        }
        let probs = [
            config.crossover_prob,
            config.crossover_var_prob,
            config.mutation_prob,
            config.resolved_mutation_var_prob(),
        ];
        if !probs.iter().all(|&p| prob_ok(p)) {
            return Err(MooError::Config(
                "probabilities must lie in [0, 1]".to_string(),
            ));
        }
        if !(config.crossover_eta >= 0.0 && config.mutation_eta >= 0.0) {
            return Err(MooError::Config(
                "distribution indices must be non-negative".into(),
            ));
        }
        if config.initial.len() > config.pop_size {
            return Err(MooError::Config(format!(
                "{} initial points for pop_size = {}",
                config.initial.len(),
                config.pop_size
            )));
        }
        if let Some(k) = config
            .initial
            .iter()
            .position(|p| !config.space.contains(p))
        {
            return Err(MooError::Config(format!(
                "initial point {k} is not inside the box (or has the wrong length)"
            )));
        }
        Ok(Nsga2 {
            population: Vec::new(),
            pending: None,
            rng: ChaCha8Rng::seed_from_u64(config.seed),
            archive: Archive::new(),
            generation: 0,
            evaluations: 0,
            duplicates: 0,
            config: config.clone(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &Nsga2Config {
        &self.config
    }

    /// The evaluated points of the current population.
    pub fn population_points(&self) -> Vec<&DVector<f64>> {
        self.population.iter().map(|m| &m.evaluated).collect()
    }

    /// The fitnesses of the current population.
    pub fn population_fitness(&self) -> Vec<&Fitness> {
        self.population.iter().map(|m| &m.fitness).collect()
    }

    /// Offspring discarded as duplicates so far.
    pub fn duplicates(&self) -> u64 {
        self.duplicates
    }

    /// Crowding distance of every member within its level (0 for infeasible members, which
    /// tournaments compare by violation).
    fn crowding(&self) -> Vec<f64> {
        let fits: Vec<Fitness> = self.population.iter().map(|m| m.fitness.clone()).collect();
        let mut cd = vec![0.0; fits.len()];
        for level in constrained_levels(&fits) {
            if !fits[level[0]].is_feasible() {
                continue;
            }
            let objs: Vec<&[f64]> = level
                .iter()
                .map(|&i| {
                    fits[i]
                        .objectives()
                        .expect("this level holds feasible members only")
                })
                .collect();
            for (&i, d) in level.iter().zip(crowding_distance(&objs)) {
                cd[i] = d;
            }
        }
        cd
    }

    /// Winner of a binary tournament between members a and b.
    fn tournament(&mut self, a: usize, b: usize, cd: &[f64]) -> usize {
        let (fa, fb) = (&self.population[a].fitness, &self.population[b].fitness);
        if !fa.is_feasible() || !fb.is_feasible() {
            let (va, vb) = (fa.violation(), fb.violation());
            return if va < vb {
                a
            } else if vb < va {
                b
            } else if self.rng.gen_bool(0.5) {
                a
            } else {
                b
            };
        }
        let (oa, ob) = (
            fa.objectives()
                .expect("both contestants are feasible on this branch"),
            fb.objectives()
                .expect("both contestants are feasible on this branch"),
        );
        if dominates(oa, ob) {
            a
        } else if dominates(ob, oa) {
            b
        } else if cd[a] > cd[b] {
            a
        } else if cd[b] > cd[a] {
            b
        } else if self.rng.gen_bool(0.5) {
            a
        } else {
            b
        }
    }

    /// SBX on one pair of parents (pymoo's `cross_sbx` for one mating).
    fn sbx(&mut self, p1: &DVector<f64>, p2: &DVector<f64>) -> (DVector<f64>, DVector<f64>) {
        let (mut c1, mut c2) = (p1.clone(), p2.clone());
        let eta = self.config.crossover_eta;
        let space = &self.config.space;
        for i in 0..p1.len() {
            if !self.rng.gen_bool(self.config.crossover_var_prob) {
                continue;
            }
            if (p1[i] - p2[i]).abs() <= SBX_EPS {
                continue;
            }
            let (xl, xu) = (space.lower[i], space.upper[i]);
            let (y1, y2) = if p1[i] < p2[i] {
                (p1[i], p2[i])
            } else {
                (p2[i], p1[i])
            };
            let delta = y2 - y1;
            let u: f64 = self.rng.gen();
            let betaq = |beta: f64| {
                let alpha = 2.0 - beta.powf(-(eta + 1.0));
                if u <= 1.0 / alpha {
                    (u * alpha).powf(1.0 / (eta + 1.0))
                } else {
                    (1.0 / (2.0 - u * alpha)).powf(1.0 / (eta + 1.0))
                }
            };
            let low = 0.5 * ((y1 + y2) - betaq(1.0 + 2.0 * (y1 - xl) / delta) * delta);
            let high = 0.5 * ((y1 + y2) + betaq(1.0 + 2.0 * (xu - y2) / delta) * delta);
            let (low, high) = (low.clamp(xl, xu), high.clamp(xl, xu));
            if self.rng.gen_bool(0.5) {
                c1[i] = low;
                c2[i] = high;
            } else {
                c1[i] = high;
                c2[i] = low;
            }
        }
        (c1, c2)
    }

    /// Polynomial mutation of one offspring (pymoo's `mut_pm`).
    fn mutate(&mut self, x: &mut DVector<f64>) {
        let eta = self.config.mutation_eta;
        let pv = self.config.resolved_mutation_var_prob();
        let space = &self.config.space;
        let mut_pow = 1.0 / (eta + 1.0);
        for i in 0..x.len() {
            if !self.rng.gen_bool(pv) {
                continue;
            }
            let (xl, xu) = (space.lower[i], space.upper[i]);
            let d1 = (x[i] - xl) / (xu - xl);
            let d2 = (xu - x[i]) / (xu - xl);
            let u: f64 = self.rng.gen();
            let deltaq = if u <= 0.5 {
                let val = 2.0 * u + (1.0 - 2.0 * u) * (1.0 - d1).powf(eta + 1.0);
                val.powf(mut_pow) - 1.0
            } else {
                let val = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * (1.0 - d2).powf(eta + 1.0);
                1.0 - val.powf(mut_pow)
            };
            x[i] = (x[i] + deltaq * (xu - xl)).clamp(xl, xu);
        }
    }

    /// N offspring genotypes by tournament, SBX, mutation and duplicate elimination.
    fn offspring(&mut self) -> Vec<DVector<f64>> {
        let n_pop = self.population.len();
        let want = self.config.pop_size;
        let cd = self.crowding();
        let mut out: Vec<DVector<f64>> = Vec::with_capacity(want);
        for _ in 0..MAX_MATING_ROUNDS {
            let need = want - out.len();
            let matings = need.div_ceil(2);
            // 4 contestants per mating from concatenated random permutations.
            let mut contestants = Vec::with_capacity(4 * matings);
            while contestants.len() < 4 * matings {
                let mut perm: Vec<usize> = (0..n_pop).collect();
                perm.shuffle(&mut self.rng);
                contestants.extend(perm);
            }
            let mut batch = Vec::with_capacity(2 * matings);
            for m in 0..matings {
                let c = &contestants[4 * m..4 * m + 4];
                let a = self.tournament(c[0], c[1], &cd);
                let b = self.tournament(c[2], c[3], &cd);
                let (pa, pb) = (self.population[a].x.clone(), self.population[b].x.clone());
                let (mut c1, mut c2) = if self.rng.gen_bool(self.config.crossover_prob) {
                    self.sbx(&pa, &pb)
                } else {
                    (pa, pb)
                };
                for c in [&mut c1, &mut c2] {
                    if self.rng.gen_bool(self.config.mutation_prob) {
                        self.mutate(c);
                    }
                }
                batch.push(c1);
                batch.push(c2);
            }
            for c in batch {
                // Deliberate exact comparison: pymoo drops offspring identical to others.
                let dup = self.population.iter().any(|m| m.x == c) || out.contains(&c);
                if dup {
                    self.duplicates += 1;
                } else if out.len() < want {
                    out.push(c);
                }
            }
            if out.len() == want {
                break;
            }
        }
        out
    }
}

/// Indices of the N survivors of `fits` (constrained levels, the split level by crowding
/// distance descending, ties by index), in survival order.
fn survivors(fits: &[Fitness], n: usize) -> Vec<usize> {
    let mut out = Vec::with_capacity(n);
    for level in constrained_levels(fits) {
        let room = n - out.len();
        if room == 0 {
            break;
        }
        if level.len() <= room {
            out.extend(level);
        } else if fits[level[0]].is_feasible() {
            let objs: Vec<&[f64]> = level
                .iter()
                .map(|&i| {
                    fits[i]
                        .objectives()
                        .expect("this level holds feasible members only")
                })
                .collect();
            let cd = crowding_distance(&objs);
            let mut order: Vec<usize> = (0..level.len()).collect();
            order.sort_by(|&a, &b| cd[b].total_cmp(&cd[a]).then(a.cmp(&b)));
            out.extend(order[..room].iter().map(|&k| level[k]));
        } else {
            out.extend(&level[..room]);
        }
    }
    out
}

impl MoSolver for Nsga2 {
    fn ask(&mut self) -> Vec<DVector<f64>> {
        if self.pending.is_none() {
            let genotypes = if self.population.is_empty() {
                (0..self.config.pop_size)
                    .map(|k| match self.config.initial.get(k) {
                        Some(p) => DVector::from_column_slice(p),
                        None => self.config.space.sample_uniform(&mut self.rng),
                    })
                    .collect()
            } else {
                self.offspring()
            };
            self.pending = Some(genotypes);
        }
        self.pending
            .as_ref()
            .expect("ask fills the pending genotypes just above")
            .iter()
            .map(|x| self.config.space.repair(x))
            .collect()
    }

    fn tell(&mut self, fitness: &[Fitness]) -> Result<(), MooError> {
        let Some(pending) = self.pending.as_ref() else {
            return Err(MooError::NoPendingAsk);
        };
        if fitness.len() != pending.len() {
            return Err(MooError::FitnessCount {
                expected: pending.len(),
                got: fitness.len(),
            });
        }
        let fits: Vec<Fitness> = fitness
            .iter()
            .enumerate()
            .map(|(k, f)| f.sanitised(self.config.objectives, k))
            .collect::<Result<_, _>>()?;
        let pending = self
            .pending
            .take()
            .expect("tell returned early when nothing was pending");
        let told = pending.len() as u64;
        let mut merged = std::mem::take(&mut self.population);
        for (k, (x, f)) in pending.into_iter().zip(fits).enumerate() {
            let evaluated = self.config.space.repair(&x);
            if let Some(obj) = f.objectives() {
                self.archive
                    .insert(evaluated.as_slice(), obj, self.evaluations + k as u64);
            }
            merged.push(Member {
                x,
                evaluated,
                fitness: f,
            });
        }
        self.evaluations += told;
        self.generation += 1;
        let fits: Vec<Fitness> = merged.iter().map(|m| m.fitness.clone()).collect();
        let keep = survivors(&fits, self.config.pop_size);
        let mut slots: Vec<Option<Member>> = merged.into_iter().map(Some).collect();
        self.population = keep
            .into_iter()
            .map(|i| {
                slots[i]
                    .take()
                    .expect("survivors lists each merged index at most once")
            })
            .collect();
        Ok(())
    }

    fn archive(&self) -> &Archive {
        &self.archive
    }

    fn evaluations(&self) -> u64 {
        self.evaluations
    }

    fn generation(&self) -> u64 {
        self.generation
    }

    fn batch_size(&self) -> usize {
        match &self.pending {
            Some(p) => p.len(),
            None => self.config.pop_size,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::moo::testfns::TestProblem;
    use crate::moo::{evaluate_all, run};

    fn feas(a: f64, b: f64) -> Fitness {
        Fitness::Feasible(vec![a, b])
    }

    fn solver(pop: usize, seed: u64) -> Nsga2 {
        let mut cfg = Nsga2Config::new(SearchSpace::unit(4), seed);
        cfg.pop_size = pop;
        Nsga2::new(&cfg).unwrap()
    }

    #[test]
    fn survival_by_levels_then_crowding() {
        // Front {0,1,2,3} = (0,4), (1,2), (1.5,1.9), (4,0); dominated 4 = (5,5). Crowding
        // (ranges 4, 4): 1 → (1.5−0)/4 + (4−1.9)/4 = 0.9, 2 → (4−1)/4 + (2−0)/4 = 1.25. N = 3
        // keeps the two ends and 2.
        let fits = [
            feas(0.0, 4.0),
            feas(1.0, 2.0),
            feas(1.5, 1.9),
            feas(4.0, 0.0),
            feas(5.0, 5.0),
        ];
        assert_eq!(survivors(&fits, 3), vec![0, 3, 2]);
        assert_eq!(survivors(&fits, 5), vec![0, 1, 2, 3, 4]);
        let fits = [
            Fitness::Infeasible { violation: 0.3 },
            Fitness::Infeasible { violation: 0.1 },
            feas(9.0, 9.0),
        ];
        assert_eq!(survivors(&fits, 2), vec![2, 1]);
    }

    #[test]
    fn sbx_and_mutation_stay_in_the_box_and_cross_half_the_variables() {
        let mut ga = solver(10, 4);
        let p1 = DVector::from_vec(vec![0.2, 0.9, 0.5, 0.0]);
        let p2 = DVector::from_vec(vec![0.6, 0.1, 0.5, 1.0]);
        let mut crossed = 0;
        for _ in 0..2000 {
            let (c1, c2) = ga.sbx(&p1, &p2);
            for i in 0..4 {
                assert!((0.0..=1.0).contains(&c1[i]) && (0.0..=1.0).contains(&c2[i]));
            }
            // Equal parent values are never crossed.
            assert_eq!((c1[2], c2[2]), (0.5, 0.5));
            if c1[0] != p1[0] && c1[0] != p2[0] {
                crossed += 1;
            }
            let mut m = p1.clone();
            ga.mutate(&mut m);
            assert!(m.iter().all(|v| (0.0..=1.0).contains(v)));
        }
        // Variables are crossed with probability 0.5 (binomial, sd 22).
        assert!((880..1120).contains(&crossed), "{crossed}");
    }

    #[test]
    fn sbx_far_from_the_bounds_keeps_the_parents_mean() {
        // With bounds 1000 away, β ≈ 5000 and β^(−16) vanishes: both children use the same
        // spread factor, so c1 + c2 = p1 + p2 (the unbounded SBX of Deb & Agrawal 1995).
        let mut cfg = Nsga2Config::new(SearchSpace::new(vec![-1000.0; 2], vec![1000.0; 2]), 8);
        cfg.crossover_var_prob = 1.0;
        let mut ga = Nsga2::new(&cfg).unwrap();
        let p1 = DVector::from_vec(vec![0.2, -3.0]);
        let p2 = DVector::from_vec(vec![0.6, 5.0]);
        let mut spread = 0.0;
        for _ in 0..500 {
            let (c1, c2) = ga.sbx(&p1, &p2);
            assert!((c1[0] + c2[0] - 0.8).abs() < 1e-12, "{} {}", c1[0], c2[0]);
            assert!((c1[1] + c2[1] - 2.0).abs() < 1e-12);
            spread += (c1[0] - c2[0]).abs() / 0.4;
        }
        // |c1 − c2|/|p1 − p2| = β_q with density (η+1)/2 β^η on [0, 1] and (η+1)/2 β^−(η+2)
        // above: E β_q = (η+1)/2 (1/(η+2) + 1/η) = 8 (1/17 + 1/15) = 1.00392 for η = 15, sd
        // 0.09, so the mean of 500 lies within ±0.02 (5 sd).
        let mean = spread / 500.0;
        assert!((mean - 1.00392).abs() < 0.02, "{mean}");
    }

    #[test]
    fn resumes_bit_for_bit_and_ignores_the_thread_count() {
        for problem in [TestProblem::Mixed, TestProblem::Constr] {
            let mut cfg = Nsga2Config::new(problem.space(), 5);
            cfg.pop_size = 20;
            let mut whole = Nsga2::new(&cfg).unwrap();
            run(&mut whole, &problem, 400, |_| {}).unwrap();
            let mut part = Nsga2::new(&cfg).unwrap();
            run(&mut part, &problem, 200, |_| {}).unwrap();
            let mut resumed: Nsga2 =
                serde_json::from_str(&serde_json::to_string(&part).unwrap()).unwrap();
            run(&mut resumed, &problem, 400, |_| {}).unwrap();
            let whole_json = serde_json::to_string(&whole).unwrap();
            assert_eq!(
                serde_json::to_string(&resumed).unwrap(),
                whole_json,
                "{problem}"
            );
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(1)
                .build()
                .unwrap();
            let single = pool.install(|| {
                let mut ga = Nsga2::new(&cfg).unwrap();
                run(&mut ga, &problem, 400, |_| {}).unwrap();
                serde_json::to_string(&ga).unwrap()
            });
            assert_eq!(single, whole_json);
        }
    }

    #[test]
    fn ask_tell_contract_and_progress_on_zdt1() {
        let mut cfg = Nsga2Config::new(TestProblem::Zdt1.space(), 3);
        cfg.pop_size = 40;
        let mut ga = Nsga2::new(&cfg).unwrap();
        assert!(matches!(ga.tell(&[]), Err(MooError::NoPendingAsk)));
        let xs = ga.ask();
        assert_eq!(ga.ask(), xs);
        assert!(matches!(
            ga.tell(&[feas(0.0, 0.0)]),
            Err(MooError::FitnessCount {
                expected: 40,
                got: 1
            })
        ));
        ga.tell(&evaluate_all(&TestProblem::Zdt1, &xs)).unwrap();
        let hv0 = ga.archive().hypervolume_2d([1.0, 1.0]);
        run(&mut ga, &TestProblem::Zdt1, 4000, |_| {}).unwrap();
        let hv = ga.archive().hypervolume_2d([1.0, 1.0]);
        assert_eq!(ga.evaluations(), 4000);
        assert_eq!(ga.population_points().len(), 40);
        // A random population of 40 has HV ≈ 0 against (1, 1); 4000 evaluations reach most
        // of the optimal 2/3.
        assert!(hv0 < 0.2 && hv > 0.55, "{hv0} → {hv}");
    }

    #[test]
    fn rejects_bad_configs() {
        let ok = Nsga2Config::new(SearchSpace::unit(3), 1);
        let mut c = ok.clone();
        c.pop_size = 1;
        assert!(Nsga2::new(&c).is_err());
        let mut c = ok.clone();
        c.crossover_prob = 1.5;
        assert!(Nsga2::new(&c).is_err());
        let mut c = ok.clone();
        c.objectives = 0;
        assert!(Nsga2::new(&c).is_err());
        let mut c = ok;
        c.initial = vec![vec![0.5, 0.5]];
        assert!(Nsga2::new(&c).is_err());
    }
}
