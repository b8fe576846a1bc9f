//! End-to-end tests of the simulation commands (`evaluate`, `mjcf`, `batch`) through the real
//! binary.

mod common;

use std::fs;
use std::path::Path;
use std::process::Command;

use assert_cmd::prelude::*;
use common::{fivebar, succeeded, write};
use serde_json::Value;

const NOMINAL: &str = include_str!("../models/designs/nominal.toml");

/// `fivebar evaluate --json` of a design file in the physics `physics`.
fn eval_json_in(path: &Path, physics: &str) -> Value {
    let out = fivebar()
        .args(["evaluate", "--json", "--physics", physics])
        .arg(path)
        .output()
        .unwrap();
    succeeded(&out);
    serde_json::from_slice(&out.stdout).unwrap()
}

/// `fivebar evaluate --json` of a design file in the default (strict) physics.
fn eval_json(path: &Path) -> Value {
    eval_json_in(path, "strict")
}

#[test]
fn evaluate_nominal_reproduces_the_published_jump() {
    let v = eval_json_in(Path::new("models/designs/nominal.toml"), "reference");
    let f = |k: &str| v[k].as_f64().unwrap();
    assert!((f("distance_m") - 0.726028061498637).abs() < 1e-6);
    assert!((f("energy_j") - 26.7026165213818).abs() < 1e-5);
    assert!((f("height_m") - 0.256616936819239).abs() < 1e-6);
    for (k, n) in [
        ("steps", 590),
        ("start_step", 16),
        ("takeoff_step", 304),
        ("landing_step", 589),
        ("done_step", 590),
    ] {
        assert_eq!(v[k].as_u64().unwrap(), n, "{k}");
    }
    assert_eq!(v["feasible"], Value::Bool(true));
    assert_eq!(v["reason"], Value::String(String::new()));
    // The published cost 4.0299 (stage2-jump.md §9.2), and J of the published X and E:
    // 0.55·(−20·0.726028061498637) + 0.45·26.7026165213818 = 4.029868758136803.
    assert!((f("cost") - 4.029869).abs() < 1e-6);
    assert!((f("cost") - 4.029868758136803).abs() < 1e-11);
}

#[test]
fn evaluate_writes_a_trajectory_with_one_row_per_step() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("traj.csv");
    let svg = dir.path().join("traj.svg");
    fivebar()
        // The reference physics, whose steps stage2-jump.md gives (590, the start at 16).
        .args([
            "evaluate",
            "models/designs/nominal.toml",
            "--physics",
            "reference",
        ])
        .arg("--trajectory")
        .arg(&csv)
        .arg("--plot")
        .arg(&svg)
        .assert()
        .success();
    let picture = fs::read_to_string(&svg).unwrap();
    assert!(
        picture.starts_with("<svg") && picture.contains("hip angles"),
        "SVG plot"
    );
    let png = fs::read(dir.path().join("traj.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let text = fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 591, "header + 590 steps");
    assert!(lines[0].starts_with("step,time_s,x_m,z_m,hip_left_rad"));
    // Iteration 16 is the start of the push-off.
    assert!(
        lines[16].starts_with("16,") && lines[16].contains(",ground_contact,1,"),
        "{}",
        lines[16]
    );
}

/// Every bad design gives exit code 2, one line on stderr naming the problem, no panic, and
/// no output file.
#[test]
fn bad_designs_exit_2_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let cases: Vec<(&str, String, &str)> = vec![
        ("malformed", "[legs\nl1 = 0.3".to_string(), "malformed.toml"),
        ("missing", NOMINAL.replace("l2 = 0.302\n", ""), "l2"),
        ("motor", NOMINAL.replacen("\"U10\"", "\"U99\"", 1), "U99"),
        ("nan", NOMINAL.replace("l1 = 0.297", "l1 = nan"), "legs.l1"),
        (
            "negative",
            NOMINAL.replace("l3 = 0.125", "l3 = -0.125"),
            "legs.l3",
        ),
        (
            "high",
            NOMINAL.replace("z0 = 0.3000163232768618", "z0 = 0.7"),
            "out of reach",
        ),
        (
            "low",
            NOMINAL.replace("z0 = 0.3000163232768618", "z0 = 0.001"),
            "out of reach",
        ),
    ];
    for (name, text, needle) in cases {
        let p = write(dir.path(), &format!("{name}.toml"), &text);
        let traj = dir.path().join(format!("{name}.csv"));
        let out = fivebar()
            .args(["evaluate", "--json"])
            .arg(&p)
            .arg("--trajectory")
            .arg(&traj)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert_eq!(err.lines().count(), 1, "{name}: {err}");
        assert!(err.contains(needle), "{name}: {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
        assert!(out.stdout.is_empty(), "{name}");
        assert!(!traj.exists(), "{name}: output file left behind");
    }
    // A missing file, and the same bad design through `mjcf`, which must not create files.
    let out = fivebar()
        .args(["evaluate", "no/such.toml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let outdir = dir.path().join("mjcf-out");
    let out = fivebar()
        .arg("mjcf")
        .arg(dir.path().join("nan.toml"))
        .arg("-o")
        .arg(&outdir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(!outdir.exists());
}

#[test]
fn mjcf_files_load_in_mujoco_and_the_mjb_keeps_the_anchor_fix() {
    let dir = tempfile::tempdir().unwrap();
    fivebar()
        .args(["mjcf", "models/designs/nominal.toml", "-o"])
        .arg(dir.path())
        .assert()
        .success();
    let xml = dir.path().join("nominal.xml");
    let mjb = dir.path().join("nominal.mjb");
    assert!(xml.is_file() && mjb.is_file());
    // Debian's reference loader (exits 0 even on failure: read its output).
    let out = Command::new("mujoco-testxml").arg(&xml).output().unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!text.to_lowercase().contains("error"), "{text}");
    assert!(
        text.contains("Comparison of original and saved model"),
        "{text}"
    );
    // The .mjb is the model exactly as simulated: both anchors at the tip.
    let m = fivebar::mujoco::Model::from_mjb_bytes(&fs::read(&mjb).unwrap()).unwrap();
    assert_eq!(&m.eq_data(0)[..6], &[0.302, 0.0, 0.0, 0.302, 0.0, 0.0]);
    assert_eq!(m.solver_iterations(), 500);
    // mujoco-testspeed loads .mjb files the way mujoco-simulate does.
    let out = Command::new("mujoco-testspeed")
        .arg(&mjb)
        .args(["100", "1"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("Steps per second"), "{text}");
}

/// 100 varied designs: `batch` on 1 and 2 threads gives the same rows, and each row equals what
/// `evaluate --json` gives for that design.
#[test]
fn batch_matches_evaluate_row_for_row_on_1_and_2_threads() {
    let dir = tempfile::tempdir().unwrap();
    let mut files = Vec::new();
    for i in 0..100 {
        let f = i as f64 / 99.0;
        let text = NOMINAL
            .replace("l1 = 0.297", &format!("l1 = {}", 0.2 + 0.12 * f))
            .replace(
                "l3 = 0.125",
                &format!("l3 = {}", 0.06 + 0.08 * ((i * 37) % 100) as f64 / 99.0),
            )
            .replace(
                "K = 197.4",
                &format!("K = {}", 100.0 + 9.0 * ((i * 53) % 100) as f64),
            )
            .replace(
                "alpha0 = 1.5033841106897363",
                &format!("alpha0 = {}", -1.5 + 3.0 * ((i * 71) % 100) as f64 / 99.0),
            );
        files.push(write(dir.path(), &format!("d{i:03}.toml"), &text));
    }
    let run = |threads: &str| {
        let out = fivebar()
            .args(["batch", "--quiet", "--threads", threads])
            .args(&files)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    let one = run("1");
    let two = run("2");
    assert_eq!(one, two);
    let rows: Vec<Vec<String>> = one
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    assert_eq!(rows.len(), 100);
    let mut feasible = 0;
    for (i, (row, file)) in rows.iter().zip(&files).enumerate() {
        let v = eval_json(file);
        assert_eq!(row[0], i.to_string());
        // Bit-exact: both sides print shortest round-trip decimals of the same f64.
        let same = |col: usize, k: &str| {
            let a: f64 = row[col].parse().unwrap();
            assert_eq!(a.to_bits(), v[k].as_f64().unwrap().to_bits(), "row {i} {k}");
        };
        same(3, "distance_m");
        same(4, "energy_j");
        same(5, "height_m");
        same(11, "cost");
        assert_eq!(row[6], v["steps"].to_string(), "row {i}");
        assert_eq!(row[12], v["feasible"].to_string(), "row {i}");
        // The cost itself, from the spec (§7) rather than from the program: J of the row's
        // X and E when feasible, 1e6 otherwise.
        let num = |col: usize| row[col].parse::<f64>().unwrap();
        if row[12] == "true" {
            let want = common::spec_cost(0.55, num(3), num(4));
            assert!(
                (num(11) - want).abs() <= 1e-12,
                "row {i}: {} vs {want}",
                row[11]
            );
        } else {
            assert_eq!(num(11), common::SPEC_INFEASIBLE_COST, "row {i}");
            assert!(!row[13].is_empty(), "row {i}: no reason");
        }
        feasible += usize::from(v["feasible"] == Value::Bool(true));
    }
    // The sample is varied enough to contain both outcomes.
    assert!(feasible > 10 && feasible < 100, "{feasible} feasible");
}

#[test]
fn batch_records_failures_and_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let good = write(dir.path(), "good.toml", NOMINAL);
    let bad = write(
        dir.path(),
        "bad.toml",
        &NOMINAL.replace("l1 = 0.297", "l1 = -1"),
    );
    let out_csv = dir.path().join("out.csv");
    fivebar()
        .args(["batch", "--quiet"])
        .arg(&good)
        .arg(&bad)
        .arg("--out")
        .arg(&out_csv)
        .assert()
        .success();
    let text = fs::read_to_string(&out_csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 3);
    assert!(lines[1].contains(",true,"), "{}", lines[1]);
    assert!(
        lines[2].contains(",false,") && lines[2].contains("legs.l1"),
        "{}",
        lines[2]
    );
}

/// A reader that goes away (`fivebar evaluate --json | head -c 1`) ends the program as it ends
/// any Unix tool, by SIGPIPE, never with a panic's message.
#[test]
fn a_closed_pipe_ends_the_program_quietly() {
    use std::os::unix::process::ExitStatusExt;
    use std::process::Stdio;
    let mut child = Command::cargo_bin("fivebar")
        .unwrap()
        .args(["evaluate", "--json", "models/designs/nominal.toml"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The read end closes before the program writes.
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(
        out.status.signal(),
        Some(libc::SIGPIPE),
        "{:?} {stderr}",
        out.status
    );
}
