//! The measurements of docs/moo.md, as ignored tests (they print tables, they assert nothing
//! about quality). Run them with
//!
//! ```sh
//! cargo test --release --lib moo::bench -- --ignored --nocapture --test-threads 1
//! ```
//!
//! Every test-problem run uses seeds 1..=10 and records the archive's hypervolume after the last
//! generation that fits into each budget (2000 and 8000 evaluations). The real problem through
//! the binary is `codesign::bench::bench_fivebar`.

use rayon::prelude::*;

use super::testfns::TestProblem;
use super::{run, DiscreteFloor, MoCmaConfig, MoCmaEs, MoSolver, Nsga2, Nsga2Config};

const SEEDS: std::ops::RangeInclusive<u64> = 1..=10;
const BUDGETS: [u64; 2] = [2000, 8000];

#[derive(Debug, Clone, Copy)]
enum Algo {
    MoCma {
        mu: usize,
        lambda: Option<usize>,
        sigma0: f64,
        floor: DiscreteFloor,
    },
    Nsga2 {
        pop: usize,
    },
}

impl Algo {
    fn mocma(mu: usize, sigma0: f64) -> Algo {
        Algo::MoCma {
            mu,
            lambda: None,
            sigma0,
            floor: DiscreteFloor::default(),
        }
    }

    fn label(&self) -> String {
        match self {
            Algo::MoCma {
                mu,
                lambda,
                sigma0,
                floor,
            } => {
                let l = lambda.map_or(String::new(), |l| format!(", λ={l}"));
                let f = match floor {
                    DiscreteFloor::Off => ", floor off".to_string(),
                    DiscreteFloor::Level { alpha: None } => ", floor α=1/(nλ)".to_string(),
                    DiscreteFloor::Level { alpha: Some(a) } => format!(", floor α={a:.3}"),
                };
                format!("MO-CMA-ES μ={mu}{l}, σ0={sigma0}{f}")
            }
            Algo::Nsga2 { pop } => format!("NSGA-II N={pop}"),
        }
    }
}

/// Archive hypervolume at each budget.
fn run_one(problem: TestProblem, algo: Algo, seed: u64) -> Vec<f64> {
    let r = problem.reference();
    let max = *BUDGETS.last().expect("budgets");
    let mut trace: Vec<(u64, f64)> = Vec::new();
    let mut record =
        |s: &dyn MoSolver| trace.push((s.evaluations(), s.archive().hypervolume_2d(r)));
    match algo {
        Algo::MoCma {
            mu,
            lambda,
            sigma0,
            floor,
        } => {
            let mut cfg = MoCmaConfig::new(problem.space(), seed);
            cfg.mu = mu;
            cfg.lambda = lambda;
            cfg.sigma0 = sigma0;
            cfg.discrete_floor = floor;
            let mut es = MoCmaEs::new(&cfg).expect("config");
            run(&mut es, &problem, max, |s| record(s)).expect("run");
        }
        Algo::Nsga2 { pop } => {
            let mut cfg = Nsga2Config::new(problem.space(), seed);
            cfg.pop_size = pop;
            let mut ga = Nsga2::new(&cfg).expect("config");
            run(&mut ga, &problem, max, |s| record(s)).expect("run");
        }
    }
    BUDGETS
        .iter()
        .map(|&b| {
            trace
                .iter()
                .rev()
                .find(|(e, _)| *e <= b)
                .map_or(0.0, |t| t.1)
        })
        .collect()
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    let pos = q * (sorted.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - lo as f64)
}

/// "median [min, max]" of the HV over the seeds, per budget.
fn summary(problem: TestProblem, algo: Algo) -> Vec<String> {
    let runs: Vec<Vec<f64>> = SEEDS
        .collect::<Vec<_>>()
        .par_iter()
        .map(|&s| run_one(problem, algo, s))
        .collect();
    (0..BUDGETS.len())
        .map(|b| {
            let mut v: Vec<f64> = runs.iter().map(|r| r[b]).collect();
            v.sort_by(f64::total_cmp);
            format!(
                "{:.4} [{:.4}, {:.4}]",
                quantile(&v, 0.5),
                v[0],
                v[v.len() - 1]
            )
        })
        .collect()
}

fn table(title: &str, problems: &[TestProblem], algos: &[Algo]) {
    println!("\n### {title}\n");
    println!("| problem (optimal HV) | algorithm | HV at 2000 | HV at 8000 |");
    println!("|---|---|---|---|");
    for &p in problems {
        for &a in algos {
            let s = summary(p, a);
            println!(
                "| {} ({:.4}) | {} | {} | {} |",
                p,
                p.optimal_hypervolume(),
                a.label(),
                s[0],
                s[1]
            );
        }
    }
}

#[test]
#[ignore = "benchmark: prints the tables of docs/moo.md"]
fn bench_defaults() {
    table(
        "Defaults against NSGA-II",
        &TestProblem::ALL,
        &[
            Algo::mocma(super::mocma::DEFAULT_MU, super::mocma::DEFAULT_SIGMA0),
            Algo::Nsga2 { pop: 100 },
        ],
    );
}

#[test]
#[ignore = "benchmark: MO-CMA-ES population size and initial step size"]
fn bench_mocma_parameters() {
    let mut algos = Vec::new();
    for mu in [10, 20, 50, 100] {
        for sigma0 in [0.1, 0.2, 0.3, 0.5] {
            algos.push(Algo::mocma(mu, sigma0));
        }
    }
    for (mu, lambda) in [(50, 10), (50, 2), (100, 10)] {
        algos.push(Algo::MoCma {
            mu,
            lambda: Some(lambda),
            sigma0: 0.2,
            floor: DiscreteFloor::default(),
        });
    }
    table("MO-CMA-ES parameters", &TestProblem::ALL, &algos);
}

#[test]
#[ignore = "benchmark: NSGA-II population size"]
fn bench_nsga2_parameters() {
    let algos: Vec<Algo> = [20, 50, 100, 200]
        .iter()
        .map(|&pop| Algo::Nsga2 { pop })
        .collect();
    table("NSGA-II population size", &TestProblem::ALL, &algos);
}

#[test]
#[ignore = "benchmark: the discrete floor on the mixed-integer problem"]
fn bench_discrete_floor() {
    let mut algos = Vec::new();
    // σ0 = 0.05 starts below the motor grid's s_min (0.035 to 0.057 for the α below), where a
    // plain elitist strategy is most likely to stay on its initial levels. `None` is the
    // default 1/(nλ) = 1/260.
    for sigma0 in [super::mocma::DEFAULT_SIGMA0, 0.05] {
        for floor in [
            DiscreteFloor::Off,
            DiscreteFloor::Level { alpha: None },
            DiscreteFloor::Level { alpha: Some(0.01) },
            DiscreteFloor::Level {
                alpha: Some(1.0 / 13.0),
            },
            DiscreteFloor::Level { alpha: Some(0.2) },
        ] {
            algos.push(Algo::MoCma {
                mu: super::mocma::DEFAULT_MU,
                lambda: None,
                sigma0,
                floor,
            });
        }
    }
    algos.push(Algo::Nsga2 { pop: 100 });
    table(
        "Discrete floor (MIXED13, MIXED13-R)",
        &[TestProblem::Mixed, TestProblem::MixedRotated],
        &algos,
    );
}
