//! Integration tests of `fivebar cmaes-bench` (the real binary, small inputs).

use assert_cmd::Command;
use predicates::prelude::*;

fn bench() -> Command {
    let mut c = Command::cargo_bin("fivebar").unwrap();
    c.arg("cmaes-bench");
    c
}

#[test]
fn json_summary_has_the_documented_keys_and_values() {
    let out = bench()
        .args([
            "--function",
            "sphere",
            "--dim",
            "5",
            "--runs",
            "3",
            "--json",
        ])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let text = String::from_utf8(out).unwrap();
    assert_eq!(text.lines().count(), 1, "{text}");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let obj = v.as_object().unwrap();
    let mut keys: Vec<&str> = obj.keys().map(|k| k.as_str()).collect();
    keys.sort();
    assert_eq!(
        keys,
        [
            "dim",
            "function",
            "median_best",
            "median_evaluations",
            "runs",
            "successes"
        ]
    );
    assert_eq!(v["function"], "sphere");
    assert_eq!(v["dim"], 5);
    assert_eq!(v["runs"], 3);
    assert_eq!(v["successes"], 3);
    let evals = v["median_evaluations"].as_f64().unwrap();
    // λ = 8 for n = 5. pycma 4.6 from x0 = 3·1, σ0 = 2 to f ≤ 1e-8 (seeds 1–200): median 720
    // evaluations, and the medians of its 66 blocks of three consecutive seeds lie in
    // 640–800; a three-run median outside that range is not pycma-like.
    assert!((640.0..=800.0).contains(&evals), "{evals}");
    assert_eq!(evals % 8.0, 0.0, "whole generations of λ = 8");
    let best = v["median_best"].as_f64().unwrap();
    assert!((0.0..=1e-8).contains(&best), "{best}");
}

#[test]
fn same_arguments_give_the_same_output() {
    let args = ["--function", "rosenbrock", "--dim", "4", "--runs", "4"];
    let a = bench()
        .args(args)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let b = bench()
        .args(args)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    assert_eq!(a, b);
    let text = String::from_utf8(a).unwrap();
    assert!(text.contains("successes: "), "{text}");
    assert!(text.contains("median evaluations to target: "), "{text}");
}

#[test]
fn rastrigin_defaults_to_ipop_and_can_run_without_restarts() {
    let out = bench()
        .args([
            "--function",
            "rastrigin",
            "--dim",
            "2",
            "--runs",
            "3",
            "--json",
        ])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
    assert_eq!(v["successes"], 3, "{v}");
    bench()
        .args(["--function", "rastrigin", "--dim", "2", "--runs", "2"])
        .args(["--restarts", "none", "--max-evals", "500"])
        .assert()
        .success()
        .stdout(predicate::str::contains("restarts None"));
}

fn bad(args: &[&str], needle: &str) {
    let assert = bench().args(args).assert().code(2);
    let err = String::from_utf8(assert.get_output().stderr.clone()).unwrap();
    assert_eq!(err.lines().count(), 1, "one line expected: {err}");
    assert!(err.contains(needle), "{err}");
    assert!(assert.get_output().stdout.is_empty());
}

#[test]
fn bad_arguments_exit_2_with_one_line() {
    bad(&["--function", "sphere", "--dim", "0"], "--dim");
    bad(
        &["--function", "sphere", "--dim", "3", "--sigma0", "-1"],
        "--sigma0",
    );
    bad(
        &["--function", "sphere", "--dim", "3", "--sigma0=0"],
        "--sigma0",
    );
    bad(&["--function", "griewank", "--dim", "3"], "griewank");
    bad(
        &["--function", "sphere", "--dim", "3", "--restarts", "lipop"],
        "--restarts",
    );
    bad(
        &["--function", "sphere", "--dim", "3", "--runs", "0"],
        "--runs",
    );
    bad(&["--function", "rosenbrock", "--dim", "1"], "--dim");
    bad(
        &["--function", "sphere", "--dim", "3", "--damping", "hansen"],
        "--damping",
    );
}

fn median_evaluations(args: &[&str]) -> (f64, u64) {
    let out = bench().args(args).arg("--json").assert().success();
    let v: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    (
        v["median_evaluations"].as_f64().unwrap(),
        v["successes"].as_u64().unwrap(),
    )
}

/// docs/cmaes.md's benchmark rows for sphere-10 and Rastrigin-10 with both damping formulas
/// (seeds 1–10): the figures are exact, so any change to the algorithm shows here.
#[test]
fn readme_benchmark_rows_hold() {
    let sphere = median_evaluations(&["--function", "sphere", "--dim", "10"]);
    assert_eq!(sphere, (1460.0, 10));
    let tutorial = median_evaluations(&["--function", "rastrigin", "--dim", "10"]);
    assert_eq!(tutorial, (57683.0, 10));
    let pycma = median_evaluations(&[
        "--function",
        "rastrigin",
        "--dim",
        "10",
        "--damping",
        "pycma",
    ]);
    assert_eq!(pycma, (95362.0, 10));
}
