//! The numbers in the files of an optimisation run (`samples.csv`, `generations.csv`,
//! `summary.md`) and in `fivebar report`, checked against values computed in the test: a
//! sample row rebuilt into a design file and evaluated again, the Stage-1 table of
//! `fivebar actuators`, the motor data of stage2-jump.md §3–§4, and arithmetic on the rows.

mod common;

use std::collections::HashMap;
use std::fs;
use std::path::Path;

use common::{
    actuator_table, csv_header, csv_rows, evaluate_json, fivebar, json_file, num, optimize,
    spec_cost, succeeded, write, SPEC_INFEASIBLE_COST,
};
use serde_json::Value;

type Row = HashMap<String, String>;

/// Motor constants of stage2-jump.md §3 (Kv [rpm/V], continuous current [A]), in the
/// optimiser's index order 1..6 (§4.1).
const MOTORS: [(&str, f64, f64); 6] = [
    ("U8", 100.0, 24.0),
    ("U10", 100.0, 36.0),
    ("U12", 120.0, 95.0),
    ("MN8014", 100.0, 52.0),
    ("VT8020", 100.0, 40.0),
    ("MAD_M6C12", 150.0, 36.2),
];

/// Continuous motor torque Kt·I_cont with Kt = 60/(2π·Kv) (stage2-jump.md §4.2).
fn tau_cont(motor: &str) -> f64 {
    let (_, kv, i) = MOTORS
        .iter()
        .find(|m| m.0 == motor)
        .unwrap_or_else(|| panic!("unknown motor {motor}"));
    60.0 / (2.0 * std::f64::consts::PI * kv) * i
}

/// `|a − b| ≤ tol·max(1, |b|)`.
fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1.0)
}

/// The Stage-1 table row Stage 2 uses for `motor` at ratio `g` (stage2-jump.md §4.3): r =
/// round(g, 1) with ties to even, then the row of that motor with the smallest |target − r|,
/// the first one on a tie.
fn table_row<'a>(table: &'a [Row], motor: &str, g: f64) -> &'a Row {
    let r = (10.0 * g).round_ties_even() / 10.0;
    let mut best: Option<(&Row, f64)> = None;
    for row in table.iter().filter(|row| row["motor"] == motor) {
        let d = (num(row, "target_ratio") - r).abs();
        if best.is_none_or(|(_, bd)| d < bd) {
            best = Some((row, d));
        }
    }
    best.unwrap_or_else(|| panic!("no table row for {motor}")).0
}

/// A design file rebuilt from the decoded values of a samples.csv row.
fn design_from_row(row: &Row) -> String {
    format!(
        "[legs]\nl1 = {}\nl2 = {}\nl3 = {}\nz0 = {}\n\n[controller]\nK = {}\nC = {}\nT = {}\nl0 = {}\nalpha0 = {}\n\n\
         [actuator.left]\nmotor = \"{}\"\ngear_ratio = {}\n\n[actuator.right]\nmotor = \"{}\"\ngear_ratio = {}\n",
        row["l1"], row["l2"], row["l3"], row["z0"], row["K"], row["C"], row["T"], row["l0"],
        row["alpha0"], row["motor_l"], row["g_l"], row["motor_r"], row["g_r"]
    )
}

const SAMPLES_COLUMNS: &str = "generation,index,run,l1,l2,l3,z0,l0,alpha0,M_l,M_r,g_l,g_r,K,C,T,\
motor_l,motor_r,gearbox_l,gearbox_r,mass_l_kg,mass_r_kg,efficiency_l,efficiency_r,\
torque_limit_l_nm,torque_limit_r_nm,distance_m,energy_j,height_m,steps,cost,feasible,reason,\
com_accel_x_mps2,com_accel_z_mps2,ballistic_error_m,loop_gap_max_m,energy_balance_j,energy_total_j,\
flight_time_s,ground_distance_m,flight_rise_m,pushoff_work_j,hold_flip_share,\
timestep_distance_m,timestep_energy_j,timestep_distance_change_m,timestep_energy_change_j,\
timestep_com_accel_x_mps2,timestep_com_accel_z_mps2,timestep_ballistic_error_m,timestep_hold_flip_share,\
electrical_energy_j,electrical_energy_total_j,copper_loss_j,electrical_energy_flight_j,\
voltage_peak_v_left,voltage_peak_v_right,\
current_peak_a_left,current_peak_a_right,current_rms_a_left,current_rms_a_right,\
hip_speed_peak_radps_left,hip_speed_peak_radps_right,voltage_limited_share_left,\
voltage_limited_share_right,overdriven_steps_left,overdriven_steps_right,\
reflected_inertia_kgm2_left,reflected_inertia_kgm2_right,rotor_energy_takeoff_j_left,\
rotor_energy_takeoff_j_right,motor_speed_share_left,motor_speed_share_right,\
robust_unperturbed_cost,robust_cost_p10,robust_cost_p50,robust_cost_p90,robust_distance_p10_m,\
robust_distance_p50_m,robust_energy_p50_j,robust_physical_share";

/// Every column of every samples.csv row of two short runs (CMA-ES with margin, whose gear
/// ratios lie on the 0.1 grid, and the published set-up, whose ratios are raw): the decoded
/// values obey §8.2, the actuator columns are the Stage-1 table's row and Kt·I_cont·g, and the
/// jump columns are what `batch` and `evaluate --json` give for the design rebuilt from the row,
/// bit for bit.
#[test]
fn samples_csv_rows_are_reproduced_from_their_own_columns() {
    let tmp = tempfile::tempdir().unwrap();
    let table = actuator_table(tmp.path());
    let runs = [
        ("margin", vec!["--sigma0", "0.3", "--seed", "7"]),
        (
            "round",
            vec![
                "--bounds",
                "reference",
                "--discrete",
                "round",
                "--sigma0",
                "0.3",
                "--seed",
                "7",
            ],
        ),
    ];
    let mut infeasible = 0;
    for (name, args) in &runs {
        let dir = tmp.path().join(name);
        optimize(
            &dir,
            &[
                &[
                    "--restarts",
                    "none",
                    "--popsize",
                    "8",
                    "--max-generations",
                    "3",
                ][..],
                args,
            ]
            .concat(),
        );
        let text = fs::read_to_string(dir.join("samples.csv")).unwrap();
        assert_eq!(csv_header(&text).join(","), SAMPLES_COLUMNS);
        let rows = csv_rows(&text);
        assert_eq!(rows.len(), 3 * 8, "{name}");
        // A search judges its candidates with its margin on the flight rise (the default's
        // 1.5 cm, docs/search.md): `batch` reproduces its rows with the same margin.
        let config = fs::read_to_string(dir.join("config.toml")).unwrap();
        let margin = config
            .lines()
            .find_map(|l| l.strip_prefix("rise_margin_m = "))
            .expect("config.toml holds the run's rise margin")
            .to_string();
        assert_eq!(margin, "0.015", "{name}");
        let mut batch_csv = String::from(
            "name,l1,l2,l3,z0,K,C,T,l0,alpha0,left.motor,left.gear_ratio,right.motor,right.gear_ratio\n",
        );
        for (i, row) in rows.iter().enumerate() {
            let what = format!("{name} row {i}");
            // Generation, index and run of a single run of λ = 8.
            assert_eq!(num(row, "generation"), (i / 8 + 1) as f64, "{what}");
            assert_eq!(num(row, "index"), (i % 8) as f64, "{what}");
            assert_eq!(row["run"], "0", "{what}");
            // §8.2: gains rounded to 0.1, z0 clipped to [|l1 − l2|, l1 + l2 − 0.01], motors
            // from their index (§4.1).
            for g in ["K", "C", "T"] {
                let v = 10.0 * num(row, g);
                assert!((v - v.round()).abs() < 1e-9, "{what}: {g} = {}", row[g]);
            }
            let (l1, l2, z0) = (num(row, "l1"), num(row, "l2"), num(row, "z0"));
            assert!(
                z0 >= (l1 - l2).abs() && z0 <= l1 + l2 - 0.01,
                "{what}: z0 {z0}"
            );
            for side in ["l", "r"] {
                let m = num(row, &format!("M_{side}"));
                let motor = &row[&format!("motor_{side}")];
                assert_eq!(MOTORS[m as usize - 1].0, motor, "{what}");
                let g = num(row, &format!("g_{side}"));
                if *name == "margin" {
                    let v = 10.0 * g;
                    assert!(
                        (v - v.round()).abs() < 1e-9,
                        "{what}: g on the 0.1 grid: {g}"
                    );
                }
                let t = table_row(&table, motor, g);
                assert_eq!(row[&format!("gearbox_{side}")], t["gearbox"], "{what}");
                assert_eq!(
                    num(row, &format!("mass_{side}_kg")),
                    num(t, "mass_kg"),
                    "{what}"
                );
                assert_eq!(
                    num(row, &format!("efficiency_{side}")),
                    num(t, "efficiency"),
                    "{what}"
                );
                // τmax = Kt·I_cont·g with the gear ratio as used (raw under round).
                let limit = num(row, &format!("torque_limit_{side}_nm"));
                assert!(
                    close(limit, tau_cont(motor) * g, 1e-12),
                    "{what}: {limit} vs {}",
                    tau_cont(motor) * g
                );
            }
            // A run without --robust leaves the robust columns empty.
            for (col, v) in row.iter().filter(|(c, _)| c.starts_with("robust_")) {
                assert_eq!(v, "", "{what}: {col}");
            }
            let cost = num(row, "cost");
            if row["feasible"] == "true" {
                assert_eq!(row["reason"], "", "{what}");
                let want = spec_cost(0.55, num(row, "distance_m"), num(row, "energy_j"));
                assert!((cost - want).abs() <= 1e-12, "{what}: {cost} vs {want}");
            } else {
                infeasible += 1;
                assert_eq!(cost, SPEC_INFEASIBLE_COST, "{what}");
                assert!(!row["reason"].is_empty(), "{what}");
            }
            batch_csv.push_str(&format!(
                "{what},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                row["l1"],
                row["l2"],
                row["l3"],
                row["z0"],
                row["K"],
                row["C"],
                row["T"],
                row["l0"],
                row["alpha0"],
                row["motor_l"],
                row["g_l"],
                row["motor_r"],
                row["g_r"]
            ));
        }
        // Every row again through `batch`: the printed numbers are shortest round-trip
        // decimals, so equal strings are equal bits. A candidate the search confirmed at a
        // quarter of the time step (its timestep columns filled: it beat the best cost so far)
        // is judged with that re-simulation, as `batch --audit timestep` judges it.
        let file = write(tmp.path(), &format!("{name}.csv"), &batch_csv);
        let through_batch = |extra: &[&str]| {
            let out = fivebar()
                .args(["batch", "--quiet", "--rise-margin", &margin])
                .args(extra)
                .arg(&file)
                .output()
                .unwrap();
            succeeded(&out);
            csv_rows(&String::from_utf8(out.stdout).unwrap())
        };
        let plain = through_batch(&[]);
        let audited = through_batch(&["--audit", "timestep"]);
        assert_eq!(plain.len(), rows.len());
        let confirmed = rows
            .iter()
            .filter(|r| !r["timestep_distance_m"].is_empty())
            .count();
        assert!(confirmed > 0, "{name}: the first generation is confirmed");
        for (i, row) in rows.iter().enumerate() {
            let b = if row["timestep_distance_m"].is_empty() {
                &plain[i]
            } else {
                assert_eq!(row["timestep_energy_j"], audited[i]["timestep_energy_j"]);
                &audited[i]
            };
            for col in [
                "distance_m",
                "energy_j",
                "height_m",
                "steps",
                "cost",
                "feasible",
                "reason",
                "electrical_energy_j",
                "copper_loss_j",
                "voltage_peak_v_left",
                "voltage_peak_v_right",
                "current_rms_a_left",
                "voltage_limited_share_right",
            ] {
                assert_eq!(row[col], b[col], "{name} row {i} {col}");
            }
        }
        // One known candidate through `evaluate --json`: the run's first feasible one.
        let row = rows.iter().find(|r| r["feasible"] == "true").unwrap();
        let design = write(
            tmp.path(),
            &format!("{name}-row.toml"),
            &design_from_row(row),
        );
        let v = evaluate_json(&design, &[]);
        for col in ["distance_m", "energy_j", "height_m", "cost"] {
            assert_eq!(
                num(row, col).to_bits(),
                v[col].as_f64().unwrap().to_bits(),
                "{name} {col}"
            );
        }
        assert_eq!(row["steps"], v["steps"].to_string());
    }
    // The sample includes infeasible candidates, so the 1e6 rows were checked too.
    assert!(infeasible >= 5, "{infeasible} infeasible rows");
}

/// The median of a list as docs/reference.md's "generation median" (the mean of the two middle
/// values for an even count).
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Check generations.csv against the samples.csv rows of each generation: run, popsize,
/// evaluations so far, best and median cost, feasible count, and the best feasible sample so far
/// (the first one with the lowest cost). Bitwise: both files print shortest round-trip
/// decimals.
fn check_generations_against_samples(dir: &Path) {
    let gens_text = fs::read_to_string(dir.join("generations.csv")).unwrap();
    assert_eq!(
        csv_header(&gens_text).join(","),
        "generation,run,popsize,evaluations,best_cost,median_cost,sigma,best_so_far_cost,\
         best_so_far_distance_m,best_so_far_energy_j,feasible,elapsed_s"
    );
    let gens = csv_rows(&gens_text);
    let samples = csv_rows(&fs::read_to_string(dir.join("samples.csv")).unwrap());
    let mut evaluations = 0;
    let mut best: Option<&Row> = None;
    for (k, g) in gens.iter().enumerate() {
        let generation = (k + 1).to_string();
        assert_eq!(g["generation"], generation);
        let rows: Vec<&Row> = samples
            .iter()
            .filter(|r| r["generation"] == generation)
            .collect();
        assert!(!rows.is_empty(), "generation {generation} has no samples");
        evaluations += rows.len();
        let costs: Vec<f64> = rows.iter().map(|r| num(r, "cost")).collect();
        let feasible = rows.iter().filter(|r| r["feasible"] == "true").count();
        for r in &rows {
            assert_eq!(r["run"], g["run"], "generation {generation}");
            if r["feasible"] == "true" && best.is_none_or(|b| num(r, "cost") < num(b, "cost")) {
                best = Some(r);
            }
        }
        let at = |col: &str| format!("generation {generation} {col}: {g:?}");
        assert_eq!(num(g, "popsize"), rows.len() as f64, "{}", at("popsize"));
        assert_eq!(
            num(g, "evaluations"),
            evaluations as f64,
            "{}",
            at("evaluations")
        );
        assert_eq!(num(g, "feasible"), feasible as f64, "{}", at("feasible"));
        let min = costs.iter().copied().fold(f64::INFINITY, f64::min);
        assert_eq!(
            num(g, "best_cost").to_bits(),
            min.to_bits(),
            "{}",
            at("best_cost")
        );
        assert_eq!(
            num(g, "median_cost").to_bits(),
            median(costs.clone()).to_bits(),
            "{}",
            at("median_cost")
        );
        assert!(num(g, "sigma") > 0.0, "{}", at("sigma"));
        let b = best.expect("a feasible sample in the first generation");
        for (col, sample_col) in [
            ("best_so_far_cost", "cost"),
            ("best_so_far_distance_m", "distance_m"),
            ("best_so_far_energy_j", "energy_j"),
        ] {
            assert_eq!(g[col], b[sample_col], "{}", at(col));
        }
    }
    assert_eq!(evaluations, samples.len());
}

/// generations.csv of a short run with infeasible candidates (so the best and median include
/// the 1e6 costs).
#[test]
fn generations_csv_summarises_each_generations_samples() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    optimize(
        &dir,
        &[
            "--bounds",
            "reference",
            "--discrete",
            "round",
            "--sigma0",
            "0.3",
            "--seed",
            "7",
            "--restarts",
            "none",
            "--popsize",
            "8",
            "--max-generations",
            "4",
        ],
    );
    check_generations_against_samples(&dir);
    let gens = csv_rows(&fs::read_to_string(dir.join("generations.csv")).unwrap());
    assert_eq!(gens.len(), 4);
    assert!(
        gens.iter().any(|g| num(g, "feasible") < 8.0),
        "the run was meant to have infeasible candidates"
    );
}

/// The cells of the markdown table row that follows the header line containing `header`.
fn table_cells<'a>(text: &'a str, header: &str, nth: usize) -> Vec<&'a str> {
    let mut lines = text.lines().skip_while(|l| !l.contains(header)).skip(2);
    let line = lines
        .nth(nth)
        .unwrap_or_else(|| panic!("no row {nth} after {header}"));
    line.trim_matches('|').split('|').map(str::trim).collect()
}

/// A printed number equals `value` to its printed precision.
fn printed(cell: &str, value: f64, decimals: i32, what: &str) {
    let v: f64 = cell
        .parse()
        .unwrap_or_else(|e| panic!("{what}: {cell:?}: {e}"));
    let half = 0.5 * 10f64.powi(-decimals) * (1.0 + 1e-9);
    assert!(
        (v - value).abs() <= half,
        "{what}: printed {cell}, value {value}"
    );
}

/// summary.md shows best.json's design, figures and actuators (Tables I and II), and the run
/// length of generations.csv. The run is a Nominal one whose best jumps backward, so |X| and
/// the signed distance differ.
#[test]
fn summary_md_shows_the_values_of_best_json() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    optimize(
        &dir,
        &[
            "--case",
            "nominal",
            "--seed",
            "6",
            "--lambda-distance",
            "0.99",
            "--restarts",
            "none",
            "--popsize",
            "8",
            "--max-generations",
            "3",
        ],
    );
    let best = json_file(&dir.join("best.json"));
    let text = fs::read_to_string(dir.join("summary.md")).unwrap();
    let f = |v: &Value, k: &str| v[k].as_f64().unwrap_or_else(|| panic!("{k}"));
    let x = f(&best, "distance_m");
    assert!(x < -0.1, "the run was meant to find a backward jump: {x}");

    assert!(
        text.starts_with("# fivebar co-design, case nominal ("),
        "{text}"
    );
    assert!(text.contains("), seed 6\n"), "{text}");
    let gens = csv_rows(&fs::read_to_string(dir.join("generations.csv")).unwrap());
    let last = gens.last().unwrap();
    assert!(
        text.contains(&format!(
            "Stopped after {} generations and {} evaluations (max iterations)",
            last["generation"], last["evaluations"]
        )),
        "{text}"
    );
    assert!(text.contains("Cost J = 0.99·(−20·|X|) + 0.01·E"), "{text}");

    // Table I.
    let design = &best["design"];
    let cells = table_cells(&text, "| l1 (m) | l2 (m) |", 0);
    assert_eq!(cells.len(), 13, "{cells:?}");
    let legs = &design["legs"];
    let ctl = &design["controller"];
    for (i, v, d, what) in [
        (0, f(legs, "l1"), 3, "l1"),
        (1, f(legs, "l2"), 3, "l2"),
        (2, f(legs, "l3"), 3, "l3"),
        (3, f(&best, "z0_m"), 3, "z0"),
        (6, f(ctl, "K"), 1, "K"),
        (7, f(ctl, "C"), 1, "C"),
        (8, f(ctl, "T"), 1, "T"),
        (9, f(ctl, "l0"), 2, "l0"),
        (10, f(ctl, "alpha0"), 2, "alpha0"),
        (11, x.abs(), 3, "|X|"),
        (12, f(&best, "energy_j"), 2, "E"),
    ] {
        printed(cells[i], v, d, what);
    }
    let (ml, mr) = (
        best["left"]["motor"].as_str().unwrap(),
        best["right"]["motor"].as_str().unwrap(),
    );
    assert_eq!(cells[4], format!("{ml} / {mr}"));
    let g: Vec<&str> = cells[5].split(" / ").collect();
    printed(g[0], f(&best["left"], "gear_ratio"), 1, "g_l");
    printed(g[1], f(&best["right"], "gear_ratio"), 1, "g_r");

    // The figures line.
    let line = text
        .lines()
        .find(|l| l.starts_with("Signed distance "))
        .unwrap();
    let words: Vec<&str> = line
        .split([' ', ',', ';', '(', ')'])
        .filter(|w| !w.is_empty())
        .collect();
    let after = |w: &str| {
        let i = words.iter().position(|x| *x == w).unwrap();
        words[i + 1]
    };
    printed(after("distance"), x, 6, "signed distance");
    assert!(after("distance").starts_with('-'), "{line}");
    printed(after("energy"), f(&best, "energy_j"), 6, "energy");
    printed(after("height"), f(&best, "height_m"), 4, "height");
    printed(after("cost"), f(&best, "cost"), 6, "cost");
    for (w, k) in [
        ("start", "start_step"),
        ("takeoff", "takeoff_step"),
        ("landing", "landing_step"),
        ("done", "done_step"),
    ] {
        assert_eq!(after(w), best[k].to_string(), "{line}");
    }
    assert!(
        line.contains(&format!("; {} steps", best["steps"])),
        "{line}"
    );

    // Table II: one row per side; torque limit η·Kt·I_cont·g from the motor data.
    for (nth, side) in ["left", "right"].iter().enumerate() {
        let a = &best[*side];
        let cells = table_cells(&text, "| side | motor |", nth);
        assert_eq!(cells[0], *side);
        assert_eq!(cells[1], a["motor"].as_str().unwrap());
        printed(cells[2], f(a, "gear_ratio"), 2, "gear ratio");
        assert_eq!(cells[3], a["gearbox"].as_str().unwrap());
        printed(cells[4], f(a, "mass_kg"), 3, "mass");
        printed(cells[5], f(a, "efficiency"), 3, "η");
        let limit =
            f(a, "efficiency") * tau_cont(a["motor"].as_str().unwrap()) * f(a, "gear_ratio");
        printed(cells[6], limit, 3, "torque limit");
    }
}

/// ΔX and ΔE of `fivebar report`: (new − old)/old·100 against the Nominal run, computed here
/// from each run's best.json, for every row; and the row's X, E and cost.
#[test]
fn report_changes_are_relative_to_the_nominal_run() {
    let tmp = tempfile::tempdir().unwrap();
    // The Nominal run's best jumps backward (−0.30 m), so ΔX must use |X|.
    let runs: [(&str, &[&str]); 4] = [
        (
            "nominal",
            &[
                "--case",
                "nominal",
                "--seed",
                "6",
                "--lambda-distance",
                "0.99",
            ],
        ),
        ("C", &["--case", "C"]),
        ("B", &["--case", "B"]),
        (
            "A",
            &["--case", "A", "--seed", "6", "--lambda-distance", "0.99"],
        ),
    ];
    let mut dirs = Vec::new();
    for (name, args) in runs {
        let dir = tmp.path().join(name);
        optimize(
            &dir,
            &[
                args,
                &[
                    "--restarts",
                    "none",
                    "--popsize",
                    "8",
                    "--max-generations",
                    "3",
                ][..],
            ]
            .concat(),
        );
        dirs.push(dir);
    }
    let out_md = tmp.path().join("report.md");
    let out = fivebar()
        .arg("report")
        .args(&dirs)
        .arg("--out")
        .arg(&out_md)
        .output()
        .unwrap();
    succeeded(&out);
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text, fs::read_to_string(&out_md).unwrap());
    let header: Vec<&str> = text
        .lines()
        .next()
        .unwrap()
        .trim_matches('|')
        .split('|')
        .map(str::trim)
        .collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let bests: Vec<Value> = dirs
        .iter()
        .map(|d| json_file(&d.join("best.json")))
        .collect();
    let f = |v: &Value, k: &str| v[k].as_f64().unwrap();
    let (x0, e0) = (f(&bests[0], "distance_m").abs(), f(&bests[0], "energy_j"));
    assert!(x0 > 0.1, "the nominal run must jump: {x0}");
    for (k, (dir, best)) in dirs.iter().zip(&bests).enumerate() {
        let line = text
            .lines()
            .find(|l| l.contains(&format!("| {} (seed", dir.display())))
            .unwrap_or_else(|| panic!("no row for {}: {text}", dir.display()));
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        let (x, e) = (f(best, "distance_m").abs(), f(best, "energy_j"));
        printed(cells[col("X (m)")], x, 3, "X");
        printed(cells[col("E (J)")], e, 2, "E");
        printed(cells[col("cost")], f(best, "cost"), 4, "cost");
        let pct = |cell: &str| {
            cell.strip_suffix('%')
                .unwrap_or_else(|| panic!("{cell}"))
                .to_string()
        };
        let dx = 100.0 * (x - x0) / x0;
        let de = 100.0 * (e - e0) / e0;
        printed(&pct(cells[col("ΔX")]), dx, 1, &format!("row {k} ΔX"));
        printed(&pct(cells[col("ΔE")]), de, 1, &format!("row {k} ΔE"));
        if k == 0 {
            assert_eq!((cells[col("ΔX")], cells[col("ΔE")]), ("+0.0%", "+0.0%"));
        } else {
            // Far enough from the nominal run that dividing by the new value would show.
            assert!(
                (dx - 100.0 * (x - x0) / x).abs() > 1.0,
                "row {k}: ΔX does not tell old from new"
            );
        }
    }
}
