//! Tests of the MO-CMA-ES: its constants, selection, discrete floor and updates by hand, its
//! checkpoints and threads, and convergence on ZDT1 and CONSTR.

use super::*;
use crate::cmaes::Discrete;
use crate::moo::testfns::TestProblem;
use crate::moo::{evaluate_all, run};

fn feas(a: f64, b: f64) -> Fitness {
    Fitness::Feasible(vec![a, b])
}

#[test]
fn strategy_constants_for_n_13() {
    // IHR07 with λ = 1, n = 13: p_t = 2/11, d = 7.5, c_p = (2/11)/(24/11) = 1/12,
    // c_c = 2/15, c_cov = 2/175.
    let p = Params::new(13);
    assert!((P_TARGET - 2.0 / 11.0).abs() < 1e-16);
    assert!((p.d - 7.5).abs() < 1e-15);
    assert!((p.c_p - 1.0 / 12.0).abs() < 1e-16);
    assert!((p.c_c - 2.0 / 15.0).abs() < 1e-16);
    assert!((p.c_cov - 2.0 / 175.0).abs() < 1e-17);
}

#[test]
fn selection_by_levels_then_hypervolume() {
    // μ = 3 of: front {0, 1, 2, 3} = (0,4), (1,2), (1.5,1.9), (4,0) and a dominated 4.
    // Contributions with the ends infinite: 1 → (1.5−1)(4−2) = 1, 2 → (4−1.5)(2−1.9) =
    // 0.25: point 2 goes, the dominated point 4 was never in.
    let fits = [
        feas(0.0, 4.0),
        feas(1.0, 2.0),
        feas(1.5, 1.9),
        feas(4.0, 0.0),
        feas(5.0, 5.0),
    ];
    assert_eq!(select(&fits, 3), vec![true, true, false, true, false]);
    // Removal is greedy and recomputed: μ = 2 removes 2 (0.25) and then 1 (now
    // (4−1)(4−2) = 6 but the ends are infinite).
    assert_eq!(select(&fits, 2), vec![true, false, false, true, false]);
    // A whole front fits, the next level is split.
    assert_eq!(select(&fits, 5), vec![true; 5]);
    // Feasible before infeasible; infeasible by violation; equal violations keep the newest.
    let fits = [
        Fitness::Infeasible { violation: 0.1 },
        feas(9.0, 9.0),
        Fitness::Infeasible { violation: 0.3 },
        Fitness::Infeasible { violation: 0.1 },
        Fitness::Infeasible { violation: 0.1 },
    ];
    assert_eq!(select(&fits, 3), vec![false, true, false, true, true]);
    // Equal objectives: the lower index (the parent) goes.
    let fits = [
        feas(0.0, 1.0),
        feas(0.5, 0.5),
        feas(1.0, 0.0),
        feas(0.5, 0.5),
    ];
    assert_eq!(select(&fits, 3), vec![true, false, true, true]);
}

#[test]
fn discrete_floor_keeps_the_probability_of_leaving_a_level() {
    // Six levels on [0, 1]: inner half-width h = 0.1. With α = 0.05, Φ⁻¹(0.975) =
    // 1.959964: s_min = 0.1/1.959964 = 0.0510213. An individual with σ = 0.01, C = I has
    // s = 0.01, so A = 5.10213; a continuous coordinate keeps A = 1.
    let space = SearchSpace::unit(2).with_discrete(vec![Discrete::uniform(1, 0.0, 1.0, 6)]);
    let mut cfg = MoCmaConfig::new(space, 1);
    cfg.mu = 2;
    cfg.sigma0 = 0.01;
    cfg.discrete_floor = DiscreteFloor::Level { alpha: Some(0.05) };
    let es = MoCmaEs::new(&cfg).unwrap();
    let ind = Individual {
        x: DVector::from_vec(vec![0.5, 0.41]),
        evaluated: DVector::from_vec(vec![0.5, 0.4]),
        fitness: feas(0.0, 0.0),
        penalised: feas(0.0, 0.0),
        sigma: 0.01,
        p_succ: P_TARGET,
        p_c: DVector::zeros(2),
        c: DMatrix::identity(2, 2),
    };
    let a = es.floor_scaling(&ind);
    assert_eq!(a[0], 1.0);
    assert!(
        (a[1] - 0.1 / 1.959_963_984_540_054 / 0.01).abs() < 1e-9,
        "{}",
        a[1]
    );
    // End level 0 (cell [0, 0.1]): h = 0.1 as well. A large σ needs no floor.
    let mut at_end = ind.clone();
    at_end.x[1] = -0.2;
    assert!((es.floor_scaling(&at_end)[1] - a[1]).abs() < 1e-12);
    let mut wide = ind;
    wide.sigma = 0.2;
    assert_eq!(es.floor_scaling(&wide)[1], 1.0);
    // Off: no scaling; the default α is 1/(nλ) (n = 2, λ = μ = 2 here: α = 1/4,
    // Φ⁻¹(1 − 1/8) = 1.1503494; for fivebar's n = 13, λ = 20: Φ⁻¹(1 − 1/520) = 2.8905116).
    cfg.discrete_floor = DiscreteFloor::Off;
    assert_eq!(MoCmaEs::new(&cfg).unwrap().floor_z, None);
    cfg.discrete_floor = DiscreteFloor::default();
    let z = MoCmaEs::new(&cfg).unwrap().floor_z.unwrap();
    assert!((z - 1.150_349_380_376_008).abs() < 1e-12, "{z}");
    let mut big = MoCmaConfig::new(SearchSpace::unit(13), 1);
    big.mu = 20;
    let z = MoCmaEs::new(&big).unwrap().floor_z.unwrap();
    assert!((z - 2.890_511_560_691_739).abs() < 1e-10, "{z}");
}

#[test]
fn step_size_and_covariance_updates_by_hand() {
    // n = 2: d = 2, c_p = 1/12, c_c = 1/2, c_cov = 0.2.
    let mut cfg = MoCmaConfig::new(SearchSpace::unit(2), 1);
    cfg.sigma0 = 0.5;
    let es = MoCmaEs::new(&cfg).unwrap();
    let mut ind = Individual {
        x: DVector::zeros(2),
        evaluated: DVector::zeros(2),
        fitness: feas(0.0, 0.0),
        penalised: feas(0.0, 0.0),
        sigma: 0.5,
        p_succ: P_TARGET,
        p_c: DVector::zeros(2),
        c: DMatrix::identity(2, 2),
    };
    es.update_step_size(&mut ind, true);
    // p̄ = (11/12)(2/11) + 1/12 = 1/4; σ = 0.5 exp((1/4 − 2/11)/(2 · 9/11)) = 0.5 e^{1/24}.
    assert!((ind.p_succ - 0.25).abs() < 1e-15);
    assert!((ind.sigma - 0.5 * (1.0f64 / 24.0).exp()).abs() < 1e-15);
    let y = DVector::from_vec(vec![1.0, 0.0]);
    es.update_covariance(&mut ind, &y);
    // p̄ < 0.44: p_c = √(3/4)·(1, 0); C = 0.8 I + 0.2 · 3/4 e1 e1ᵀ.
    assert!((ind.p_c[0] - 0.75f64.sqrt()).abs() < 1e-15);
    assert!((ind.c[(0, 0)] - 0.95).abs() < 1e-15 && (ind.c[(1, 1)] - 0.8).abs() < 1e-15);
    assert_eq!(ind.c[(0, 1)], 0.0);
    // Above the threshold: p_c shrinks, C = (1 − 0.2 + 0.2·3/4) C + 0.2 p_c p_cᵀ.
    ind.p_succ = 0.5;
    let c_before = ind.c.clone();
    let pc = ind.p_c.clone() * 0.5;
    es.update_covariance(&mut ind, &y);
    let expect = c_before * 0.95 + (&pc * pc.transpose()) * 0.2;
    assert!((ind.c - expect).norm() < 1e-15);
}

fn zdt1_config(seed: u64) -> MoCmaConfig {
    let mut cfg = MoCmaConfig::new(TestProblem::Zdt1.space(), seed);
    cfg.mu = 10;
    cfg
}

#[test]
fn resumes_bit_for_bit_from_a_checkpoint() {
    for (problem, lambda) in [(TestProblem::Mixed, None), (TestProblem::Constr, Some(4))] {
        let mut cfg = MoCmaConfig::new(problem.space(), 3);
        cfg.mu = 8;
        cfg.lambda = lambda;
        let mut whole = MoCmaEs::new(&cfg).unwrap();
        run(&mut whole, &problem, 400, |_| {}).unwrap();
        let mut part = MoCmaEs::new(&cfg).unwrap();
        run(&mut part, &problem, 200, |_| {}).unwrap();
        let json = serde_json::to_string(&part).unwrap();
        let mut resumed: MoCmaEs = serde_json::from_str(&json).unwrap();
        run(&mut resumed, &problem, 400, |_| {}).unwrap();
        assert_eq!(resumed.evaluations(), whole.evaluations());
        assert_eq!(
            serde_json::to_string(&resumed).unwrap(),
            serde_json::to_string(&whole).unwrap(),
            "{problem}"
        );
        // A checkpoint taken between ask and tell resumes too.
        let mut a = MoCmaEs::new(&cfg).unwrap();
        let xs = a.ask();
        let mut b: MoCmaEs = serde_json::from_str(&serde_json::to_string(&a).unwrap()).unwrap();
        assert_eq!(b.ask(), xs);
        let fits = evaluate_all(&problem, &xs);
        a.tell(&fits).unwrap();
        b.tell(&fits).unwrap();
        assert_eq!(a.ask(), b.ask());
    }
}

#[test]
fn same_result_on_one_and_two_threads() {
    let result = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut es = MoCmaEs::new(&zdt1_config(9)).unwrap();
            run(&mut es, &TestProblem::Zdt1, 500, |_| {}).unwrap();
            serde_json::to_string(&es).unwrap()
        })
    };
    assert_eq!(result(1), result(2));
    // A different seed gives a different run.
    let mut other = MoCmaEs::new(&zdt1_config(10)).unwrap();
    run(&mut other, &TestProblem::Zdt1, 500, |_| {}).unwrap();
    assert_ne!(serde_json::to_string(&other).unwrap(), result(1));
}

#[test]
fn ask_tell_contract() {
    let mut es = MoCmaEs::new(&zdt1_config(1)).unwrap();
    assert!(matches!(es.tell(&[]), Err(MooError::NoPendingAsk)));
    let xs = es.ask();
    assert_eq!(xs.len(), 10);
    assert_eq!(es.ask(), xs, "ask is repeatable until tell");
    assert!(matches!(
        es.tell(&[feas(0.0, 0.0)]),
        Err(MooError::FitnessCount {
            expected: 10,
            got: 1
        })
    ));
    let three = vec![Fitness::Feasible(vec![0.0; 3]); 10];
    assert!(matches!(
        es.tell(&three),
        Err(MooError::BadFitness { index: 0, .. })
    ));
    es.tell(&evaluate_all(&TestProblem::Zdt1, &xs)).unwrap();
    assert_eq!((es.evaluations(), es.generation()), (10, 1));
    // Every candidate lies in the box.
    for _ in 0..30 {
        let xs = es.ask();
        assert!(xs
            .iter()
            .all(|x| TestProblem::Zdt1.space().contains(x.as_slice())));
        es.tell(&evaluate_all(&TestProblem::Zdt1, &xs)).unwrap();
    }
    assert_eq!(es.population_points().len(), 10);
    assert!(es.sigmas().iter().all(|s| s.is_finite() && *s > 0.0));
}

#[test]
fn rejects_bad_configs() {
    let ok = zdt1_config(1);
    let mut c = ok.clone();
    c.mu = 0;
    assert!(MoCmaEs::new(&c).is_err());
    let mut c = ok.clone();
    c.lambda = Some(0);
    assert!(MoCmaEs::new(&c).is_err());
    let mut c = ok.clone();
    c.sigma0 = 0.0;
    assert!(MoCmaEs::new(&c).is_err());
    let mut c = ok.clone();
    c.initial = vec![vec![2.0; 13]];
    assert!(MoCmaEs::new(&c).is_err());
    let mut c = ok.clone();
    c.discrete_floor = DiscreteFloor::Level { alpha: Some(0.9) };
    assert!(MoCmaEs::new(&c).is_err());
    let mut c = ok;
    c.initial = vec![vec![0.5; 13]];
    let mut es = MoCmaEs::new(&c).unwrap();
    assert_eq!(es.ask()[0].as_slice(), &[0.5; 13]);
}

#[test]
fn converges_on_zdt1_and_finds_the_feasible_region_of_constr() {
    // Budgets far below the benchmark's; thresholds well below what docs/moo.md reports.
    let mut es = MoCmaEs::new(&zdt1_config(2)).unwrap();
    run(&mut es, &TestProblem::Zdt1, 3000, |_| {}).unwrap();
    let hv = es.archive().hypervolume_2d([1.0, 1.0]);
    assert!(hv > 0.55, "ZDT1 HV {hv}");
    let cfg = MoCmaConfig::new(TestProblem::Constr.space(), 2);
    let mut es = MoCmaEs::new(&cfg).unwrap();
    run(&mut es, &TestProblem::Constr, 3000, |_| {}).unwrap();
    assert!(es.population_fitness().iter().all(|f| f.is_feasible()));
    let hv = es.archive().hypervolume_2d(TestProblem::Constr.reference());
    assert!(hv > 3.0, "CONSTR HV {hv}");
}
