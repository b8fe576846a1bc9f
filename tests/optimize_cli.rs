//! End-to-end tests of `fivebar optimize` and `fivebar report` on short runs.

mod common;

use std::fs;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{assert_same_run, fivebar, refused, spawn_until_generation, succeeded};
use serde_json::Value;

fn optimize(dir: &Path, extra: &[&str]) -> std::process::Output {
    let out = fivebar()
        .args(["optimize", "--quiet", "--out"])
        .arg(dir)
        .args(extra)
        .output()
        .unwrap();
    succeeded(&out);
    out
}

/// `fivebar optimize --resume dir`, which must succeed.
fn resume(dir: &Path) {
    let out = fivebar()
        .args(["optimize", "--quiet", "--resume"])
        .arg(dir)
        .output()
        .unwrap();
    succeeded(&out);
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn short_run_writes_every_output_and_is_thread_independent() {
    let tmp = tempfile::tempdir().unwrap();
    let a = tmp.path().join("a");
    let b = tmp.path().join("b");
    let args = [
        "--restarts",
        "none",
        "--popsize",
        "8",
        "--max-generations",
        "4",
        "--seed",
        "3",
    ];
    optimize(&a, &[&args[..], &["--threads", "1"]].concat());
    optimize(&b, &[&args[..], &["--threads", "2"]].concat());
    for f in [
        "config.toml",
        "checkpoint.json",
        "samples.csv",
        "generations.csv",
        "best.toml",
        "best.json",
        "best.xml",
        "best.mjb",
        "best_trajectory.csv",
        "convergence.svg",
        "convergence.png",
        "trajectory.svg",
        "trajectory.png",
        "summary.md",
    ] {
        assert!(a.join(f).is_file(), "{f} missing");
    }
    let sa = fs::read_to_string(a.join("samples.csv")).unwrap();
    assert_eq!(sa, fs::read_to_string(b.join("samples.csv")).unwrap());
    assert_eq!(sa.lines().count(), 1 + 4 * 8, "header + 4 generations of 8");
    assert_eq!(
        fs::read_to_string(a.join("best.json")).unwrap(),
        fs::read_to_string(b.join("best.json")).unwrap()
    );
    // No partial logs are left once a run is complete.
    assert!(!a.join(".samples.partial.csv").exists());
    // config.toml names the command that runs the same configuration again.
    let config = fs::read_to_string(a.join("config.toml")).unwrap();
    let line = config
        .lines()
        .nth(1)
        .unwrap()
        .trim_start_matches('#')
        .trim();
    let words: Vec<&str> = line.split_whitespace().collect();
    assert_eq!(&words[..2], &["fivebar", "optimize"], "{line}");
    let again = tmp.path().join("again");
    optimize(&again, &words[2..]);
    assert_eq!(sa, fs::read_to_string(again.join("samples.csv")).unwrap());
    let summary = fs::read_to_string(a.join("summary.md")).unwrap();
    assert!(summary.contains("Table I layout") && summary.contains("Table II layout"));
    // The summary's figures line is best.json's (tests/run_outputs.rs checks every cell).
    let best = json(&a.join("best.json"));
    let f = |k: &str| best[k].as_f64().unwrap();
    assert!(
        summary.contains(&format!(
            "Signed distance {:+.6} m, energy {:.6} J, apex height {:.4} m, cost {:.6}; {} steps",
            f("distance_m"),
            f("energy_j"),
            f("height_m"),
            f("cost"),
            best["steps"]
        )),
        "{summary}"
    );

    // best_trajectory.csv: one row per step of the best jump, and exactly what `evaluate
    // --trajectory` writes for best.toml.
    let traj = fs::read_to_string(a.join("best_trajectory.csv")).unwrap();
    let steps = best["steps"].as_u64().unwrap() as usize;
    assert!(steps > 100, "{steps}");
    assert_eq!(traj.lines().count(), 1 + steps, "header + one row per step");
    assert!(traj
        .lines()
        .nth(steps)
        .unwrap()
        .starts_with(&format!("{steps},")));
    let again = tmp.path().join("again.csv");
    let out = fivebar()
        .arg("evaluate")
        .arg(a.join("best.toml"))
        .arg("--trajectory")
        .arg(&again)
        .output()
        .unwrap();
    succeeded(&out);
    assert_eq!(traj, fs::read_to_string(&again).unwrap());

    // The plots: titles, panel titles, axis labels and series names in the SVG, one data
    // polyline per curve with a point per generation, and PNGs that decode to the figure size.
    let evals: Vec<String> = fs::read_to_string(a.join("generations.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap().to_string())
        .collect();
    assert_eq!(evals, ["8", "16", "24", "32"]);
    // The cost panel is drawn above the final best-so-far cost (the last row's).
    let final_best: f64 = fs::read_to_string(a.join("generations.csv"))
        .unwrap()
        .lines()
        .last()
        .unwrap()
        .split(',')
        .nth(7)
        .unwrap()
        .parse()
        .unwrap();
    let cost_title =
        format!("cost above the final best {final_best:.4} (infeasible candidates left out)");
    let convergence = fs::read_to_string(a.join("convergence.svg")).unwrap();
    svg_has_texts(
        &convergence,
        &[
            "convergence, case C, seed 3",
            &cost_title,
            "evaluations",
            "cost − final best",
            "generation median",
            "generation best",
            "best so far",
            "the best design so far",
            "|X| (m)",
            "E (J)",
        ],
    );
    assert!(
        polyline_lengths(&convergence).filter(|&n| n == 4).count() >= 3,
        "best so far, |X| and E: one point per generation"
    );
    let trajectory = fs::read_to_string(a.join("trajectory.svg")).unwrap();
    svg_has_texts(
        &trajectory,
        &[
            "best jump, case C",
            "base position",
            "hip angles",
            "knee angles",
            "applied hip torques",
            "energy so far",
            "time (s)",
            "position (m)",
            "angle (rad)",
            "torque (N·m)",
            "energy (J)",
            "hip left",
            "hip right",
            "knee left",
            "knee right",
            "on ground",
        ],
    );
    // Every trajectory curve has a point per step (the plot may thin them, never below 100).
    assert!(
        polyline_lengths(&trajectory).filter(|&n| n > 100).count() >= 11,
        "eleven curves of the trajectory"
    );
    // The convergence figure has three rows of panels, the trajectory four (its last the two
    // hips' torque–speed planes), 320 px each and the title band.
    for (png, height) in [("convergence.png", 1000), ("trajectory.png", 1320)] {
        png_is_a_picture(&a.join(png), height);
    }
}

/// The SVG has a `<text>` element with each of `texts`.
fn svg_has_texts(svg: &str, texts: &[&str]) {
    assert!(svg.starts_with("<svg"), "not an SVG");
    for t in texts {
        // The SVG escapes & < > only; the labels here have none of them.
        assert!(
            svg.contains(&format!(">\n{t}\n</text>")),
            "no text {t:?} in the SVG"
        );
    }
}

/// The number of points of each `<polyline>` of an SVG.
fn polyline_lengths(svg: &str) -> impl Iterator<Item = usize> + '_ {
    svg.split("<polyline").skip(1).map(|p| {
        let points = p
            .split("points=\"")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap();
        points.split_whitespace().count()
    })
}

/// The PNG decodes, has the figure size (1000 × `height`) and is not blank: mostly white
/// background, some black text and axes, and coloured curves.
fn png_is_a_picture(path: &Path, height: u32) {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8();
    assert_eq!(img.dimensions(), (1000, height), "{}", path.display());
    let (mut white, mut dark, mut coloured) = (0usize, 0usize, 0usize);
    for p in img.pixels() {
        let [r, g, b] = p.0;
        let (hi, lo) = (r.max(g).max(b), r.min(g).min(b));
        if lo > 240 {
            white += 1;
        } else if hi < 60 {
            dark += 1;
        } else if hi - lo > 80 {
            coloured += 1;
        }
    }
    let n = 1_000_000;
    assert!(white > n / 2, "{}: {white} white pixels", path.display());
    assert!(dark > 1000, "{}: {dark} dark pixels", path.display());
    assert!(
        coloured > 1000,
        "{}: {coloured} coloured pixels",
        path.display()
    );
}

#[test]
fn best_toml_reproduces_the_recorded_jump_exactly() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    optimize(
        &dir,
        &[
            "--restarts",
            "none",
            "--popsize",
            "8",
            "--max-generations",
            "3",
            "--case",
            "B",
        ],
    );
    let best = json(&dir.join("best.json"));
    let out = fivebar()
        .args(["evaluate", "--json"])
        .arg(dir.join("best.toml"))
        .output()
        .unwrap();
    succeeded(&out);
    let again: Value = serde_json::from_slice(&out.stdout).unwrap();
    for k in ["distance_m", "energy_j", "height_m", "cost"] {
        assert_eq!(
            again[k].as_f64().unwrap().to_bits(),
            best[k].as_f64().unwrap().to_bits(),
            "{k}"
        );
    }
    assert_eq!(again["steps"], best["steps"]);
    // Case B keeps the nominal legs.
    assert_eq!(best["design"]["legs"]["l1"].as_f64(), Some(0.297));
}

/// SIGKILL a run part-way, resume it: the final best.json equals an uninterrupted run's.
#[test]
fn killed_and_resumed_run_ends_like_an_uninterrupted_one() {
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole");
    let killed = tmp.path().join("killed");
    let args = [
        "--restarts",
        "none",
        "--popsize",
        "8",
        "--max-generations",
        "40",
        "--seed",
        "11",
        "--threads",
        "2",
    ];
    optimize(&whole, &args);

    let mut child = spawn_until_generation(&killed, &args, 6);
    child.kill().unwrap();
    child.wait().unwrap();
    let cp = json(&killed.join("checkpoint.json"));
    assert_eq!(
        cp["complete"],
        Value::Bool(false),
        "the run was killed before it finished"
    );
    resume(&killed);
    assert_same_run(&killed, &whole);
    // A finished run cannot be resumed, and the attempt changes nothing.
    let before = fs::read(killed.join("best.json")).unwrap();
    let out = fivebar()
        .args(["optimize", "--resume"])
        .arg(&killed)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("finished"));
    assert_eq!(fs::read(killed.join("best.json")).unwrap(), before);
}

/// Ctrl-C (SIGINT) stops after the current generation, still writes every output, and the
/// run can be resumed to the same end as an uninterrupted one.
#[test]
fn interrupted_run_writes_outputs_and_resumes() {
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole");
    let stopped = tmp.path().join("stopped");
    // 200 generations leave the Ctrl-C several seconds to arrive before the run would end.
    let args = [
        "--restarts",
        "none",
        "--popsize",
        "8",
        "--max-generations",
        "200",
        "--seed",
        "12",
        "--threads",
        "2",
    ];
    optimize(&whole, &args);
    let mut child = spawn_until_generation(&stopped, &args, 3);
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    assert_eq!(
        child.wait().unwrap().code(),
        Some(130),
        "an interrupted run exits 130"
    );
    for f in [
        "samples.csv",
        "generations.csv",
        "best.json",
        "best.toml",
        "summary.md",
        "convergence.svg",
    ] {
        assert!(stopped.join(f).is_file(), "{f} missing after Ctrl-C");
    }
    let cp = json(&stopped.join("checkpoint.json"));
    assert_eq!(cp["complete"], Value::Bool(false));
    let partial_rows = fs::read_to_string(stopped.join("samples.csv"))
        .unwrap()
        .lines()
        .count();
    assert!(
        partial_rows < 1 + 200 * 8,
        "stopped early ({partial_rows} rows)"
    );
    resume(&stopped);
    assert_same_run(&stopped, &whole);
}

#[test]
fn bad_input_exits_2_with_one_line() {
    let tmp = tempfile::tempdir().unwrap();
    let not_a_run = tmp.path().join("empty");
    fs::create_dir(&not_a_run).unwrap();
    let file = tmp.path().join("file");
    fs::write(&file, "x").unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["--case".into(), "D".into()], "--case"),
        (vec!["--lambda-distance".into(), "1.5".into()], "lambda"),
        (vec!["--lambda-distance".into(), "-0.1".into()], "lambda"),
        (
            vec!["--resume".into(), not_a_run.display().to_string()],
            "not a run directory",
        ),
        (
            vec!["--out".into(), file.join("sub").display().to_string()],
            "--out",
        ),
        (
            vec!["--out".into(), "/proc/fivebar-cannot-write".into()],
            "--out",
        ),
        (vec!["--threads".into(), "0".into()], "--threads"),
    ];
    for (args, needle) in cases {
        refused(
            &fivebar().arg("optimize").args(&args).output().unwrap(),
            needle,
        );
    }
    assert_eq!(
        fs::read_dir(&not_a_run).unwrap().count(),
        0,
        "nothing written"
    );
}

#[test]
fn report_compares_runs_against_nominal() {
    let tmp = tempfile::tempdir().unwrap();
    let nominal = tmp.path().join("nominal");
    let c = tmp.path().join("c");
    optimize(
        &nominal,
        &[
            "--case",
            "nominal",
            "--restarts",
            "none",
            "--popsize",
            "8",
            "--max-generations",
            "3",
        ],
    );
    optimize(
        &c,
        &[
            "--case",
            "C",
            "--restarts",
            "none",
            "--popsize",
            "8",
            "--max-generations",
            "3",
        ],
    );
    let out_md = tmp.path().join("report.md");
    let out = fivebar()
        .arg("report")
        .arg(&nominal)
        .arg(&c)
        .arg("--out")
        .arg(&out_md)
        .output()
        .unwrap();
    succeeded(&out);
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text, fs::read_to_string(&out_md).unwrap());
    let rows: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("| nominal") || l.starts_with("| C"))
        .collect();
    assert_eq!(rows.len(), 2, "{text}");
    assert!(
        rows[0].contains("+0.0%"),
        "nominal against itself: {}",
        rows[0]
    );
    let out = fivebar().arg("report").arg(tmp.path()).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}

/// `fivebar optimize ARGS`, which must fail with exit 2 and one line containing `needle`.
fn optimize_refused(args: &[&str], needle: &str) {
    refused(
        &fivebar().arg("optimize").args(args).output().unwrap(),
        needle,
    );
}

#[test]
fn a_run_in_progress_is_locked_against_a_second_process() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("live");
    let mut child = spawn_until_generation(
        &dir,
        &[
            "--restarts",
            "none",
            "--popsize",
            "8",
            "--max-generations",
            "100000",
        ],
        2,
    );
    let d = dir.display().to_string();
    optimize_refused(&["--quiet", "--resume", &d], "another fivebar process");
    optimize_refused(&["--quiet", "--out", &d], "already holds a run");
    child.kill().unwrap();
    child.wait().unwrap();
    // The lock died with the process: the run resumes, and the resume removes what a killed
    // process left half-written.
    let stale = dir.join(".checkpoint.json.tmp-4194999");
    fs::write(&stale, "half").unwrap();
    let mut again = fivebar()
        .args(["optimize", "--quiet", "--resume", &d])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while stale.exists() && t0.elapsed() < Duration::from_secs(30) {
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(
        again.try_wait().unwrap().is_none(),
        "the resume must be running"
    );
    again.kill().unwrap();
    again.wait().unwrap();
    assert!(!stale.exists(), "stale temporary file left");
}

#[test]
fn a_resume_checks_the_configuration_and_the_checkpoint() {
    let tmp = tempfile::tempdir().unwrap();
    let base = tmp.path().join("base");
    let mut child = spawn_until_generation(
        &base,
        &[
            "--restarts",
            "none",
            "--popsize",
            "8",
            "--max-generations",
            "100000",
        ],
        2,
    );
    child.kill().unwrap();
    child.wait().unwrap();
    let copy = |name: &str| {
        let to = tmp.path().join(name);
        fs::create_dir(&to).unwrap();
        for e in fs::read_dir(&base).unwrap() {
            let e = e.unwrap();
            fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
        to
    };
    // An edited config.toml (a different case, or a value a new run refuses).
    for (from, to) in [
        ("case = \"C\"", "case = \"nominal\""),
        ("lambda_distance = 0.55", "lambda_distance = 7.0"),
        ("popsize = 8", "popsize = 0"),
    ] {
        let dir = copy("edited");
        let path = dir.join("config.toml");
        let text = fs::read_to_string(&path).unwrap();
        assert!(text.contains(from), "{from} not in config.toml");
        fs::write(&path, text.replace(from, to)).unwrap();
        optimize_refused(
            &["--quiet", "--resume", &dir.display().to_string()],
            "differs from the configuration the run was started with",
        );
        fs::remove_dir_all(&dir).unwrap();
    }
    // A checkpoint whose step size is not positive.
    let dir = copy("sigma");
    let path = dir.join("checkpoint.json");
    let mut cp: Value = serde_json::from_str(&fs::read_to_string(&path).unwrap()).unwrap();
    cp["state"]["solver"]["sigma"] = serde_json::json!(-1.0);
    fs::write(&path, serde_json::to_string(&cp).unwrap()).unwrap();
    optimize_refused(
        &["--quiet", "--resume", &dir.display().to_string()],
        "step size σ = -1 is not positive",
    );
    // A sample log shorter than the checkpoint records.
    let dir = copy("short");
    fs::write(dir.join(".samples.partial.csv"), "x\n").unwrap();
    optimize_refused(
        &["--quiet", "--resume", &dir.display().to_string()],
        "is shorter",
    );
    // Unchanged, the copy resumes: its generation log grows.
    let dir = copy("fine");
    let log = dir.join(".generations.partial.csv");
    let before = fs::metadata(&log).unwrap().len();
    let mut again = fivebar()
        .args(["optimize", "--quiet", "--resume"])
        .arg(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while fs::metadata(&log).unwrap().len() <= before && t0.elapsed() < Duration::from_secs(60) {
        assert!(
            again.try_wait().unwrap().is_none(),
            "the resume ended early"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(
        fs::metadata(&log).unwrap().len() > before,
        "no generation after the resume"
    );
    again.kill().unwrap();
    again.wait().unwrap();
}

#[test]
fn out_of_range_sizes_are_refused_before_any_work() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let o = out.display().to_string();
    optimize_refused(
        &["--out", &o, "--threads", "100000"],
        "--threads must be between 1 and 1024",
    );
    optimize_refused(
        &["--out", &o, "--popsize", "100000000"],
        "--popsize 100000000",
    );
    optimize_refused(&["--out", &o, "--sigma0", "1e308"], "--sigma0");
    optimize_refused(&["--out", &o, "--sigma0", "0"], "--sigma0");
    assert!(!out.exists(), "nothing may be created");
}

#[test]
fn a_directory_whose_run_never_finished_a_generation_can_be_reused() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("stillborn");
    fs::create_dir(&dir).unwrap();
    fs::write(dir.join("config.toml"), "# left by a crash\n").unwrap();
    optimize_refused(
        &["--resume", &dir.display().to_string()],
        "never finished a generation",
    );
    let out = optimize(
        &dir,
        &[
            "--restarts",
            "none",
            "--popsize",
            "8",
            "--max-generations",
            "2",
        ],
    );
    assert!(out.status.success());
    assert!(dir.join("best.json").is_file());
}

#[test]
fn runs_started_together_without_out_get_their_own_directories() {
    let tmp = tempfile::tempdir().unwrap();
    let mut first = fivebar()
        .current_dir(tmp.path())
        .args([
            "optimize",
            "--quiet",
            "--restarts",
            "none",
            "--popsize",
            "8",
            "--max-generations",
            "100000",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // The first process holds results/C-5 from its first line of config on.
    let config = tmp.path().join("results/C-5/config.toml");
    let t0 = Instant::now();
    while !config.exists() && t0.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(2));
    }
    let second = fivebar()
        .current_dir(tmp.path())
        .args([
            "optimize",
            "--quiet",
            "--restarts",
            "none",
            "--popsize",
            "8",
            "--max-generations",
            "2",
        ])
        .output()
        .unwrap();
    first.kill().unwrap();
    first.wait().unwrap();
    succeeded(&second);
    assert!(tmp.path().join("results/C-5-2/best.json").is_file());
}

#[test]
fn the_lock_leaves_other_files_and_live_temporaries_alone() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("shared");
    fs::create_dir(&dir).unwrap();
    let live = format!(".checkpoint.json.tmp-{}", std::process::id());
    let keep = [".mydata.tmp-1", ".report.md.tmp-4194999", live.as_str()];
    for f in keep {
        fs::write(dir.join(f), "x").unwrap();
    }
    let dead = dir.join(".summary.md.tmp-4194999");
    fs::write(&dead, "x").unwrap();
    optimize(
        &dir,
        &[
            "--case",
            "nominal",
            "--restarts",
            "none",
            "--popsize",
            "8",
            "--max-generations",
            "1",
        ],
    );
    for f in keep {
        assert!(dir.join(f).exists(), "{f} was removed");
    }
    assert!(!dead.exists(), "a dead process's temporary was left");
}
