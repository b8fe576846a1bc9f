//! Integration tests of `fivebar actuators` (the real binary).

use std::fs;
use std::path::Path;

use assert_cmd::Command;

fn fivebar() -> Command {
    Command::cargo_bin("fivebar").unwrap()
}

/// Read a CSV file into (header, rows).
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|rec| rec.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}

fn field<'a>(header: &[String], row: &'a [String], name: &str) -> &'a str {
    let i = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("column {name}"));
    &row[i]
}

fn num(s: &str) -> f64 {
    s.parse().unwrap_or_else(|_| panic!("not a number: {s}"))
}

#[test]
fn default_run_writes_every_output_and_reproduces_the_acceptance_rows() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("act");
    let assert = fivebar()
        .args(["actuators", "--quiet", "--out"])
        .arg(&out)
        .assert()
        .success();
    let stdout = String::from_utf8(assert.get_output().stdout.clone()).unwrap();
    // Summary: per motor the feasible range of each type and the selected ranges.
    assert!(stdout.contains("U8:"), "{stdout}");
    assert!(stdout.contains("selected CPG  at 4.0–5.1"), "{stdout}");
    assert!(
        stdout.contains("no design within 0.1 at 25.4, 27.7, 29.9, 30.1, 30.2, 32.4, 33.9, 34.1")
    );

    for m in ["U8", "U10", "U12", "MN8014", "VT8020", "MAD_M6C12"] {
        for g in ["SSPG", "CPG", "WPG"] {
            assert!(out.join(format!("{g}_{m}.csv")).is_file(), "{g}_{m}.csv");
        }
    }
    assert!(out.join("actuator_table.json").is_file());
    assert!(out.join("config.json").is_file());

    // Per-type rows (§10.1), by CSV line (header = line 1).
    let (h, rows) = read_csv(&out.join("SSPG_U10.csv"));
    let r = &rows[21 - 2];
    assert_eq!(field(&h, r, "gearRatio"), "6.0");
    assert_eq!(field(&h, r, "Ns"), "22");
    assert_eq!(field(&h, r, "mass"), "0.853");
    assert_eq!(field(&h, r, "eff"), "0.952");
    assert_eq!(field(&h, r, "peakTorque"), "20.626");
    assert!((num(field(&h, r, "Cost")) - -0.3562969814254954).abs() < 4.4e-16);
    let (h, rows) = read_csv(&out.join("WPG_U8.csv"));
    assert_eq!(rows.len(), 491);
    let r = &rows[55 - 2];
    assert_eq!(field(&h, r, "gearRatio"), "16.2");
    assert_eq!(field(&h, r, "fwRingSmallMM"), "24.976");
    assert_eq!(field(&h, r, "mass"), "0.713");
    assert!((num(field(&h, r, "Cost")) - -0.36278800235238506).abs() < 4.4e-16);
    assert!((num(field(&h, r, "Actuator_width")) - 107.22324851431574).abs() < 1e-12);
    let (h, rows) = read_csv(&out.join("CPG_U8.csv"));
    assert_eq!(rows.len(), 133);
    let r = &rows[129 - 2];
    assert_eq!(field(&h, r, "gearRatio"), "16.724137931034484");
    assert!((num(field(&h, r, "Cost")) - -0.11975699083634728).abs() < 4.4e-16);

    // Selection table (§10.2) and the paper's Table II pairs.
    let (h, rows) = read_csv(&out.join("actuator_table.csv"));
    assert_eq!(rows.len(), 1830);
    assert_eq!(
        &h[..10],
        [
            "motor",
            "target_ratio",
            "actual_ratio",
            "gearbox",
            "mass_kg",
            "efficiency",
            "motor_torque_nm",
            "torque_limit_nm",
            "cost",
            "ratio_error"
        ]
    );
    let find = |m: &str, t: &str| {
        rows.iter()
            .find(|r| field(&h, r, "motor") == m && field(&h, r, "target_ratio") == t)
            .unwrap_or_else(|| panic!("{m} {t}"))
    };
    let cases = [
        ("U10", "6.0", "SSPG", "6.0", "0.853", "0.952"),
        ("U8", "4.0", "CPG", "4.0", "0.523", "0.963"),
        ("U8", "16.2", "WPG", "16.2", "0.713", "0.893"),
        (
            "MAD_M6C12",
            "21.4",
            "WPG",
            "21.357142857142858",
            "0.769",
            "0.871",
        ),
        ("MN8014", "4.0", "SSPG", "4.0", "0.739", "0.962"),
        ("U8", "5.5", "SSPG", "5.5", "0.542", "0.953"),
        ("U8", "12.0", "CPG", "12.0", "0.708", "0.944"),
    ];
    for (m, t, g, actual, mass, eff) in cases {
        let r = find(m, t);
        assert_eq!(field(&h, r, "gearbox"), g, "{m} {t}");
        assert_eq!(num(field(&h, r, "actual_ratio")), num(actual), "{m} {t}");
        assert_eq!(field(&h, r, "mass_kg"), mass, "{m} {t}");
        assert_eq!(field(&h, r, "efficiency"), eff, "{m} {t}");
    }
    let r = find("U10", "6.0");
    let teeth: Vec<&str> = ["ns", "np", "nr", "num_planets", "module_mm"]
        .iter()
        .map(|c| field(&h, r, c))
        .collect();
    assert_eq!(teeth, ["22", "44", "110", "3", "0.6"]);
    let r = find("U8", "16.2");
    assert!((num(field(&h, r, "torque_limit_nm")) - 33.155).abs() < 5e-4);

    // The JSON holds the same rows.
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("actuator_table.json")).unwrap())
            .unwrap();
    assert_eq!(json.as_array().unwrap().len(), 1830);
}

#[test]
fn output_is_identical_for_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let mut tables = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.path().join(threads);
        fivebar()
            .env("RAYON_NUM_THREADS", threads)
            .args(["actuators", "--quiet", "--motor", "U8,MAD_M6C12", "--out"])
            .arg(&out)
            .assert()
            .success();
        let mut all = fs::read(out.join("actuator_table.csv")).unwrap();
        all.extend(fs::read(out.join("WPG_MAD_M6C12.csv")).unwrap());
        tables.push(all);
    }
    assert_eq!(tables[0], tables[1]);
}

#[test]
fn subsets_grid_and_variants() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sub");
    fivebar()
        .args([
            "actuators",
            "--quiet",
            "--motor",
            "u8",
            "--gearbox",
            "sspg",
            "--gearbox",
            "CPG",
        ])
        .args([
            "--gr-min",
            "5.0",
            "--gr-max",
            "6.0",
            "--selection",
            "min-cost",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    let mut names: Vec<String> = fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".csv"))
        .collect();
    names.sort();
    assert_eq!(names, ["CPG_U8.csv", "SSPG_U8.csv", "actuator_table.csv"]);
    let (h, rows) = read_csv(&out.join("actuator_table.csv"));
    let targets: Vec<&str> = rows.iter().map(|r| field(&h, r, "target_ratio")).collect();
    assert_eq!(
        targets,
        ["5.0", "5.1", "5.2", "5.3", "5.4", "5.5", "5.6", "5.7", "5.8", "5.9", "6.0"]
    );

    // The paper variant sweeps every type over 4.0–60 and selects by minimum cost.
    let paper = dir.path().join("paper");
    fivebar()
        .args([
            "actuators",
            "--quiet",
            "--motor",
            "U12",
            "--gearbox",
            "sspg",
            "--variant",
            "paper",
        ])
        .arg("--out")
        .arg(&paper)
        .assert()
        .success();
    // U12 has SSPG designs up to GR 8.667; the reference sweep stops at 7.2, the paper one not.
    let (h, rows) = read_csv(&paper.join("SSPG_U12.csv"));
    let last = num(field(&h, rows.last().unwrap(), "gearRatio"));
    assert!((last - 8.666666666666666).abs() < 1e-9, "{last}");
    let config = fs::read_to_string(paper.join("config.json")).unwrap();
    assert!(config.contains("\"selection\": \"min-cost\""), "{config}");
}

#[test]
fn bad_input_exits_2_with_one_line_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a-file");
    fs::write(&file, "x").unwrap();
    let out = dir.path().join("never");
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                "--gr-min".into(),
                "30".into(),
                "--gr-max".into(),
                "4".into(),
            ],
            "--gr-min",
        ),
        (vec!["--motor".into(), "U9".into()], "unknown motor 'U9'"),
        (
            vec!["--gearbox".into(), "dspg".into()],
            "unknown gearbox type 'dspg'",
        ),
        (vec!["--gr-step".into(), "0".into()], "--gr-step"),
        (vec!["--gr-step".into(), "NaN".into()], "--gr-step"),
        (vec!["--gr-max".into(), "inf".into()], "--gr-max"),
    ];
    for (args, needle) in cases {
        let a = fivebar()
            .arg("actuators")
            .args(&args)
            .arg("--out")
            .arg(&out)
            .assert()
            .code(2);
        let stderr = String::from_utf8(a.get_output().stderr.clone()).unwrap();
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(
            stderr.starts_with("fivebar: error: ") && stderr.contains(needle),
            "{args:?}: {stderr}"
        );
        assert!(!out.exists(), "{args:?} created the output directory");
    }
    // An --out that cannot be a directory.
    let a = fivebar()
        .args(["actuators", "--out"])
        .arg(file.join("sub"))
        .assert()
        .code(2);
    let stderr = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("--out"), "{stderr}");
}
