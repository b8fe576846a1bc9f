//! Bad input through the real binary: exit code 2, one line on stderr naming the problem, no
//! panic, and no output file or directory left behind.

mod common;

use std::fs;
use std::path::Path;

use assert_cmd::prelude::*;
use common::{fivebar, refused, succeeded, write};

const NOMINAL: &str = include_str!("../models/designs/nominal.toml");

#[test]
fn hips_too_wide_for_the_start_pose_are_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let wide = write(
        dir.path(),
        "wide.toml",
        &NOMINAL.replace("l3 = 0.125", "l3 = 1.1"),
    );
    let out = fivebar().arg("evaluate").arg(&wide).output().unwrap();
    refused(&out, "start pose out of reach");
    assert!(out.stdout.is_empty());
    let outdir = dir.path().join("mjcf-out");
    let out = fivebar()
        .arg("mjcf")
        .arg(&wide)
        .arg("-o")
        .arg(&outdir)
        .output()
        .unwrap();
    refused(&out, "start pose out of reach");
    assert!(!outdir.exists(), "mjcf created its output directory");
}

#[test]
fn negative_gains_are_bad_input_and_zero_gains_are_not() {
    let dir = tempfile::tempdir().unwrap();
    for (from, name) in [
        ("K = 197.4", "K"),
        ("C = 7.7", "C"),
        ("T = 11.0", "T"),
        ("l0 = 4.200087274579142", "l0"),
    ] {
        let bad = write(
            dir.path(),
            "neg.toml",
            &NOMINAL.replace(from, &format!("{name} = -0.5")),
        );
        let out = fivebar().arg("evaluate").arg(&bad).output().unwrap();
        refused(
            &out,
            &format!("controller.{name} = -0.5 must not be negative"),
        );
        let zero = write(
            dir.path(),
            "zero.toml",
            &NOMINAL.replace(from, &format!("{name} = 0.0")),
        );
        fivebar().arg("evaluate").arg(&zero).assert().success();
    }
}

#[test]
fn huge_values_print_compactly() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "huge.toml",
        &NOMINAL.replace("l1 = 0.297", "l1 = 1e300"),
    );
    let out = fivebar().arg("evaluate").arg(&p).output().unwrap();
    let line = refused(&out, "1e300");
    assert!(line.len() < 200, "{line}");
}

#[test]
fn gear_ratios_outside_the_table_are_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    for g in ["1e6", "0.5"] {
        let p = write(
            dir.path(),
            "gear.toml",
            &NOMINAL.replacen("gear_ratio = 6.0", &format!("gear_ratio = {g}"), 1),
        );
        let out = fivebar().arg("evaluate").arg(&p).output().unwrap();
        let line = refused(&out, "actuator.left: no Stage-1 actuator data for U10");
        assert!(line.contains("from 4 to 35"), "{line}");
    }
    // With mass and efficiency given, any positive ratio is fine.
    let p = write(
        dir.path(),
        "override.toml",
        &NOMINAL.replacen(
            "gear_ratio = 6.0",
            "gear_ratio = 1e6\nmass_kg = 0.853\nefficiency = 0.952",
            1,
        ),
    );
    fivebar().arg("evaluate").arg(&p).assert().success();
}

const CSV_HEADER: &str =
    "name,l1,l2,l3,z0,K,C,T,l0,alpha0,left.motor,left.gear_ratio,right.motor,right.gear_ratio";
const CSV_ROW: &str = "0.297,0.302,0.125,0.3000163232768618,197.4,7.7,11.0,4.200087274579142,1.5033841106897363,U10,6.0,U10,6.0";

#[test]
fn batch_csv_header_problems_are_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let row = format!("nominal,{CSV_ROW}\n");
    let cases = [
        ("empty", String::new(), "no header row"),
        ("header-only", format!("{CSV_HEADER}\n"), "no designs"),
        (
            "no-header",
            format!("{CSV_ROW}\n{CSV_ROW}\n"),
            "unknown column '0.297'",
        ),
        (
            "unknown",
            format!("{CSV_HEADER},colour\n{},red\n", row.trim_end()),
            "unknown column 'colour'",
        ),
        (
            "wrong-section",
            format!("{}\n{row}", CSV_HEADER.replace(",K,", ",legs.K,")),
            "unknown column 'legs.K'",
        ),
        (
            "duplicate",
            format!("{CSV_HEADER},controller.K\n{},500\n", row.trim_end()),
            "columns 'K' and 'controller.K' both give controller.K",
        ),
        (
            "missing",
            format!("{}\n", CSV_HEADER.replace(",alpha0", "")),
            "no column for controller.alpha0",
        ),
    ];
    for (name, text, needle) in cases {
        let p = write(dir.path(), &format!("{name}.csv"), &text);
        let out_csv = dir.path().join(format!("{name}-out.csv"));
        let out = fivebar()
            .args(["batch", "--quiet", "--out"])
            .arg(&out_csv)
            .arg(&p)
            .output()
            .unwrap();
        let line = refused(&out, needle);
        assert!(line.contains(&format!("{name}.csv")), "{name}: {line}");
        assert!(!out_csv.exists(), "{name}: output file left behind");
    }
}

#[test]
fn batch_row_errors_give_the_file_line_and_a_readable_reason() {
    let dir = tempfile::tempdir().unwrap();
    // Row 2's name spans two lines, so the bad row is on line 5, not 2 + row index.
    let text = format!(
        "{CSV_HEADER}\nnominal,{CSV_ROW}\n\"two\nlines\",{CSV_ROW}\nbad,{}\nshort,1,2\n",
        CSV_ROW.replacen("U10", "U99", 1)
    );
    let p = write(dir.path(), "badvals.csv", &text);
    let out = fivebar()
        .args(["batch", "--quiet"])
        .arg(&p)
        .output()
        .unwrap();
    succeeded(&out);
    let mut rows = csv::Reader::from_reader(&out.stdout[..]);
    let rows: Vec<csv::StringRecord> = rows.records().map(Result::unwrap).collect();
    let reason = |i: usize| rows[i][13].to_string();
    assert_eq!(&rows[2][2], format!("{}:5", p.display()));
    assert_eq!(
        reason(2),
        format!(
            "{}:5: column 'left.motor': unknown motor 'U99' (expected one of U8, U10, U12, MN8014, VT8020, MAD_M6C12)",
            p.display()
        )
    );
    assert_eq!(
        reason(3),
        format!("{}:6: 3 fields, but the header has 14", p.display())
    );
    assert_eq!(&rows[0][12], "true");
    assert_eq!(&rows[1][12], "true");
}

#[test]
fn evaluate_plot_replaces_the_extension_of_its_path() {
    let dir = tempfile::tempdir().unwrap();
    fivebar()
        .args(["evaluate", "models/designs/nominal.toml", "--plot"])
        .arg(dir.path().join("p.png"))
        .assert()
        .success();
    let svg = fs::read_to_string(dir.path().join("p.svg")).unwrap();
    assert!(svg.starts_with("<svg"), "SVG");
    let png = fs::read(dir.path().join("p.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
}

#[test]
fn evaluate_outputs_that_collide_are_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let design = write(d, "design.toml", NOMINAL);
    let sub = d.join("sub");
    fs::create_dir(&sub).unwrap();
    let cases: [(&[&str], &str); 3] = [
        (
            &["--trajectory", "x.png", "--plot", "x.png"],
            "--trajectory and --plot would both write",
        ),
        (
            &["--trajectory", "t.svg", "--plot", "sub/../t"],
            "--trajectory and --plot would both write",
        ),
        (
            &["--trajectory", "./design.toml"],
            "which is the design file",
        ),
    ];
    for (args, needle) in cases {
        let out = fivebar()
            .current_dir(d)
            .arg("evaluate")
            .arg(&design)
            .args(args)
            .output()
            .unwrap();
        refused(&out, needle);
        let mut names: Vec<String> = fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n != "results")
            .collect();
        names.sort();
        assert_eq!(names, ["design.toml", "sub"], "{args:?}: files written");
        assert_eq!(fs::read_to_string(&design).unwrap(), NOMINAL);
    }
}

/// best.toml names the run's λ1 and a command that gives its recorded cost again, also when
/// λ1 is not `evaluate`'s default.
#[test]
fn best_toml_header_gives_the_command_that_reproduces_its_cost() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    fivebar()
        .args([
            "optimize",
            "--quiet",
            "--restarts",
            "none",
            "--popsize",
            "8",
            "--max-generations",
            "2",
            "--case",
            "B",
        ])
        .args(["--lambda-distance", "0.99", "--out"])
        .arg(&dir)
        .assert()
        .success();
    let text = fs::read_to_string(dir.join("best.toml")).unwrap();
    assert!(text.contains("with λ1 = 0.99 "), "{text}");
    let command = text
        .lines()
        .find_map(|l| l.strip_prefix("# Reproduce in this directory with: "))
        .unwrap_or_else(|| panic!("no command in: {text}"));
    let words: Vec<&str> = command.split_whitespace().collect();
    assert_eq!(&words[..2], ["fivebar", "evaluate"], "{command}");
    let out = fivebar()
        .current_dir(&dir)
        .args(&words[1..])
        .arg("--json")
        .output()
        .unwrap();
    succeeded(&out);
    let again: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let best: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("best.json")).unwrap()).unwrap();
    assert_eq!(
        again["cost"].as_f64().unwrap().to_bits(),
        best["cost"].as_f64().unwrap().to_bits()
    );
    // And that cost is the spec's J with λ1 = 0.99 (λ2 = 1 − 0.99) of the recorded figures,
    // not the default λ1's.
    let f = |k: &str| best[k].as_f64().unwrap();
    let want = common::spec_cost(0.99, f("distance_m"), f("energy_j"));
    assert!((f("cost") - want).abs() <= 1e-12, "{} vs {want}", f("cost"));
    let default = common::spec_cost(0.55, f("distance_m"), f("energy_j"));
    assert!((f("cost") - default).abs() > 1e-3, "λ1 0.99 and 0.55 agree");
}

/// A run whose checkpoint says `complete: false` (what Ctrl-C leaves) is marked in the report's
/// run column and named in a one-line warning; a finished run is not.
#[test]
fn report_marks_interrupted_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let finished = tmp.path().join("finished");
    let stopped = tmp.path().join("stopped");
    for dir in [&finished, &stopped] {
        fivebar()
            .args([
                "optimize",
                "--quiet",
                "--case",
                "nominal",
                "--restarts",
                "none",
                "--popsize",
                "8",
                "--max-generations",
                "2",
            ])
            .arg("--out")
            .arg(dir)
            .assert()
            .success();
    }
    let cp_path = stopped.join("checkpoint.json");
    let mut cp: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(&cp_path).unwrap()).unwrap();
    assert_eq!(cp["complete"], serde_json::Value::Bool(true));
    cp["complete"] = serde_json::Value::Bool(false);
    fs::write(&cp_path, serde_json::to_vec(&cp).unwrap()).unwrap();

    let out = fivebar()
        .arg("report")
        .arg(&finished)
        .arg(&stopped)
        .arg("--out")
        .arg(tmp.path().join("report.md"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("warning") && err.contains(&format!("{} was interrupted", stopped.display())),
        "{err}"
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let row = |dir: &Path| {
        text.lines()
            .find(|l| l.contains(&format!("| {} (", dir.display())))
            .unwrap_or_else(|| panic!("no row for {}: {text}", dir.display()))
            .to_string()
    };
    assert!(
        row(&stopped).contains("interrupted after 16 evals"),
        "{text}"
    );
    assert!(row(&finished).contains(", 16 evals)"), "{text}");
    assert!(!row(&finished).contains("interrupted"), "{text}");
}
