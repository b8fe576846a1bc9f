//! `fivebar robustness` through the binary: thread independence, exact reproduction without
//! uncertainty, paired designs, outputs and bad input.

mod common;

use std::fs;
use std::path::Path;

use common::{fivebar, refused, succeeded, write};
use serde_json::Value;

fn robustness(dir: &Path, extra: &[&str]) -> std::process::Output {
    fivebar()
        .args(["robustness", "--quiet", "--out"])
        .arg(dir)
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn the_same_seed_gives_the_same_samples_on_one_and_two_threads() {
    let tmp = tempfile::tempdir().unwrap();
    let args = [
        "models/designs/nominal.toml",
        "models/designs/published_C.toml",
        "--samples",
        "40",
        "--seed",
        "3",
    ];
    for (t, name) in [("1", "one"), ("2", "two")] {
        succeeded(&robustness(
            &tmp.path().join(name),
            &[&args[..], &["--threads", t]].concat(),
        ));
    }
    let one = fs::read_to_string(tmp.path().join("one/robustness.csv")).unwrap();
    assert_eq!(
        one,
        fs::read_to_string(tmp.path().join("two/robustness.csv")).unwrap()
    );
    // Header + 40 samples of each design, the two designs on the same perturbations.
    let rows: Vec<&str> = one.lines().collect();
    assert_eq!(rows.len(), 1 + 80);
    let inputs = |l: &str| l.split(',').skip(2).take(19).collect::<Vec<_>>().join(",");
    for k in 0..40 {
        assert_eq!(inputs(rows[1 + k]), inputs(rows[41 + k]), "sample {k}");
    }
    for f in [
        "summary.json",
        "summary.md",
        "histograms.svg",
        "histograms.png",
        "tornado.svg",
        "tornado.png",
    ] {
        assert!(tmp.path().join("one").join(f).is_file(), "{f}");
    }
    // Another seed draws other perturbations.
    succeeded(&robustness(
        &tmp.path().join("other"),
        &[
            "models/designs/nominal.toml",
            "--samples",
            "40",
            "--seed",
            "4",
        ],
    ));
    let other = fs::read_to_string(tmp.path().join("other/robustness.csv")).unwrap();
    assert_ne!(inputs(other.lines().nth(1).unwrap()), inputs(rows[1]));
}

#[test]
fn without_uncertainty_every_sample_is_the_unperturbed_jump() {
    let tmp = tempfile::tempdir().unwrap();
    let zero = write(
        tmp.path(),
        "zero.toml",
        "friction = 0\ncontact_softness = 0\nlink_mass = 0\nactuator_mass = 0\nefficiency = 0\n\
         torque_constant = 0\nstart_height_m = 0\nlink_length_m = 0\ncontrol_delay = 0\n\
         fine_timestep = 0\nrotor_inertia = 0\n",
    );
    let out = tmp.path().join("out");
    succeeded(&robustness(
        &out,
        &[
            "models/designs/nominal.toml",
            "--samples",
            "12",
            "--perturb",
            zero.to_str().unwrap(),
        ],
    ));
    // The nominal jump in strict physics, in every sample, bit for bit equal to `evaluate
    // --json`: 3.4 % short of the published 0.726 m (stage2-jump.md §10), for its rotors'
    // inertia.
    let ev = fivebar()
        .args(["evaluate", "--json", "models/designs/nominal.toml"])
        .output()
        .unwrap();
    succeeded(&ev);
    let ev: Value = serde_json::from_slice(&ev.stdout).unwrap();
    let mut r = csv::Reader::from_path(out.join("robustness.csv")).unwrap();
    let h = r.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|x| x == n).unwrap();
    let mut n = 0;
    for rec in r.records() {
        let rec = rec.unwrap();
        for k in ["distance_m", "energy_j", "height_m", "cost"] {
            let v: f64 = rec[col(k)].parse().unwrap();
            assert_eq!(v.to_bits(), ev[k].as_f64().unwrap().to_bits(), "{k}");
        }
        let x: f64 = rec[col("distance_m")].parse().unwrap();
        // Shorter than the published 0.726 m (its rotors' inertia, its feet on the floor), by
        // less than 10 % (0.654 m).
        assert!(x < 0.726028061498637 && x > 0.9 * 0.726028061498637, "{x}");
        assert_eq!(&rec[col("friction_scale")], "1");
        n += 1;
    }
    assert_eq!(n, 12);
    let s: Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let d = &s["designs"][0];
    assert_eq!(d["physical_share"], 1.0);
    assert_eq!(d["distance_m"]["p5"], d["distance_m"]["p95"]);
    // Nothing varies: no sensitivity ranking.
    assert_eq!(d["sensitivity"].as_array().unwrap().len(), 0);
}

#[test]
fn default_uncertainties_spread_the_jump_and_rank_the_inputs() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    succeeded(&robustness(
        &out,
        &["models/designs/published_C.toml", "--samples", "60"],
    ));
    let s: Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let d = &s["designs"][0];
    let p = |k: &str| d["distance_m"][k].as_f64().unwrap();
    // The unperturbed C jumps 0.792 m in strict physics (tests/physics_audit.rs: the published
    // 1.030 m, standing on the floor and with its rotors' inertia); the perturbed ones spread
    // around it.
    assert!(p("p5") < 0.792 && p("p95") > 0.792, "{d}");
    assert!(p("p5") <= p("p50") && p("p50") <= p("p95"));
    let ranked = d["sensitivity"].as_array().unwrap();
    assert_eq!(ranked.len(), 21, "every input varies");
    let mags: Vec<f64> = ranked
        .iter()
        .map(|x| x["src"].as_f64().unwrap().abs())
        .collect();
    assert!(mags.windows(2).all(|w| w[0] >= w[1]), "{mags:?}");
    let md = fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(md.contains("| published_C | 0.792 |"), "{md}");
}

#[test]
fn bad_input_exits_2_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let unknown = write(tmp.path(), "u.toml", "friction = 0.1\nwind = 3\n");
    let negative = write(tmp.path(), "n.toml", "link_mass = -0.1\n");
    for (args, needle) in [
        (
            vec!["models/designs/nominal.toml", "--samples", "0"],
            "--samples",
        ),
        (
            vec![
                "models/designs/nominal.toml",
                "--perturb",
                unknown.to_str().unwrap(),
            ],
            "wind",
        ),
        (
            vec![
                "models/designs/nominal.toml",
                "--perturb",
                negative.to_str().unwrap(),
            ],
            "link_mass = -0.1",
        ),
        (vec!["no/such.toml"], "no/such.toml"),
        (
            vec!["models/designs/nominal.toml", "models/designs/nominal.toml"],
            "two designs are named nominal",
        ),
    ] {
        refused(&robustness(&out, &args), needle);
        assert!(!out.join("robustness.csv").exists());
    }
}

#[test]
fn robust_optimize_is_thread_independent_and_minimises_its_statistic() {
    let tmp = tempfile::tempdir().unwrap();
    let args = [
        "--robust",
        "3",
        "--robust-stat",
        "p10",
        "--restarts",
        "none",
        "--popsize",
        "8",
        "--max-generations",
        "3",
        "--seed",
        "2",
    ];
    for (t, name) in [("1", "one"), ("2", "two")] {
        let out = fivebar()
            .args(["optimize", "--quiet", "--out"])
            .arg(tmp.path().join(name))
            .args(args)
            .args(["--threads", t])
            .output()
            .unwrap();
        succeeded(&out);
    }
    let one = fs::read_to_string(tmp.path().join("one/samples.csv")).unwrap();
    assert_eq!(
        one,
        fs::read_to_string(tmp.path().join("two/samples.csv")).unwrap()
    );
    let mut r = csv::Reader::from_reader(one.as_bytes());
    let h = r.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|x| x == n).unwrap();
    let mut robust_rows = 0;
    for rec in r.records() {
        let rec = rec.unwrap();
        if &rec[col("feasible")] == "true" && !rec[col("robust_cost_p90")].is_empty() {
            // With --robust-stat p10 the cost is the 90th percentile of the perturbed costs.
            assert_eq!(&rec[col("cost")], &rec[col("robust_cost_p90")]);
            robust_rows += 1;
        }
    }
    assert!(robust_rows > 0);
    let best: Value =
        serde_json::from_str(&fs::read_to_string(tmp.path().join("one/best.json")).unwrap())
            .unwrap();
    assert_eq!(best["robust"]["samples"], 3);
    assert_eq!(best["robust"]["stat"], "p10");
    assert_eq!(best["cost"], best["robust"]["cost"]);
    let config = fs::read_to_string(tmp.path().join("one/config.toml")).unwrap();
    assert!(config.contains("--robust 3 --robust-stat p10"), "{config}");
}
