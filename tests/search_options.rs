//! Each search option docs/reference.md documents, run once through `fivebar optimize`: the published
//! set-up (`--bounds reference --discrete round`), IPOP and BIPOP restarts, a resume across a
//! restart, and `fivebar bench --json`.
//!
//! **Why the restarts happen here.** With the default settings each CMA-ES instance may run for
//! 1000 generations (`--max-generations` limits each instance under restarts), too long for a
//! test. These runs start with σ0 = 1e-12, below pycma's tolx = 1e-11 (stage2-jump.md §8.3): after
//! the first generation of an instance σ·max(|p_c|, √C_ii) < 1e-11 for every coordinate, TolX
//! ends the instance and the restart strategy starts the next one, with the same σ0, so every
//! instance lasts exactly one generation. Case Nominal has no discrete coordinates, whose margin
//! would keep the step size of those coordinates above tolx.

mod common;

use std::collections::HashMap;
use std::fs;
use std::path::Path;

use common::{
    assert_same_run, csv_rows, fivebar, json_file, num, optimize, spawn_until_generation, succeeded,
};
use serde_json::Value;

type Row = HashMap<String, String>;

/// Restarts need a whole-run budget (`--max-evals`); this one is never reached: `--max-restarts`
/// ends these runs first.
const RESTART: [&str; 6] = [
    "--case",
    "nominal",
    "--sigma0",
    "1e-12",
    "--max-evals",
    "1000000",
];

/// The published set-up: the reference's x0 (stage2-jump.md §8.3, in physical units l1 = l2 =
/// 0.25, l3 = 0.1, z0 = 0.35, l0 = 5, α0 = 0, motors 3 and 4 = U12 and MN8014, ratios 10, K 550,
/// C 5, T 30), the code's bounds (g ∈ [4, 35], l0 ∈ [0, 10], §8.1) and raw ratios rounded only
/// for the table.
#[test]
fn the_published_setup_starts_at_the_reference_x0_with_the_code_bounds() {
    let tmp = tempfile::tempdir().unwrap();
    let published = ["--bounds", "reference", "--discrete", "round"];
    // σ0 = 1e-12: every sample of the first generation is x0 (to 1e-9).
    let at_x0 = tmp.path().join("x0");
    optimize(
        &at_x0,
        &[
            &published[..],
            &[
                "--sigma0",
                "1e-12",
                "--restarts",
                "none",
                "--popsize",
                "8",
                "--max-generations",
                "1",
            ],
        ]
        .concat(),
    );
    let rows = csv_rows(&fs::read_to_string(at_x0.join("samples.csv")).unwrap());
    assert_eq!(rows.len(), 8);
    let x0 = [
        ("l1", 0.25),
        ("l2", 0.25),
        ("l3", 0.1),
        ("z0", 0.35),
        ("l0", 5.0),
        ("alpha0", 0.0),
        ("M_l", 3.0),
        ("M_r", 4.0),
        ("g_l", 10.0),
        ("g_r", 10.0),
        ("K", 550.0),
        ("C", 5.0),
        ("T", 30.0),
    ];
    for row in &rows {
        for (col, want) in x0 {
            assert!((num(row, col) - want).abs() < 1e-9, "{col}: {}", row[col]);
        }
        assert_eq!(
            (row["motor_l"].as_str(), row["motor_r"].as_str()),
            ("U12", "MN8014")
        );
    }
    let config = fs::read_to_string(at_x0.join("config.toml")).unwrap();
    for line in [
        "bounds = \"reference\"",
        "discrete = \"round\"",
        "popsize = 8",
        "seed = 5",
    ] {
        assert!(config.lines().any(|l| l == line), "{line} not in {config}");
    }
    let summary = fs::read_to_string(at_x0.join("summary.md")).unwrap();
    assert!(
        summary.contains("bounds `Reference`, discrete coordinates `Round`"),
        "{summary}"
    );

    // A wider search: every sample inside the code's bounds, some outside the paper's (g > 25
    // or l0 < 0.2), and ratios raw (off the 0.1 grid). The same search with the default
    // (paper bounds, margin) stays inside g ≤ 25, l0 ∈ [0.2, 7] with ratios on the grid.
    let wide = [
        "--sigma0",
        "0.3",
        "--seed",
        "1",
        "--restarts",
        "none",
        "--popsize",
        "8",
        "--max-generations",
        "3",
    ];
    let reference = tmp.path().join("reference");
    optimize(&reference, &[&published[..], &wide[..]].concat());
    let paper = tmp.path().join("paper");
    optimize(&paper, &wide);
    let on_grid = |g: f64| ((10.0 * g) - (10.0 * g).round()).abs() < 1e-9;
    let rows = csv_rows(&fs::read_to_string(reference.join("samples.csv")).unwrap());
    let mut outside_paper = 0;
    let mut raw = 0;
    for row in &rows {
        let (l0, gl, gr) = (num(row, "l0"), num(row, "g_l"), num(row, "g_r"));
        assert!((0.0..=10.0).contains(&l0), "l0 {l0}");
        for g in [gl, gr] {
            assert!((4.0..=35.0).contains(&g), "g {g}");
            raw += usize::from(!on_grid(g));
        }
        outside_paper += usize::from(gl > 25.0 || gr > 25.0 || l0 < 0.2);
    }
    assert!(outside_paper >= 1, "no sample outside the paper's bounds");
    assert!(raw >= 40, "{raw} of 48 ratios off the 0.1 grid");
    for row in csv_rows(&fs::read_to_string(paper.join("samples.csv")).unwrap()) {
        let l0 = num(&row, "l0");
        assert!((0.2..=7.0).contains(&l0), "paper bounds: l0 {l0}");
        for g in [num(&row, "g_l"), num(&row, "g_r")] {
            assert!(
                (4.0..=25.0).contains(&g) && on_grid(g),
                "paper bounds: g {g}"
            );
        }
    }
}

/// One entry per CMA-ES instance of a run: (run index, popsize, generations, evaluations),
/// from generations.csv; the samples.csv rows agree on the run index of each generation.
fn instances(dir: &Path) -> Vec<(u32, usize, usize, usize)> {
    let gens = csv_rows(&fs::read_to_string(dir.join("generations.csv")).unwrap());
    let samples = csv_rows(&fs::read_to_string(dir.join("samples.csv")).unwrap());
    let mut out: Vec<(u32, usize, usize, usize)> = Vec::new();
    for g in &gens {
        let run: u32 = g["run"].parse().unwrap();
        let popsize = num(g, "popsize") as usize;
        let rows: Vec<&Row> = samples
            .iter()
            .filter(|r| r["generation"] == g["generation"])
            .collect();
        assert_eq!(rows.len(), popsize, "generation {}", g["generation"]);
        assert!(rows.iter().all(|r| r["run"] == g["run"]));
        match out.last_mut() {
            Some(last) if last.0 == run => {
                assert_eq!(last.1, popsize, "the popsize changed within run {run}");
                last.2 += 1;
                last.3 += popsize;
            }
            _ => {
                assert_eq!(run as usize, out.len(), "run indices count up by one");
                out.push((run, popsize, 1, popsize));
            }
        }
    }
    out
}

/// IPOP (Auger & Hansen 2005): each restart doubles the population, λ_k = 8·2^k, and
/// `--max-restarts 3` allows four instances. The last one ends on TolX too, with no restart
/// left.
#[test]
fn ipop_restarts_double_the_population() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("ipop");
    optimize(
        &dir,
        &[
            &RESTART[..],
            &[
                "--restarts",
                "ipop",
                "--max-restarts",
                "3",
                "--popsize",
                "8",
            ],
        ]
        .concat(),
    );
    assert_eq!(
        instances(&dir),
        [(0, 8, 1, 8), (1, 16, 1, 16), (2, 32, 1, 32), (3, 64, 1, 64)]
    );
    let gens = csv_rows(&fs::read_to_string(dir.join("generations.csv")).unwrap());
    let evals: Vec<f64> = gens.iter().map(|g| num(g, "evaluations")).collect();
    assert_eq!(evals, [8.0, 24.0, 56.0, 120.0]);
    let summary = fs::read_to_string(dir.join("summary.md")).unwrap();
    assert!(
        summary.contains("Stopped after 4 generations and 120 evaluations (tolx)"),
        "{summary}"
    );
}

/// BIPOP (Hansen 2009): after the first instance, the regime that has used fewer evaluations
/// runs next. A large instance doubles λ (8·2^k); a small one has λ_s = ⌊λ0 (λ_l/(2λ0))^{U²}⌋
/// for some U ∈ [0, 1] (λ0 = 8, λ_l the last large λ) and may use about half the evaluations
/// of the last large instance (at least one generation). `--max-restarts 8`: nine instances.
#[test]
fn bipop_alternates_large_and_small_populations() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("bipop");
    optimize(
        &dir,
        &[
            &RESTART[..],
            &[
                "--restarts",
                "bipop",
                "--max-restarts",
                "8",
                "--popsize",
                "8",
            ],
        ]
        .concat(),
    );
    let runs = instances(&dir);
    assert_eq!(runs.len(), 9, "{runs:?}");
    let lambda0 = 8.0_f64;
    let (mut evals_large, mut evals_small) = (0usize, 0usize);
    let (mut large, mut last_large_evals) = (8usize, 0usize);
    let mut small_runs = 0;
    for (k, &(_, popsize, _, evaluations)) in runs.iter().enumerate() {
        let small = k > 0 && evals_small < evals_large;
        if small {
            small_runs += 1;
            let ratio = large as f64 / (2.0 * lambda0);
            let (a, b) = (lambda0 * ratio.min(1.0), lambda0 * ratio.max(1.0));
            assert!(
                (a.floor() as usize..=b.floor() as usize).contains(&popsize),
                "instance {k}: small λ {popsize} outside [{a}, {b}] ({runs:?})"
            );
            let budget = (last_large_evals / 2).max(popsize);
            assert!(
                evaluations < budget + popsize,
                "instance {k}: {evaluations} evaluations, budget {budget}"
            );
            evals_small += evaluations;
        } else {
            if k > 0 {
                large *= 2;
            }
            assert_eq!(popsize, large, "instance {k}: large λ ({runs:?})");
            evals_large += evaluations;
            last_large_evals = evaluations;
        }
    }
    assert!(small_runs >= 3 && large >= 32, "{runs:?}");
    // summary.md lists the nine instances with their λ and evaluations, as generations.csv has
    // them, and the spread of their lowest costs.
    let summary = fs::read_to_string(dir.join("summary.md")).unwrap();
    assert!(
        summary.contains("9 CMA-ES instances") && summary.contains("median"),
        "{summary}"
    );
    let table: Vec<Vec<&str>> = summary
        .lines()
        .skip_while(|l| !l.starts_with("| instance |"))
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| l.split('|').map(str::trim).collect())
        .collect();
    assert_eq!(table.len(), 9, "{summary}");
    for (k, (row, &(_, popsize, generations, evaluations))) in table.iter().zip(&runs).enumerate() {
        assert_eq!(row[1], (k + 1).to_string());
        assert_eq!(row[3], popsize.to_string(), "instance {k}");
        assert_eq!(row[5], generations.to_string(), "instance {k}");
        assert_eq!(row[6], evaluations.to_string(), "instance {k}");
    }
}

/// A run killed after a restart (its log shows run index 1 or more) and resumed ends exactly as
/// the uninterrupted run. IPOP with λ0 = 4 and six restarts: 4 + 8 + … + 256 = 508 evaluations,
/// most of them in the last instances, so the kill lands well before the end.
#[test]
fn a_run_killed_after_a_restart_resumes_to_the_uninterrupted_end() {
    let tmp = tempfile::tempdir().unwrap();
    let args: Vec<&str> = [
        &RESTART[..],
        &[
            "--restarts",
            "ipop",
            "--max-restarts",
            "6",
            "--popsize",
            "4",
        ],
    ]
    .concat();
    let whole = tmp.path().join("whole");
    optimize(&whole, &args);
    assert_eq!(instances(&whole).len(), 7);

    let killed = tmp.path().join("killed");
    let mut child = spawn_until_generation(&killed, &args, 2);
    child.kill().unwrap();
    child.wait().unwrap();
    let cp = json_file(&killed.join("checkpoint.json"));
    assert_eq!(cp["complete"], Value::Bool(false), "killed before the end");
    let partial = csv_rows(&fs::read_to_string(killed.join(".generations.partial.csv")).unwrap());
    let last_run: u32 = partial.last().unwrap()["run"].parse().unwrap();
    assert!(
        (1..6).contains(&last_run),
        "killed after a restart and before the last instance: run {last_run}"
    );
    let out = fivebar()
        .args(["optimize", "--quiet", "--resume"])
        .arg(&killed)
        .output()
        .unwrap();
    succeeded(&out);
    assert_same_run(&killed, &whole);
    assert_eq!(instances(&killed).len(), 7);
}

/// `fivebar bench --json`: its keys, and figures consistent with each other: the nominal
/// episode is 603 steps in strict physics (the reference's 590, stage2-jump.md §10), the rates are items and steps over seconds, and
/// the ratios are ratios of the measurements. Not its speed.
#[test]
fn bench_json_reports_consistent_measurements() {
    let out = fivebar()
        .args(["bench", "--episodes", "4", "--threads", "2", "--json"])
        .output()
        .unwrap();
    succeeded(&out);
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let mut keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    keys.sort();
    assert_eq!(
        keys,
        [
            "candidate_scaling",
            "episode_over_raw_1",
            "episode_over_raw_all",
            "episode_scaling",
            "footprint",
            "measurements",
            "physics",
            "steps_per_episode"
        ]
    );
    // The stack the episode used fits in the stack it has.
    let (used, size) = (
        v["footprint"]["maxuse_stack"].as_u64().unwrap(),
        v["footprint"]["nstack"].as_u64().unwrap(),
    );
    assert!(used > 0 && used <= size, "{used} of {size}");
    assert_eq!(v["physics"], "strict");
    // The nominal's episode in strict physics: 603 steps (`fivebar evaluate`; the reference's
    // is 590, stage2-jump.md).
    assert_eq!(v["steps_per_episode"], 603);
    let ms = v["measurements"].as_array().unwrap();
    let expect = [
        ("raw mj_step (replayed controls)", 1, 4),
        ("episode", 1, 4),
        ("raw mj_step (replayed controls)", 2, 4),
        ("episode", 2, 4),
        ("candidate (MJCF+load+episode)", 1, 2),
        ("candidate (MJCF+load+episode)", 2, 2),
    ];
    assert_eq!(ms.len(), expect.len());
    let f = |m: &Value, k: &str| m[k].as_f64().unwrap_or_else(|| panic!("{k} in {m}"));
    for (m, (what, threads, items)) in ms.iter().zip(expect) {
        let mut mk: Vec<&str> = m.as_object().unwrap().keys().map(String::as_str).collect();
        mk.sort();
        assert_eq!(
            mk,
            [
                "items",
                "items_per_s",
                "seconds",
                "steps_per_s",
                "threads",
                "what"
            ]
        );
        assert_eq!(m["what"], what);
        assert_eq!(m["threads"], threads);
        assert_eq!(m["items"], items);
        let s = f(m, "seconds");
        assert!(s > 0.0 && s.is_finite(), "{m}");
        let rel = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs();
        assert!(rel(f(m, "items_per_s"), items as f64 / s), "{m}");
        assert!(rel(f(m, "steps_per_s"), (items * 603) as f64 / s), "{m}");
    }
    let rate = |i: usize| f(&ms[i], "steps_per_s");
    let rel = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs();
    assert!(rel(f(&v, "episode_over_raw_1"), rate(1) / rate(0)));
    assert!(rel(f(&v, "episode_over_raw_all"), rate(3) / rate(2)));
    assert!(rel(f(&v, "episode_scaling"), rate(3) / rate(1)));
    assert!(rel(
        f(&v, "candidate_scaling"),
        f(&ms[5], "items_per_s") / f(&ms[4], "items_per_s")
    ));
    // Another design: its episode length is what `evaluate` reports for it.
    let c = Path::new("models/designs/published_C.toml");
    let out = fivebar()
        .args([
            "bench",
            "--episodes",
            "2",
            "--threads",
            "1",
            "--json",
            "--design",
        ])
        .arg(c)
        .output()
        .unwrap();
    succeeded(&out);
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        v["steps_per_episode"],
        common::evaluate_json(c, &[])["steps"]
    );
}

#[test]
fn bench_footprint_finds_room_to_spare_for_every_kind_of_simulation() {
    // 40 random designs and the four published ones, every kind of simulation a design gets.
    let out = fivebar()
        .args(["bench", "--json", "--threads", "2", "--footprint"])
        .arg("tests/data/random40.csv")
        .args([
            "models/designs/nominal.toml",
            "models/designs/published_A.toml",
            "models/designs/published_B.toml",
            "models/designs/published_C.toml",
        ])
        .output()
        .unwrap();
    succeeded(&out);
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let designs = v["designs"].as_u64().unwrap();
    assert_eq!(designs, 44);
    let rows = v["rows"].as_array().unwrap();
    let per_design = [1, 1, 1, 4];
    assert_eq!(rows.len(), per_design.len());
    let n = |r: &Value, k: &str| r[k].as_u64().unwrap_or_else(|| panic!("{k} in {r}"));
    for (r, k) in rows.iter().zip(per_design) {
        assert_eq!(n(r, "simulations") + n(r, "failed"), k * designs, "{r}");
        assert_eq!(n(r, "out_of_room"), 0, "{r}");
        let (m, s) = (&r["most"], &r["size"]);
        assert_eq!(
            (n(s, "nstack"), n(s, "njmax"), n(s, "nconmax")),
            (8192, 75, 18),
            "{r}"
        );
        // Four times the stack any simulation used, at least.
        assert!(
            n(m, "maxuse_stack") > 0 && 4 * n(m, "maxuse_stack") <= 8192,
            "{r}"
        );
        assert!(n(m, "maxuse_efc") <= 75 && n(m, "maxuse_con") <= 18, "{r}");
    }
}

/// Explore-refine (docs/search.md) without a front phase, draws or ladder, with full scans, in
/// turn, on Case B:
/// an explore instance from x0, then one scan per side of every motor and gear ratio (6 × 211 =
/// 1266 candidates in one generation, the other coordinates at the incumbent) and a local
/// CMA-ES with the four actuator coordinates held. The budget is never passed (the last
/// generation is cut to it), and a run killed inside the refinement resumes to the
/// uninterrupted end. (That a run is the same on one and two threads is checked on the
/// default search below: a scan is one generation of the same batch evaluation.)
#[test]
fn explore_refine_scans_the_actuators_and_resumes_inside_a_refinement() {
    let tmp = tempfile::tempdir().unwrap();
    let args = [
        "--case",
        "B",
        "--seed",
        "3",
        "--max-evals",
        "3700",
        "--explore-share",
        "0.05",
        "--explore-tol",
        "0.05",
        "--refine-evals",
        "320",
        "--front-share",
        "0",
        "--scan",
        "full",
        "--schedule",
        "in-turn",
        "--draws",
        "0",
        "--ladder-evals",
        "0",
    ];
    let one = tmp.path().join("one");
    optimize(&one, &args);

    let samples = csv_rows(&fs::read_to_string(one.join("samples.csv")).unwrap());
    assert_eq!(samples.len(), 3700, "exactly the budget");
    let gens = csv_rows(&fs::read_to_string(one.join("generations.csv")).unwrap());
    let sizes: Vec<usize> = gens.iter().map(|g| num(g, "popsize") as usize).collect();
    let first_scan = sizes.iter().position(|&p| p == 1266).expect("a scan");
    assert!(first_scan > 0, "explore first");
    assert!(sizes[..first_scan].iter().all(|&p| p == 16));
    assert_eq!(sizes[first_scan + 1], 1266, "then the other side");
    assert!(
        sizes[first_scan + 2..].iter().all(|&p| p <= 16),
        "{sizes:?}"
    );
    // Each scan holds every coordinate but one side's motor and ratio at the incumbent.
    for (k, side) in [(first_scan, "l"), (first_scan + 1, "r")] {
        let generation = &gens[k]["generation"];
        let rows: Vec<&Row> = samples
            .iter()
            .filter(|r| &r["generation"] == generation)
            .collect();
        let pairs: std::collections::HashSet<(String, String)> = rows
            .iter()
            .map(|r| {
                (
                    r[&format!("motor_{side}")].clone(),
                    r[&format!("g_{side}")].clone(),
                )
            })
            .collect();
        assert_eq!(pairs.len(), 1266, "every motor at every ratio");
        let other = if side == "l" { "r" } else { "l" };
        for col in ["z0", "l0", "alpha0", "K", "C", "T", &format!("g_{other}")] {
            assert!(rows.iter().all(|r| r[col] == rows[0][col]), "{col} varies");
        }
    }
    let summary = fs::read_to_string(one.join("summary.md")).unwrap();
    assert!(summary.contains("| 2 | scan | 1266 |"), "{summary}");
    assert!(summary.contains("refine (M_l "), "{summary}");

    let killed = tmp.path().join("killed");
    let mut child = spawn_until_generation(&killed, &args, first_scan + 4);
    child.kill().unwrap();
    child.wait().unwrap();
    let cp = json_file(&killed.join("checkpoint.json"));
    assert_eq!(cp["complete"], Value::Bool(false), "killed before the end");
    let out = fivebar()
        .args(["optimize", "--quiet", "--resume"])
        .arg(&killed)
        .output()
        .unwrap();
    succeeded(&out);
    assert_same_run(&killed, &one);
}

/// The default search on Case B: a front phase first (the default `fivebar front` of the same
/// seed on a fifth of the budget, its evaluations the run's first: instance 0), then explore
/// instances, then refinements with coarse-to-fine scans (every motor at every fifth gear
/// ratio, 6 × 43 points, then the ratios next to the three best of those). The front phase is
/// the front command's search, candidate for candidate; the run is the same on one and two
/// threads; runs killed inside the front phase and just after it resume to the uninterrupted
/// end.
#[test]
fn the_default_search_begins_with_the_front_and_resumes_inside_it() {
    let tmp = tempfile::tempdir().unwrap();
    let args = [
        "--case",
        "B",
        "--seed",
        "3",
        "--max-evals",
        "1800",
        "--explore-share",
        "0.05",
        "--explore-tol",
        "0.15",
        "--refine-evals",
        "320",
    ];
    let one = tmp.path().join("one");
    let two = tmp.path().join("two");
    optimize(&one, &[&args[..], &["--threads", "1"]].concat());
    optimize(&two, &[&args[..], &["--threads", "2"]].concat());
    assert_same_run(&two, &one);

    // A fifth of 1800 in generations of 20: 360 evaluations, 18 generations.
    let samples = csv_rows(&fs::read_to_string(one.join("samples.csv")).unwrap());
    assert_eq!(samples.len(), 1800, "exactly the budget");
    assert!(samples[..360].iter().all(|r| r["run"] == "0"));
    assert!(samples[360..].iter().all(|r| r["run"] != "0"));
    assert_eq!(samples[359]["generation"], "18");
    assert_eq!(samples[360]["generation"], "19");
    // The same candidates as `fivebar front` of that seed and budget.
    let front = tmp.path().join("front");
    let out = fivebar()
        .args([
            "front",
            "--quiet",
            "--case",
            "B",
            "--seed",
            "3",
            "--max-evals",
            "360",
            "--out",
        ])
        .arg(&front)
        .output()
        .unwrap();
    succeeded(&out);
    let front_rows = fs::read_to_string(front.join("samples.csv")).unwrap();
    let run_rows = fs::read_to_string(one.join("samples.csv")).unwrap();
    let head: Vec<&str> = run_rows.lines().take(361).collect();
    assert_eq!(front_rows.lines().collect::<Vec<_>>(), head);

    let gens = csv_rows(&fs::read_to_string(one.join("generations.csv")).unwrap());
    let sizes: Vec<usize> = gens.iter().map(|g| num(g, "popsize") as usize).collect();
    assert!(sizes[..18].iter().all(|&p| p == 20), "{sizes:?}");
    assert_eq!(num(&gens[17], "evaluations"), 360.0);
    let coarse = sizes.iter().position(|&p| p == 258).expect("a coarse scan");
    assert!(coarse > 18 && sizes[18..coarse].iter().all(|&p| p == 16));
    assert!((1..=24).contains(&sizes[coarse + 1]), "{sizes:?}");
    // The coarse scan: every motor at every fifth ratio (4.0, 4.5, …, 25.0); the fine one: the
    // ratios between those, each once.
    let of_generation = |k: usize| -> Vec<&Row> {
        samples
            .iter()
            .filter(|r| r["generation"] == gens[k]["generation"])
            .collect()
    };
    let tenths = |r: &Row| (num(r, "g_l") * 10.0).round() as i64;
    let coarse_rows = of_generation(coarse);
    assert!(coarse_rows.iter().all(|r| (tenths(r) - 40) % 5 == 0));
    let fine_rows = of_generation(coarse + 1);
    assert!(fine_rows.iter().all(|r| (tenths(r) - 40) % 5 != 0));
    let mut fine: Vec<(String, i64)> = fine_rows
        .iter()
        .map(|r| (r["motor_l"].clone(), tenths(r)))
        .collect();
    fine.sort();
    fine.dedup();
    assert_eq!(fine.len(), fine_rows.len(), "a fine point twice");
    let summary = fs::read_to_string(one.join("summary.md")).unwrap();
    assert!(
        summary.contains("| 1 | front (MO-CMA-ES) | 20 | 0.100 | 18 | 360 |"),
        "{summary}"
    );
    assert!(summary.contains("## Front phase"), "{summary}");

    for (name, cut) in [("in-front", 12), ("after-front", 20)] {
        let killed = tmp.path().join(name);
        let mut child = spawn_until_generation(&killed, &args, cut);
        child.kill().unwrap();
        child.wait().unwrap();
        let cp = json_file(&killed.join("checkpoint.json"));
        assert_eq!(
            cp["complete"],
            Value::Bool(false),
            "{name}: killed before the end"
        );
        let out = fivebar()
            .args(["optimize", "--quiet", "--resume"])
            .arg(&killed)
            .output()
            .unwrap();
        succeeded(&out);
        assert_same_run(&killed, &one);
    }
}
