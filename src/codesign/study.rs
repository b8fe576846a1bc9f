//! MO-CMA-ES and NSGA-II on fivebar's real distance–energy problem through the binary
//! (`fivebar batch`, as bench/nsga2_pymoo.py drives it from pymoo): the measurements of
//! docs/moo.md behind the front's defaults, as an ignored test. Run it with
//!
//! ```sh
//! cargo test --release --lib codesign::bench -- --ignored --nocapture --test-threads 1
//! ```
//!
//! Candidates are decoded by the co-design space itself (Case C, the paper's bounds) and
//! written as `fivebar batch` rows; an infeasible row's violation is the rule of
//! bench/nsga2_pymoo.py.

use std::path::{Path, PathBuf};
use std::process::Command;

use nalgebra::DVector;

use super::setup::{DiscreteChoice, Setup};
use super::variables::{BoundsKind, Case, Space};
use crate::moo::{
    DiscreteFloor, Fitness, MoCmaConfig, MoCmaEs, MoSolver, Nsga2, Nsga2Config, SearchSpace,
};
use crate::sim::audit::Physics;
use crate::sim::cost::MIN_HEIGHT;

const BUDGETS: [u64; 2] = [2000, 8000];

/// The reference point in the minimised objectives (−|X| [m], E [J]).
const REFERENCE: [f64; 2] = [0.0, crate::sim::cost::Energy::Mechanical.reference_j()];

/// Case C with the paper's bounds.
fn case_c() -> Space {
    Space::new(Case::C, BoundsKind::Paper)
}

/// The solvers' space: [0, 1]^13, with `discrete` the motors and gear ratios on their grids.
fn space(discrete: bool) -> SearchSpace {
    Setup {
        case: Case::C,
        bounds: BoundsKind::Paper,
        discrete: if discrete {
            DiscreteChoice::Margin
        } else {
            DiscreteChoice::Round
        },
        lambda_distance: 0.55,
        k_distance: 20.0,
        energy: crate::sim::cost::Energy::Mechanical,
        physics: Physics::Strict,
        robust: None,
        max_energy_j: f64::INFINITY,
        rise_margin_m: 0.0,
    }
    .search_space()
}

/// One CSV row of `fivebar batch` input for the normalised point `x`.
fn design_row(name: &str, x: &[f64]) -> String {
    let d = case_c().decode(x).design;
    let (l, c, a) = (&d.legs, &d.controller, &d.actuator);
    let v = |k: &str| c.get(k).expect("the spring-damper's parameter");
    // {:?} prints the shortest representation that reads back exactly.
    format!(
        "{name},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{},{:?},{},{:?}",
        l.l1,
        l.l2,
        l.l3,
        l.z0,
        v("K"),
        v("C"),
        v("T"),
        v("l0"),
        v("alpha0"),
        a.left.motor,
        a.left.gear_ratio,
        a.right.motor,
        a.right.gear_ratio
    )
}

/// Evaluates generations through `fivebar batch` in `work` (which also holds fivebar's
/// actuator-table cache).
struct Batch {
    bin: PathBuf,
    work: PathBuf,
    calls: u64,
}

impl Batch {
    fn evaluate(&mut self, xs: &[DVector<f64>]) -> Vec<Fitness> {
        let input = self.work.join("designs.csv");
        let output = self.work.join("results.csv");
        let mut text = String::from(
            "name,l1,l2,l3,z0,K,C,T,l0,alpha0,left.motor,left.gear_ratio,right.motor,right.gear_ratio\n",
        );
        for (k, x) in xs.iter().enumerate() {
            text.push_str(&design_row(&format!("c{k}"), x.as_slice()));
            text.push('\n');
        }
        std::fs::write(&input, text).expect("write designs");
        let status = Command::new(&self.bin)
            .current_dir(&self.work)
            .args(["batch", "designs.csv", "--quiet", "--out", "results.csv"])
            .status()
            .expect("run fivebar");
        assert!(status.success(), "fivebar batch failed");
        self.calls += 1;
        read_results(&output, xs.len())
    }
}

fn read_results(path: &Path, n: usize) -> Vec<Fitness> {
    let mut rdr = csv::Reader::from_path(path).expect("results");
    let h = rdr.headers().expect("header").clone();
    let col = |name: &str| h.iter().position(|c| c == name).expect("column");
    let (d, e, f, s, done, ht) = (
        col("distance_m"),
        col("energy_j"),
        col("feasible"),
        col("steps"),
        col("done_step"),
        col("height_m"),
    );
    let out: Vec<Fitness> = rdr
        .records()
        .map(|r| {
            let r = r.expect("row");
            let num = |i: usize| r[i].parse::<f64>().expect("number");
            if &r[f] == "true" {
                Fitness::Feasible(vec![-num(d).abs(), num(e)])
            } else {
                // The violation rule of bench/nsga2_pymoo.py.
                let violation = if num(s) == 0.0 {
                    2.0
                } else if num(done) == 0.0 {
                    1.0
                } else {
                    (MIN_HEIGHT - num(ht)).clamp(1e-12, 0.99)
                };
                Fitness::Infeasible { violation }
            }
        })
        .collect();
    assert_eq!(out.len(), n);
    out
}

/// MO-CMA-ES and NSGA-II on the real problem, through the binary. Environment: FIVEBAR_BIN
/// (default target/release/fivebar), FIVEBAR_SEEDS (default 1-5), FIVEBAR_ALGOS (comma list of
/// mocma (motors and gear ratios discrete, with the floor), mocma-nofloor, mocma-continuous (no
/// discrete coordinates: fivebar's decoding rounds the motors, gear ratios raw) and nsga2 (no
/// discrete coordinates, like pymoo); default all).
#[test]
#[ignore = "benchmark: needs the fivebar binary, about 2 minutes per MO-CMA-ES run"]
fn bench_fivebar() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let bin = std::env::var("FIVEBAR_BIN")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|_| root.join("target/release/fivebar"));
    let seeds: Vec<u64> = {
        let s = std::env::var("FIVEBAR_SEEDS").unwrap_or_else(|_| "1-5".into());
        let (a, b) = s.split_once('-').unwrap_or((&s, &s));
        (a.parse().expect("seed")..=b.parse().expect("seed")).collect()
    };
    let algos = std::env::var("FIVEBAR_ALGOS")
        .unwrap_or_else(|_| "nsga2,mocma,mocma-nofloor,mocma-continuous".into());
    let work = tempfile::tempdir().expect("tempdir");
    println!("\n| algorithm | seed | HV at 2000 | HV at 8000 | feasible | archive | batch calls |");
    println!("|---|---|---|---|---|---|---|");
    for algo in algos.split(',') {
        for &seed in &seeds {
            let mut batch = Batch {
                bin: bin.clone(),
                work: work.path().to_path_buf(),
                calls: 0,
            };
            let mut solver: crate::moo::Optimizer = match algo {
                "mocma" | "mocma-nofloor" | "mocma-continuous" => {
                    let mut cfg = MoCmaConfig::new(space(algo != "mocma-continuous"), seed);
                    if algo == "mocma-nofloor" {
                        cfg.discrete_floor = DiscreteFloor::Off;
                    }
                    crate::moo::Optimizer::MoCmaEs(MoCmaEs::new(&cfg).expect("config"))
                }
                "nsga2" => {
                    let cfg = Nsga2Config::new(space(false), seed);
                    crate::moo::Optimizer::Nsga2(Nsga2::new(&cfg).expect("config"))
                }
                other => panic!("unknown algorithm {other}"),
            };
            let mut hv_at = [0.0; 2];
            let mut feasible = 0usize;
            while solver.evaluations() + solver.batch_size() as u64 <= 8000 {
                let xs = solver.ask();
                let fits = batch.evaluate(&xs);
                feasible += fits.iter().filter(|f| f.is_feasible()).count();
                solver.tell(&fits).expect("tell");
                let hv = solver.archive().hypervolume_2d(REFERENCE);
                for (b, &budget) in BUDGETS.iter().enumerate() {
                    if solver.evaluations() <= budget {
                        hv_at[b] = hv;
                    }
                }
            }
            println!(
                "| {algo} | {seed} | {:.3} | {:.3} | {:.3} | {} | {} |",
                hv_at[0],
                hv_at[1],
                feasible as f64 / solver.evaluations() as f64,
                solver.archive().len(),
                batch.calls
            );
            let front: Vec<String> = solver
                .archive()
                .entries()
                .iter()
                .step_by((solver.archive().len() / 8).max(1))
                .map(|e| format!("({:.3} m, {:.2} J)", -e.objectives[0], e.objectives[1]))
                .collect();
            println!("  front sample: {}", front.join(" "));
        }
    }
}

#[test]
fn batch_rows_are_the_case_c_decoding_of_the_pymoo_script() {
    // Expected rows from bench/nsga2_pymoo.py's decode (an independent implementation): motor
    // 1 + 5·0.5 = 3.5 rounds half to even to 4 (MN8014), 1 + 5·0.1 = 1.5 to 2 (U10); z0 clipped
    // to l1 + l2 − 0.01 = 0.29; K = 50 + 0.123456·950 = 167.28 → 167.3; α0 = −π/2 + 0.75π.
    assert_eq!(
        design_row("a", &[0.5; 13]),
        "a,0.25,0.25,0.1,0.44999999999999996,525.0,5.0,30.0,3.6,0.0,MN8014,14.5,MN8014,14.5"
    );
    let x = [
        0.0, 0.0, 0.3, 1.0, 0.25, 0.75, 0.5, 0.1, 0.0, 1.0, 0.123456, 0.55, 0.999,
    ];
    assert_eq!(
        design_row("b", &x),
        "b,0.15,0.15,0.08,0.29,167.3,5.5,50.0,1.9,0.7853981633974483,MN8014,4.0,U10,25.0"
    );
    // The gear grid as levels of [0, 1]: 211 levels, 4.1 at (4.1 − 4)/21.
    let s = space(true);
    assert_eq!(s.discrete[2].levels.len(), 211);
    assert!((s.discrete[2].levels[1] - 0.1 / 21.0).abs() < 1e-15);
    s.validate().unwrap();
}
