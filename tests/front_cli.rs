//! `fivebar front`: the front it reports is physical, mutually non-dominated and reproducible
//! design by design; the run is the same on any thread count and after a kill and `--resume`;
//! bad input is refused; `report` compares fronts by hypervolume.

mod common;

use std::collections::HashMap;
use std::fs;
use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

use common::*;

type Row = HashMap<String, String>;

fn front(dir: &Path, args: &[&str]) {
    let out = fivebar()
        .args(["front", "--quiet", "--out"])
        .arg(dir)
        .args(args)
        .output()
        .unwrap();
    succeeded(&out);
}

fn rows(path: &Path) -> Vec<Row> {
    csv_rows(&fs::read_to_string(path).unwrap())
}

/// The exact 2-D hypervolume of (|X|, E) points against (0 m, 60 J), written here from the
/// definition: the area of the union of the rectangles [0, |X|] × [E, 60].
fn hypervolume(points: &[(f64, f64)]) -> f64 {
    hypervolume_against(points, 60.0)
}

/// The same against (0 m, `e_ref` J).
fn hypervolume_against(points: &[(f64, f64)], e_ref: f64) -> f64 {
    let mut p: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|&(d, e)| d > 0.0 && e < e_ref)
        .collect();
    // By decreasing distance: each point adds the strip between its energy and the lowest
    // energy seen so far, as wide as its distance.
    p.sort_by(|a, b| b.0.total_cmp(&a.0));
    let (mut area, mut level) = (0.0, e_ref);
    for (d, e) in p {
        if e < level {
            area += d * (level - e);
            level = e;
        }
    }
    area
}

fn points(rows: &[Row]) -> Vec<(f64, f64)> {
    rows.iter()
        .map(|r| (num(r, "distance_m").abs(), num(r, "energy_j")))
        .collect()
}

/// Every row of front.csv is a physical jump by the audit's published tolerances
/// (docs/audit.md), its quarter-step re-simulation included, and no row dominates another.
fn assert_physical_front(front: &[Row]) {
    assert!(!front.is_empty());
    let mut last = 0.0;
    for (i, r) in front.iter().enumerate() {
        let what = format!("front row {}", i + 1);
        assert_eq!(num(r, "k"), (i + 1) as f64, "{what}");
        assert_eq!(r["feasible"], "true", "{what}");
        let d0 = num(r, "distance_m");
        let e0 = num(r, "energy_j");
        assert!(d0.abs() >= last, "{what}: not by increasing |X|");
        last = d0.abs();
        if !r["com_accel_z_mps2"].is_empty() {
            assert!(
                (num(r, "com_accel_z_mps2") + 9.81).abs() <= 0.3,
                "{what}: COM z''"
            );
        }
        if !r["com_accel_x_mps2"].is_empty() {
            assert!(num(r, "com_accel_x_mps2").abs() <= 0.3, "{what}: COM x''");
        }
        assert!(num(r, "loop_gap_max_m") <= 0.05, "{what}");
        // The re-simulation at a quarter of the time step was done and agrees.
        let dd = num(r, "timestep_distance_m") - d0;
        let de = num(r, "timestep_energy_j") - e0;
        assert!(
            dd.abs() <= 0.02f64.max(0.05 * d0.abs()) + 1e-12,
            "{what}: Δd {dd}"
        );
        assert!(de.abs() <= 0.5f64.max(0.05 * e0) + 1e-12, "{what}: ΔE {de}");
    }
    let p = points(front);
    for (i, a) in p.iter().enumerate() {
        for (j, b) in p.iter().enumerate() {
            assert!(
                i == j || !(b.0 >= a.0 && b.1 <= a.1 && (b.0 > a.0 || b.1 < a.1)),
                "front row {} is dominated by row {}",
                i + 1,
                j + 1
            );
        }
    }
}

#[test]
fn a_short_front_is_physical_reproducible_and_thread_independent() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    // Seed 4: one archive design of these 300 evaluations fails the quarter-step re-simulation.
    let args = ["--max-evals", "300", "--seed", "4"];
    front(&a, &[&args[..], &["--threads", "1"]].concat());
    front(&b, &[&args[..], &["--threads", "2"]].concat());
    for f in ["front.csv", "samples.csv", "summary.md"] {
        let fa = fs::read_to_string(a.join(f)).unwrap();
        let fb = fs::read_to_string(b.join(f)).unwrap();
        // summary.md names the wall time; compare the rest.
        let strip = |t: &str| {
            t.lines()
                .filter(|l| !l.contains("wall time"))
                .collect::<Vec<_>>()
                .join("\n")
        };
        assert_eq!(strip(&fa), strip(&fb), "{f} depends on the thread count");
    }
    assert_eq!(generations_without_time(&a), generations_without_time(&b));

    // 300 evaluations: 15 generations of 20, every one logged.
    let samples = rows(&a.join("samples.csv"));
    assert_eq!(samples.len(), 300);
    let gens = rows(&a.join("generations.csv"));
    assert_eq!(gens.len(), 15);
    assert_eq!(num(gens.last().unwrap(), "evaluations"), 300.0);

    let fr = rows(&a.join("front.csv"));
    assert_physical_front(&fr);
    // Every front point is a sample, and no feasible sample dominates a front point (the
    // re-simulation check may only remove points).
    let feasible: Vec<(f64, f64)> = points(
        &samples
            .iter()
            .filter(|r| r["feasible"] == "true")
            .cloned()
            .collect::<Vec<_>>(),
    );
    for (d, e) in points(&fr) {
        assert!(feasible.contains(&(d, e)));
        assert!(!feasible
            .iter()
            .any(|&(d2, e2)| d2 >= d && e2 <= e && (d2 > d || e2 < e)));
    }
    // The archive designs whose quarter-step re-simulation disagrees are in dropped.csv, with
    // their reason, and not in the front (this run has one, with the motors as with the ideal
    // torque source).
    let dropped = rows(&a.join("dropped.csv"));
    assert_eq!(dropped.len(), 1);
    for r in &dropped {
        assert!(
            r["timestep_reason"].contains("quarter of the time step"),
            "{r:?}"
        );
        let d0 = num(r, "distance_m");
        let e0 = num(r, "energy_j");
        let dd = num(r, "timestep_distance_m") - d0;
        let de = num(r, "timestep_energy_j") - e0;
        assert!(
            dd.abs() > 0.02f64.max(0.05 * d0.abs()) || de.abs() > 0.5f64.max(0.05 * e0),
            "{r:?}"
        );
        assert!(!points(&fr).contains(&(d0.abs(), e0)));
    }
    // The hypervolume of summary.md is that of front.csv; the archive's (generations.csv) is
    // at least as large.
    let hv = hypervolume(&points(&fr));
    let summary = fs::read_to_string(a.join("summary.md")).unwrap();
    assert!(
        summary.contains(&format!("hypervolume **{hv:.2} m·J**")),
        "{hv}: {summary}"
    );
    assert!(num(gens.last().unwrap(), "hypervolume") >= hv - 1e-9);

    // designs/<k>.toml reproduces row k (distance, energy, cost) through `fivebar batch`.
    let designs: Vec<String> = (1..=fr.len())
        .map(|k| a.join(format!("designs/{k}.toml")).display().to_string())
        .collect();
    let out_csv = tmp.path().join("batch.csv");
    let out = fivebar()
        .args(["batch", "--quiet", "--lambda-distance", "0.55", "--out"])
        .arg(&out_csv)
        .args(&designs)
        .output()
        .unwrap();
    succeeded(&out);
    let again = rows(&out_csv);
    assert_eq!(again.len(), fr.len());
    for (r, g) in fr.iter().zip(&again) {
        for col in ["distance_m", "energy_j", "cost", "feasible"] {
            assert_eq!(r[col], g[col], "{col} of {}", g["source"]);
        }
    }
    // The plots are there.
    for f in [
        "front.svg",
        "front.png",
        "hypervolume.svg",
        "hypervolume.png",
    ] {
        assert!(fs::metadata(a.join(f)).unwrap().len() > 1000, "{f}");
    }
    // The published nominal design passes the audit and is compared with the front (in strict
    // physics: 0.654 m, short of the published 0.726 m for its rotors' inertia and its feet
    // standing on the floor; 74.09 J electrical, tests/motors.rs' working).
    assert!(
        summary.contains("| nominal | 0.654 | 25.44 | 74.09 | passes |"),
        "{summary}"
    );
}

#[test]
fn a_killed_front_resumes_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole");
    let killed = tmp.path().join("killed");
    let args = ["--max-evals", "400", "--seed", "8", "--threads", "2"];
    front(&whole, &args);
    let mut child = fivebar()
        .args(["front", "--quiet", "--out"])
        .arg(&killed)
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let log = killed.join(".generations.partial.csv");
    let t0 = Instant::now();
    while fs::read_to_string(&log)
        .map(|t| t.lines().count())
        .unwrap_or(0)
        <= 6
        && t0.elapsed() < Duration::from_secs(60)
    {
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        !killed.join("front.csv").exists(),
        "the run ended before it was killed"
    );
    let out = fivebar()
        .args(["front", "--quiet", "--resume"])
        .arg(&killed)
        .output()
        .unwrap();
    succeeded(&out);
    for f in ["samples.csv", "front.csv", "designs/1.toml"] {
        assert_eq!(
            fs::read_to_string(killed.join(f)).unwrap(),
            fs::read_to_string(whole.join(f)).unwrap(),
            "{f} differs from the uninterrupted run's"
        );
    }
    assert_eq!(
        generations_without_time(&killed),
        generations_without_time(&whole)
    );
    // A finished run is final.
    let out = fivebar()
        .args(["front", "--quiet", "--resume"])
        .arg(&killed)
        .output()
        .unwrap();
    refused(&out, "finished");
}

#[test]
fn bad_front_input_is_refused_in_one_line() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    front(
        &run,
        &[
            "--max-evals",
            "40",
            "--algorithm",
            "nsga2",
            "--popsize",
            "20",
        ],
    );
    let cfg = fs::read_to_string(run.join("config.toml")).unwrap();
    assert!(cfg.contains("algorithm = \"nsga2\""), "{cfg}");
    let opt = tmp.path().join("opt");
    optimize(
        &opt,
        &[
            "--restarts",
            "none",
            "--popsize",
            "8",
            "--max-generations",
            "1",
            "--case",
            "nominal",
        ],
    );
    let d = |p: &Path| p.display().to_string();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["--popsize".into(), "1".into()], "--popsize 1"),
        (
            vec![
                "--algorithm".into(),
                "nsga2".into(),
                "--popsize".into(),
                "21".into(),
            ],
            "even",
        ),
        (vec!["--sigma0".into(), "0".into()], "--sigma0"),
        (vec!["--max-evals".into(), "5".into()], "--max-evals 5"),
        (vec!["--out".into(), d(&run)], "already holds a run"),
        (vec!["--resume".into(), d(&opt)], "not a front run"),
        (
            vec!["--resume".into(), d(&run), "--seed".into(), "2".into()],
            "cannot be combined with --resume",
        ),
        (vec!["--resume".into(), d(&run)], "finished"),
        (vec!["--case".into(), "D".into()], "D"),
    ];
    for (args, needle) in cases {
        let out = fivebar().arg("front").args(&args).output().unwrap();
        refused(&out, needle);
    }
}

#[test]
fn report_compares_fronts_and_optimisation_archives_by_hypervolume() {
    let tmp = tempfile::tempdir().unwrap();
    let f = tmp.path().join("front");
    front(&f, &["--max-evals", "200"]);
    let o1 = tmp.path().join("o1");
    let o2 = tmp.path().join("o2");
    for (o, seed) in [(&o1, "1"), (&o2, "2")] {
        optimize(
            o,
            &[
                "--restarts",
                "none",
                "--popsize",
                "8",
                "--max-generations",
                "10",
                "--seed",
                seed,
            ],
        );
    }
    let md = tmp.path().join("cmp.md");
    let out = fivebar()
        .arg("report")
        .arg(&f)
        .arg(&o1)
        .arg(&o2)
        .arg("--out")
        .arg(&md)
        .output()
        .unwrap();
    succeeded(&out);
    let text = fs::read_to_string(&md).unwrap();
    let feasible = |dir: &Path, file: &str| -> Vec<(f64, f64)> {
        points(
            &rows(&dir.join(file))
                .into_iter()
                .filter(|r| r["feasible"] == "true")
                .collect::<Vec<_>>(),
        )
    };
    let hv_front = hypervolume(&feasible(&f, "front.csv"));
    let (p1, p2) = (feasible(&o1, "samples.csv"), feasible(&o2, "samples.csv"));
    let union: Vec<(f64, f64)> = p1.iter().chain(&p2).copied().collect();
    for hv in [
        hv_front,
        hypervolume(&p1),
        hypervolume(&p2),
        hypervolume(&union),
    ] {
        assert!(text.contains(&format!(" {hv:.2} |")), "{hv:.2} in {text}");
    }
    assert!(text.contains("union of the 2 optimisation runs"), "{text}");
    // The optimisation runs also get the paper's table.
    assert!(text.contains("| case | l1 (m) |"), "{text}");
    assert!(tmp.path().join("cmp-fronts.svg").is_file());
    assert!(tmp.path().join("cmp-fronts.png").is_file());
}

/// `--robust N`: the front is searched by the P10 of |X| and the P50 of the energy over N
/// perturbed models; front.csv records them, and no row dominates another in them.
#[test]
fn a_robust_front_is_non_dominated_in_its_robust_figures() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("robust");
    front(
        &dir,
        &["--robust", "4", "--max-evals", "100", "--seed", "2"],
    );
    let fr = rows(&dir.join("front.csv"));
    assert!(!fr.is_empty());
    let pts: Vec<(f64, f64)> = fr
        .iter()
        .map(|r| {
            (
                num(r, "robust_distance_p10_m"),
                num(r, "robust_energy_p50_j"),
            )
        })
        .collect();
    let mut last = f64::NEG_INFINITY;
    for (i, a) in pts.iter().enumerate() {
        assert_eq!(fr[i]["feasible"], "true");
        assert!(a.0 >= last, "row {}: not by increasing P10 |X|", i + 1);
        last = a.0;
        for (j, b) in pts.iter().enumerate() {
            assert!(
                i == j || !(b.0 >= a.0 && b.1 <= a.1 && (b.0 > a.0 || b.1 < a.1)),
                "row {} is dominated by row {}",
                i + 1,
                j + 1
            );
        }
    }
    let summary = fs::read_to_string(dir.join("summary.md")).unwrap();
    assert!(
        summary.contains(&format!("hypervolume **{:.2} m·J**", hypervolume(&pts))),
        "{summary}"
    );
    assert!(
        summary.contains("**Robust front** (`robust_samples = 4`)"),
        "{summary}"
    );
    let out = fivebar()
        .args(["front", "--robust", "4", "--physics", "reference"])
        .output()
        .unwrap();
    refused(&out, "strict physics");
}

/// Ctrl-C (SIGINT) stops a front run after the current generation: it exits 130 with every
/// output written for the front so far ("Interrupted" in summary.md), and `--resume` ends as
/// the uninterrupted run.
#[test]
fn an_interrupted_front_writes_its_outputs_and_resumes() {
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole");
    let stopped = tmp.path().join("stopped");
    let args = ["--max-evals", "1200", "--seed", "4", "--threads", "2"];
    front(&whole, &args);
    let mut child = fivebar()
        .args(["front", "--quiet", "--out"])
        .arg(&stopped)
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let log = stopped.join(".generations.partial.csv");
    let t0 = Instant::now();
    while fs::read_to_string(&log)
        .map(|t| t.lines().count())
        .unwrap_or(0)
        <= 3
        && t0.elapsed() < Duration::from_secs(60)
    {
        std::thread::sleep(Duration::from_millis(2));
    }
    let status = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    assert_eq!(child.wait().unwrap().code(), Some(130));
    for f in [
        "front.csv",
        "samples.csv",
        "generations.csv",
        "front.svg",
        "designs/1.toml",
    ] {
        assert!(stopped.join(f).is_file(), "{f} missing after Ctrl-C");
    }
    let summary = fs::read_to_string(stopped.join("summary.md")).unwrap();
    assert!(summary.contains("Interrupted after"), "{summary}");
    assert!(
        rows(&stopped.join("samples.csv")).len() < 1200,
        "stopped early"
    );
    let out = fivebar()
        .args(["front", "--quiet", "--resume"])
        .arg(&stopped)
        .output()
        .unwrap();
    succeeded(&out);
    for f in ["samples.csv", "front.csv", "dropped.csv"] {
        assert_eq!(
            fs::read_to_string(stopped.join(f)).unwrap(),
            fs::read_to_string(whole.join(f)).unwrap(),
            "{f} differs from the uninterrupted run's"
        );
    }
    assert_eq!(
        generations_without_time(&stopped),
        generations_without_time(&whole)
    );
}

/// `--energy electrical`: the front is searched and reported in (|X|, electrical energy), with
/// its cap and hypervolume reference at 150 J (docs/motors.md); the cost column counts the
/// electrical energy; the published designs are compared in it; and `report` refuses to draw
/// an electrical front together with a mechanical one.
#[test]
fn an_electrical_front_is_non_dominated_in_the_electrical_energy() {
    let tmp = tempfile::tempdir().unwrap();
    let el = tmp.path().join("el");
    front(
        &el,
        &[
            "--energy",
            "electrical",
            "--max-evals",
            "200",
            "--seed",
            "3",
        ],
    );
    let config = fs::read_to_string(el.join("config.toml")).unwrap();
    assert!(config.contains("energy = \"electrical\""), "{config}");
    assert!(config.contains("max_energy_j = 150"), "{config}");
    let fr = rows(&el.join("front.csv"));
    assert!(!fr.is_empty());
    let pts: Vec<(f64, f64)> = fr
        .iter()
        .map(|r| (num(r, "distance_m").abs(), num(r, "electrical_energy_j")))
        .collect();
    for (i, (r, a)) in fr.iter().zip(&pts).enumerate() {
        assert_eq!(r["feasible"], "true");
        assert!(a.1 < 150.0, "row {}: {}", i + 1, a.1);
        // The cost of the spec with E the electrical energy.
        let want = spec_cost(0.55, a.0, a.1);
        assert!(
            (num(r, "cost") - want).abs() <= 1e-9 * want.abs().max(1.0),
            "row {}",
            i + 1
        );
        for (j, b) in pts.iter().enumerate() {
            assert!(
                i == j || !(b.0 >= a.0 && b.1 <= a.1 && (b.0 > a.0 || b.1 < a.1)),
                "front row {} is dominated by row {} in the electrical energy",
                i + 1,
                j + 1
            );
        }
    }
    let summary = fs::read_to_string(el.join("summary.md")).unwrap();
    let hv = hypervolume_against(&pts, 150.0);
    assert!(
        summary.contains(&format!(
            "hypervolume **{hv:.2} m·J** against (|X|, E) = (0 m, 150 J)"
        )),
        "{hv}: {summary}"
    );
    // The published nominal design (0.654 m, 74.09 J electrical in strict physics by
    // tests/motors.rs' working) is compared in the electrical energy: the front design named
    // does as well in both.
    let line = summary
        .lines()
        .find(|l| l.starts_with("| nominal |"))
        .unwrap_or_else(|| panic!("{summary}"));
    // (This run's front holds such a design, so the comparison is always made.)
    let rest = line
        .split("matched or dominated by k = ")
        .nth(1)
        .unwrap_or_else(|| panic!("{line}"));
    let k: usize = rest.split(' ').next().unwrap().parse().unwrap();
    let (d, e) = pts[k - 1];
    assert!(d >= 0.6540 && e <= 74.09, "{line}: row {k} is {d} m, {e} J");
    assert!(rest.contains("J electrical)"), "{line}");
    // An electrical and a mechanical front are not drawn together.
    let mech = tmp.path().join("mech");
    front(&mech, &["--max-evals", "100", "--seed", "3"]);
    let out = fivebar()
        .arg("report")
        .arg(&el)
        .arg(&mech)
        .arg("--out")
        .arg(tmp.path().join("mixed.md"))
        .output()
        .unwrap();
    refused(&out, "energ");
    assert!(!tmp.path().join("mixed.md").exists());
}
