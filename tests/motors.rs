//! The DC-motor model through the real binary (docs/motors.md): every step of a strict jump asks
//! at most its motor's supply voltage, recomputed here from the trajectory CSV and the motor
//! data sheet, independently of the clip; the nominal design's electrical energy, worked out by
//! hand from its trajectory; designs that asked too much of their motors change, the others do
//! not.

mod common;

use std::collections::HashMap;
use std::path::Path;

use common::{csv_rows, evaluate_json, fivebar, num, succeeded};

/// The motor data the test needs, from the data sheets as models/motors.toml has them:
/// (kv [rpm/V], coil resistance [Ω], rated voltage [V], continuous current [A]).
fn motor(code: &str) -> (f64, f64, f64, f64) {
    match code {
        "U8" => (100.0, 0.186, 24.0, 24.0),
        "U10" => (100.0, 0.1, 24.0, 36.0),
        "MN8014" => (100.0, 0.065, 48.0, 52.0),
        "MAD_M6C12" => motor_from_file("MAD_M6C12"),
        other => panic!("no data for {other} in this test"),
    }
}

/// A motor's data read from models/motors.toml (for the motors whose numbers the test does not
/// spell out).
fn motor_from_file(code: &str) -> (f64, f64, f64, f64) {
    let text = std::fs::read_to_string("models/motors.toml").unwrap();
    let v: toml::Value = toml::from_str(&text).unwrap();
    let m = v["motor"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["code"].as_str() == Some(code))
        .unwrap();
    let f = |k: &str| m[k].as_float().unwrap();
    (f("kv"), f("resistance"), f("rated_voltage"), f("i_cont"))
}

/// One hip as the test sees it: Kt = 60/(2π·kv), R, supply, gear ratio, efficiency.
struct Hip {
    kt: f64,
    r: f64,
    supply: f64,
    g: f64,
    eta: f64,
}

impl Hip {
    /// Motor current for the applied hip torque `tau` at hip speed `w`: the gearbox passes
    /// η of the power in the direction it flows (τ = η·g·τ_m driving, τ = g·τ_m/η driven).
    fn current(&self, tau: f64, w: f64) -> f64 {
        let tau_m = if tau * w >= 0.0 {
            tau / (self.eta * self.g)
        } else {
            self.eta * tau / self.g
        };
        tau_m / self.kt
    }

    /// Terminal voltage V = R·I + Ke·g·ω (Ke = Kt).
    fn voltage(&self, tau: f64, w: f64) -> f64 {
        self.r * self.current(tau, w) + self.kt * self.g * w
    }
}

fn hip(code: &str, g: f64, eta: f64) -> Hip {
    let (kv, r, supply, _) = motor(code);
    Hip {
        kt: 60.0 / (2.0 * std::f64::consts::PI * kv),
        r,
        supply,
        g,
        eta,
    }
}

/// The trajectory of `design` under `physics`, as rows.
fn trajectory(design: &str, physics: &str) -> Vec<HashMap<String, String>> {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("t.csv");
    let out = fivebar()
        .args(["evaluate", design, "--physics", physics, "--trajectory"])
        .arg(&csv)
        .output()
        .unwrap();
    succeeded(&out);
    csv_rows(&std::fs::read_to_string(&csv).unwrap())
}

/// The efficiency of each hip of `design` (the Stage-1 table's, as the evaluation used it).
fn efficiencies(design: &str) -> [f64; 2] {
    let dir = tempfile::tempdir().unwrap();
    let out = fivebar()
        .args(["mjcf", design, "-o"])
        .arg(dir.path())
        .output()
        .unwrap();
    succeeded(&out);
    // ctrlrange = η·Kt·I_cont·g (stage2-jump.md §4.2), so η = ctrlrange/(Kt·I_cont·g).
    let stem = Path::new(design).file_stem().unwrap().to_string_lossy();
    let xml = std::fs::read_to_string(dir.path().join(format!("{stem}.xml"))).unwrap();
    let ranges: Vec<f64> = xml
        .match_indices("ctrlrange=\"")
        .map(|(i, m)| {
            let rest = &xml[i + m.len()..];
            let v = &rest[..rest.find('"').unwrap()];
            v.split_whitespace().nth(1).unwrap().parse().unwrap()
        })
        .collect();
    let text = std::fs::read_to_string(design).unwrap();
    let d: toml::Value = toml::from_str(&text).unwrap();
    [0, 1].map(|s| {
        let a = &d["actuator"][["left", "right"][s]];
        let (kv, _, _, i) = motor(a["motor"].as_str().unwrap());
        let g = a["gear_ratio"]
            .as_float()
            .or(a["gear_ratio"].as_integer().map(|v| v as f64))
            .unwrap();
        ranges[s] / (60.0 / (2.0 * std::f64::consts::PI * kv) * i * g)
    })
}

fn hips(design: &str) -> [Hip; 2] {
    let text = std::fs::read_to_string(design).unwrap();
    let d: toml::Value = toml::from_str(&text).unwrap();
    let eta = efficiencies(design);
    [0, 1].map(|s| {
        let a = &d["actuator"][["left", "right"][s]];
        let g = a["gear_ratio"]
            .as_float()
            .or(a["gear_ratio"].as_integer().map(|v| v as f64))
            .unwrap();
        hip(a["motor"].as_str().unwrap(), g, eta[s])
    })
}

const SIDES: [&str; 2] = ["left", "right"];

/// The largest |V| over the supply of any step, recomputed from the applied torques and hip
/// speeds; every recomputed voltage also agrees with the CSV's own column.
fn worst_voltage_ratio(design: &str, physics: &str) -> f64 {
    let hips = hips(design);
    let rows = trajectory(design, physics);
    let mut worst: f64 = 0.0;
    for row in &rows {
        for (s, side) in SIDES.iter().enumerate() {
            let tau = num(row, &format!("tau_{side}_nm"));
            let w = num(row, &format!("hip_speed_{side}_radps"));
            let v = hips[s].voltage(tau, w);
            let written = num(row, &format!("voltage_{side}_v"));
            assert!(
                (v - written).abs() <= 1e-9 * v.abs().max(1.0),
                "{design} step {}: {v} V recomputed, {written} V written",
                row["step"]
            );
            worst = worst.max(v.abs() / hips[s].supply);
        }
    }
    worst
}

#[test]
fn no_strict_step_asks_more_than_the_supply_voltage() {
    // The designs whose ideal source asked beyond the supply (published B: 36.6 V of 24 V;
    // the former default optimum: 58.9 V of 24 V), and one that never did.
    for design in [
        "models/designs/published_B.toml",
        "tests/data/ideal_default_optimum.toml",
        "models/designs/nominal.toml",
    ] {
        // The clip holds |V| at the supply; 1e-9 covers the rounding of its arithmetic.
        let strict = worst_voltage_ratio(design, "strict");
        assert!(strict <= 1.0 + 1e-9, "{design}: {strict} of the supply");
        let ideal = worst_voltage_ratio(design, "strict-ideal");
        if design.contains("nominal") {
            assert!(ideal < 0.6, "{design}: {ideal}");
        } else {
            // The check finds the ideal source's excess: the test can fail. With the rotors'
            // inertia and the feet on the floor, B asks 31.1 V and the former optimum 45.2 V of
            // their 24 V.
            assert!(
                ideal > 1.25,
                "{design}: the ideal source asks {ideal} of the supply"
            );
            assert!(
                strict > 1.0 - 1e-9,
                "{design}: strict reaches the supply, {strict}"
            );
        }
    } // A design whose load turns a hip beyond no-load speed so fast that the braking its supply
      // forces exceeds what the model applies (its ctrlrange): the applied torque asks more than
      // the supply, and strict physics rejects the jump rather than report it.
    let design = "tests/data/braking_limit.toml";
    let strict = worst_voltage_ratio(design, "strict");
    assert!(strict > 1.0 + 1e-9, "{design}: {strict}");
    let v = evaluate_json(Path::new(design), &[]);
    assert_eq!(v["feasible"], serde_json::Value::Bool(false));
    let why = v["reason"].as_str().unwrap();
    assert!(
        why.starts_with("motor overdriven: the load turned the right hip"),
        "{why}"
    );
    assert_eq!(v["cost"], serde_json::json!(1e6));
}

/// The nominal design's push-off, worked out by hand from a trajectory of `design` in
/// `physics`: the electrical energy, copper loss and mechanical work, the number of push-off
/// steps, and the evaluation's JSON.
fn nominal_by_hand(design: &str, physics: &str) -> (f64, f64, usize, serde_json::Value) {
    let h = hip("U10", 6.0, 0.952);
    let rows = trajectory(design, physics);
    let json = evaluate_json(Path::new(design), &["--physics", physics]);
    // The push-off: the steps whose mechanical work counts in energy_j (stage2-jump.md §6.6):
    // pushing off (phase ground_contact), feet on the ground, base rising.
    let push_off = |r: &HashMap<String, String>| {
        r["phase"] == "ground_contact" && r["on_ground"] == "1" && num(r, "vz_mps") > 0.0
    };
    // Per step and hip, dt = 1 ms:
    //   I = τ/(η·g·Kt) while the hip drives (τ·ω ≥ 0), η·τ/(g·Kt) while it is driven;
    //   V = R·I + Kt·g·ω;  P = V·I;  the step adds dt·max(0, P) and the copper dt·I²·R;
    //   the mechanical work adds dt·max(0, τ·ω).
    let dt = 1e-3;
    let (mut e_el, mut copper, mut e_mech, mut n) = (0.0, 0.0, 0.0, 0);
    for r in rows.iter().filter(|r| push_off(r)) {
        n += 1;
        for side in SIDES {
            let tau = num(r, &format!("tau_{side}_nm"));
            let w = num(r, &format!("hip_speed_{side}_radps"));
            let i = h.current(tau, w);
            let v = h.r * i + h.kt * h.g * w;
            e_el += dt * (v * i).max(0.0);
            copper += dt * i * i * h.r;
            e_mech += dt * (tau * w).max(0.0);
        }
    }
    // The window is the mechanical energy's: the hand sum gives energy_j back.
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    assert!(rel(e_mech, num_json(&json, "energy_j")) < 1e-9, "{e_mech}");
    assert!(
        rel(e_el, num_json(&json, "electrical_energy_j")) < 1e-9,
        "{e_el}"
    );
    assert!(
        rel(copper, num_json(&json, "copper_loss_j")) < 1e-9,
        "{copper}"
    );
    (e_el, copper, n, json)
}

#[test]
fn the_nominal_electrical_energy_worked_out_by_hand() {
    // The nominal design: U10 at 6:1 on both hips, η = 0.952 (stage2-jump.md §4.3: the U10 @ 6
    // row, 0.853 kg / 0.952), Kt = 60/(2π·100) = 0.0954930 N·m/A, R = 0.1 Ω, 24 V.
    let design = "models/designs/nominal.toml";
    let eta = efficiencies(design);
    assert!(
        (eta[0] - 0.952).abs() < 1e-12 && (eta[1] - 0.952).abs() < 1e-12,
        "{eta:?}"
    );
    // First on the published trajectory (the reference physics, whose motors are reported and
    // never clip), whose push-off is the 288 iterations from the start (16) to takeoff (304)
    // (§10).
    let (e_el, copper, n, _) = nominal_by_hand(design, "reference");
    assert_eq!(n, 288);
    // In round numbers: 26.7 J of work at the hips costs 76.3 J from the supply, 51.4 J of it
    // copper loss (holding 20–36 A for 0.29 s in 0.1 Ω coils); the motor model's first estimate from
    // the same trajectory was "about 73 J" and "about 49 J", within 5 %.
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    assert!((e_el - 76.3).abs() < 0.05, "{e_el}");
    assert!((copper - 51.4).abs() < 0.05, "{copper}");
    assert!(
        rel(e_el, 73.0) < 0.05 && rel(copper, 49.0) < 0.05,
        "{e_el} {copper}"
    );
    // Then in the default strict physics (the rotors' inertia, the feet standing on the
    // floor): the push-off runs from the start to the takeoff the JSON reports, and draws a
    // little less (74.1 J, 48.7 J of copper, for 25.4 J of work).
    let (e_el, copper, n, json) = nominal_by_hand(design, "strict");
    let steps = |k: &str| json[k].as_u64().unwrap() as usize;
    // All but the first few steps of it: standing, the body first settles onto its feet
    // (vz < 0) as the controller takes over (266 of 268).
    let window = steps("takeoff_step") - steps("start_step");
    assert!(n <= window && n + 5 >= window, "{n} of {window}");
    assert!((e_el - 74.1).abs() < 0.05, "{e_el}");
    assert!((copper - 48.7).abs() < 0.05, "{copper}");
}

fn num_json(v: &serde_json::Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or_else(|| panic!("{k} in {v}"))
}

#[test]
fn designs_within_their_motors_keep_their_jump_and_the_others_change() {
    let strict = |d: &str| evaluate_json(Path::new(d), &[]);
    let ideal = |d: &str| evaluate_json(Path::new(d), &["--physics", "strict-ideal"]);
    // Nominal and C stay below their supply: their jump moves by under 1 % (by nothing at all).
    for d in [
        "models/designs/nominal.toml",
        "models/designs/published_C.toml",
    ] {
        let (a, b) = (
            num_json(&strict(d), "distance_m"),
            num_json(&ideal(d), "distance_m"),
        );
        assert!((a - b).abs() < 0.01 * b.abs(), "{d}: {a} against {b}");
    }
    // B and the former default optimum need 1.3 and 1.9 times their supply (with the rotors'
    // inertia, standing on the floor): with the motors they jump at least 10 % less far
    // (0.648 → 0.548 m and 0.757 → 0.347 m), on the voltage limit for a fifth of the push-off
    // or more (the ideal source: 22 % and 57 % of the push-off steps beyond the supply).
    for d in [
        "models/designs/published_B.toml",
        "tests/data/ideal_default_optimum.toml",
    ] {
        let (s, i) = (strict(d), ideal(d));
        let (a, b) = (num_json(&s, "distance_m"), num_json(&i, "distance_m"));
        assert!(a.abs() < 0.9 * b.abs(), "{d}: {a} against {b}");
        let share = s["voltage_limited_share"][0].as_f64().unwrap();
        assert!(share > 0.2, "{d}: {share}");
        let beyond = i["voltage_limited_share"][0].as_f64().unwrap();
        assert!(beyond > 0.2, "{d}: {beyond}");
    }
}

#[test]
fn a_current_limit_override_raises_the_torque_limit_and_a_low_supply_clips_the_jump() {
    let dir = tempfile::tempdir().unwrap();
    let nominal = std::fs::read_to_string("models/designs/nominal.toml").unwrap();
    let with = |extra: &str| {
        let text = nominal.replace(
            "[actuator.right]\n",
            &format!("[actuator.right]\n{extra}\n"),
        );
        let p = dir.path().join(format!("d{}.toml", extra.len()));
        std::fs::write(&p, text).unwrap();
        evaluate_json(&p, &[])
    };
    let base = evaluate_json(Path::new("models/designs/nominal.toml"), &[]);
    // A 12 V supply on the right hip: its 18.7 rad/s at 6:1 needs 10.7 V of back-EMF alone, so
    // the push-off runs into the supply and the jump changes.
    let low = with("supply_voltage_v = 12.0");
    assert!(low["voltage_peak_v"][1].as_f64().unwrap() <= 12.0 * (1.0 + 1e-9));
    assert!(low["voltage_limited_share"][1].as_f64().unwrap() > 0.0);
    assert_ne!(low["distance_m"], base["distance_m"]);
    // 50 A instead of the continuous 36 A: the right hip, at its limit for most of the push-off,
    // may now push harder (τmax follows, Kt·50·6), and the peak current exceeds 36 A.
    let peak = with("current_limit_a = 50.0");
    assert!(peak["current_peak_a"][1].as_f64().unwrap() > 36.5, "{peak}");
    assert!(peak["current_peak_a"][1].as_f64().unwrap() <= 50.0 * (1.0 + 1e-9));
    // Bad values are refused in one line naming the key.
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        nominal.replace(
            "[actuator.left]\n",
            "[actuator.left]\nresistance_ohm = -1\n",
        ),
    )
    .unwrap();
    let out = fivebar().arg("evaluate").arg(&bad).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("actuator.left.resistance_ohm"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
}

/// `--energy electrical` puts the electrical energy into the cost (the spec's formula with E the
/// electrical energy) for `evaluate` and `batch` alike; the default counts the mechanical work.
#[test]
fn the_energy_option_chooses_the_cost_s_energy() {
    let design = Path::new("models/designs/published_B.toml");
    let mech = evaluate_json(design, &[]);
    let el = evaluate_json(design, &["--energy", "electrical"]);
    let (d, e, e_el) = (
        num_json(&mech, "distance_m"),
        num_json(&mech, "energy_j"),
        num_json(&mech, "electrical_energy_j"),
    );
    // Both figures are reported either way; only the cost changes.
    for k in [
        "distance_m",
        "energy_j",
        "electrical_energy_j",
        "copper_loss_j",
    ] {
        assert_eq!(mech[k], el[k], "{k}");
    }
    assert!(e_el > e, "{e_el} against {e}");
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
    assert!(close(
        num_json(&mech, "cost"),
        common::spec_cost(0.55, d, e)
    ));
    assert!(close(
        num_json(&el, "cost"),
        common::spec_cost(0.55, d, e_el)
    ));

    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("b.csv");
    let out = fivebar()
        .args(["batch", "--quiet", "--energy", "electrical", "--out"])
        .arg(&csv)
        .arg(design)
        .output()
        .unwrap();
    succeeded(&out);
    let rows = csv_rows(&std::fs::read_to_string(&csv).unwrap());
    assert_eq!(num(&rows[0], "cost"), num_json(&el, "cost"));
}
