//! The physics audit through the real binary: the published designs pass strict physics, non-
//! physical designs found by fivebar's own searches are rejected with a reason naming the
//! failing figure, and reference physics rejects nothing. The audit's own verdicts on the
//! fixtures are taken on the reference's simulation, the physics the fixtures were found in
//! ([`judged_reference`]: the library's episode without variation, judged as strict physics
//! judges). Strict physics adds the motors (tests/motors.rs), the rotors' inertia
//! (docs/motors.md) and the feet standing on the floor (docs/audit.md).

mod common;

use std::fs;
use std::path::Path;

use common::{fivebar, succeeded};
use fivebar::actuators::{ActuatorTable, Selection, Variant};
use fivebar::sim::audit::Physics;
use fivebar::sim::built::ModelVariation;
use fivebar::sim::cost::CostWeights;
use fivebar::sim::{Evaluation, Scoring};
use serde_json::Value;

fn eval(design: &str, extra: &[&str]) -> Value {
    let out = fivebar()
        .args(["evaluate", "--json", design])
        .args(extra)
        .output()
        .unwrap();
    succeeded(&out);
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The audit's verdict on the reference's own simulation of the design file `design` (the
/// reference's model, its ideal source and its feet inside the floor), scored as `physics`
/// scores (λ1 = 0.55): the jump the reference simulates, judged.
fn judged_reference(design: &str, physics: Physics) -> Evaluation {
    let table = ActuatorTable::build(Selection::Reference, Variant::Reference).unwrap();
    let d = fivebar::design::load(Path::new(design), &table).unwrap();
    let r = fivebar::sim::simulate("d", &d, &ModelVariation::REFERENCE, None).unwrap();
    Evaluation::from_episode(&r, &Scoring::new(CostWeights::default(), physics))
}

/// A copy of the design file `design` whose hips carry no reflected inertia, in `dir`.
fn bare(dir: &Path, design: &str) -> String {
    let text = fs::read_to_string(design).unwrap();
    let text = text
        .replace(
            "[actuator.left]\n",
            "[actuator.left]\nreflected_inertia_kgm2 = 0\n",
        )
        .replace(
            "[actuator.right]\n",
            "[actuator.right]\nreflected_inertia_kgm2 = 0\n",
        );
    let name = Path::new(design).file_name().unwrap();
    let path = dir.join(name);
    fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

fn f(v: &Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or_else(|| panic!("{k} in {v}"))
}

/// The published figures (reference repository, `Opt_design_control_parameters`): signed
/// distance and energy. A's own distance is printed as 0.4706677; this port gives −0.4706690.
const PUBLISHED: [(&str, f64, f64); 4] = [
    (
        "models/designs/nominal.toml",
        0.7260280614986402,
        26.702616521381785,
    ),
    (
        "models/designs/published_A.toml",
        -0.4706677399127227,
        17.400122494339502,
    ),
    (
        "models/designs/published_B.toml",
        -0.9698050105914764,
        22.491406267767708,
    ),
    (
        "models/designs/published_C.toml",
        1.030101685175581,
        22.492920432322222,
    ),
];

#[test]
fn the_audit_object_has_exactly_the_documented_keys() {
    let v = eval("models/designs/nominal.toml", &[]);
    let mut keys: Vec<&str> = v["audit"]
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    keys.sort_unstable();
    assert_eq!(
        keys,
        [
            "ballistic_error_m",
            "com_accel_x_mps2",
            "com_accel_z_mps2",
            "energy_balance_j",
            "energy_total_j",
            "flight_rise_m",
            "flight_time_s",
            "ground_distance_m",
            "hold_flip_share",
            "loop_gap_max_m",
            "pushoff_work_j"
        ]
    );
    // --audit timestep adds the re-simulation, and only it.
    let v = eval("models/designs/nominal.toml", &["--audit", "timestep"]);
    assert!(v["audit"]["timestep"].is_object(), "{v}");
    assert_eq!(v["audit"].as_object().unwrap().len(), 12);
}

#[test]
fn published_nominal_b_and_c_pass_strict_physics_with_their_published_figures() {
    let dir = tempfile::tempdir().unwrap();
    for (design, x, e) in [PUBLISHED[0], PUBLISHED[2], PUBLISHED[3]] {
        let reference = eval(design, &["--physics", "reference", "--audit", "timestep"]);
        assert!((f(&reference, "distance_m") - x).abs() < 1e-6, "{design}");
        assert!((f(&reference, "energy_j") - e).abs() < 1e-5, "{design}");
        // The audit passes the reference's own jump, figures unchanged.
        let judged = judged_reference(design, Physics::StrictIdeal);
        assert!(judged.feasible, "{design}: {}", judged.reason);
        assert_eq!(judged.jump.distance_m, f(&reference, "distance_m"));
        // A free flight accelerates at g: −9.81 m/s² less the slides' damping (≤ 0.1 m/s²).
        let a = &reference["audit"];
        assert!(
            (f(a, "com_accel_z_mps2") + 9.81).abs() < 0.05,
            "{design}: {a}"
        );
        assert!(f(a, "com_accel_x_mps2").abs() < 0.1, "{design}: {a}");
        // The quarter-step jump agrees within 1 cm (the spec: the nominal converges, 0.726).
        assert!(
            f(&a["timestep"], "distance_change_m").abs() < 0.01,
            "{design}: {a}"
        );
        // The hips cannot do less work over the whole episode than over the push-off.
        assert!(
            f(a, "energy_total_j") >= f(&reference, "energy_j"),
            "{design}"
        );
        // Standing on the floor (strict-ideal without the rotors' inertia), nothing but the
        // hips powers the push-off and the three jump shorter than on the reference's overlap:
        // 0.726 → 0.680, −0.970 → −0.787 and 1.030 → 0.836 m.
        let standing = eval(
            &bare(dir.path(), design),
            &["--physics", "strict-ideal", "--audit", "timestep"],
        );
        assert_eq!(standing["feasible"], Value::Bool(true), "{design}");
        let s = f(&standing, "distance_m");
        assert!(s.abs() < x.abs() && s * x > 0.0, "{design}: {s}");
        // With their rotors' and gears' inertia the three still jump, physically, and nominal
        // and C (low ratios) lose less than 10 % of that distance: 0.680 → 0.654 m (3.8 %) and
        // 0.836 → 0.792 m (5.2 %). B's U8 at 21.4:1 loses 17.7 %: −0.787 → −0.648 m.
        let inert = eval(
            design,
            &["--physics", "strict-ideal", "--audit", "timestep"],
        );
        assert_eq!(inert["feasible"], Value::Bool(true), "{design}: {inert}");
        let loss = 1.0 - f(&inert, "distance_m") / s;
        let most = if design.contains("_B") { 0.2 } else { 0.1 };
        assert!(loss > 0.0 && loss < most, "{design}: loses {loss}");
        // The quarter step agrees within 2 cm.
        let a = &inert["audit"];
        assert!(
            (f(a, "com_accel_z_mps2") + 9.81).abs() < 0.05,
            "{design}: {a}"
        );
        assert!(
            f(&a["timestep"], "distance_change_m").abs() < 0.02,
            "{design}: {a}"
        );
    }
    // Nominal and C ask less than their motors' supply at every step: with the motors, strict
    // physics is the ideal source's simulation bit for bit.
    for (design, _, _) in [PUBLISHED[0], PUBLISHED[3]] {
        let motors = eval(design, &["--audit", "timestep"]);
        let ideal = eval(
            design,
            &["--physics", "strict-ideal", "--audit", "timestep"],
        );
        assert_eq!(motors, ideal, "{design}");
    }
}

#[test]
fn published_a_floats_in_flight_and_strict_physics_rejects_it() {
    let (design, x, e) = PUBLISHED[1];
    let reference = eval(design, &["--physics", "reference"]);
    assert_eq!(reference["feasible"], Value::Bool(true));
    assert!((f(&reference, "distance_m") - x).abs() < 2e-6);
    assert!((f(&reference, "energy_j") - e).abs() < 1e-5);
    // Its in-air hold chatters: the COM falls at about −9.33 m/s², 0.48 off g.
    let z = f(&reference["audit"], "com_accel_z_mps2");
    assert!((z + 9.33).abs() < 0.01, "{z}");
    for physics in [Physics::StrictIdeal, Physics::Strict] {
        let judged = judged_reference(design, physics);
        assert!(!judged.feasible, "{physics:?}");
        assert_eq!(judged.cost, 1e6);
        assert!(
            judged.reason.starts_with("non-physical: COM z'' -9.33"),
            "{physics:?}: {}",
            judged.reason
        );
        // Figures are still reported.
        assert_eq!(judged.jump.distance_m, f(&reference, "distance_m"));
    }
    // Standing on the floor, its push-off does not lift it: the reference's A jumps on the
    // floor's push out of the overlap.
    for physics in ["strict-ideal", "strict"] {
        let strict = eval(design, &["--physics", physics]);
        assert_eq!(strict["feasible"], Value::Bool(false), "{physics}");
        let rise = f(&strict["audit"], "flight_rise_m");
        assert!(rise < 0.001, "{physics}: {rise}");
        let reason = strict["reason"].as_str().unwrap();
        assert!(
            reason.starts_with("jump height 0.000"),
            "{physics}: {reason}"
        );
    }
}

/// (design file, the start of the strict reason in the reference's simulation, reference
/// distance at least [m], the start of the reason in the default strict physics, "" where
/// what is left there is a physical jump).
const ARTEFACTS: [(&str, &str, f64, &str); 5] = [
    (
        "tests/data/artefact_float.toml",
        "non-physical: COM z'' -1.11",
        3.0,
        "not a jump: the COM rises 0.0091 m",
    ),
    (
        "tests/data/artefact_ballistic.toml",
        "non-physical: COM lands 1.25",
        9.0,
        "",
    ),
    (
        "tests/data/artefact_hop.toml",
        "non-physical: the push-off gains 0.25 J",
        0.15,
        "jump height -0.0000 m is below 0.01 m",
    ),
    (
        "tests/data/ground_shuffle.toml",
        "not a jump: the COM rises 0.0000 m",
        0.35,
        "jump height 0.0063 m is below 0.01 m",
    ),
    (
        "tests/data/uncounted_pushoff.toml",
        "energy not counted: the published energy misses more than",
        0.24,
        "jump height -0.0000 m is below 0.01 m",
    ),
];

#[test]
fn artefacts_found_by_fivebars_own_searches_are_rejected_naming_the_figure() {
    for (design, reason, far, default_reason) in ARTEFACTS {
        let reference = eval(design, &["--physics", "reference"]);
        assert_eq!(reference["feasible"], Value::Bool(true), "{design}");
        assert!(f(&reference, "distance_m").abs() > far, "{design}");
        let judged = judged_reference(design, Physics::StrictIdeal);
        assert!(!judged.feasible, "{design}");
        assert_eq!(judged.cost, 1e6, "{design}");
        assert!(
            judged.reason.starts_with(reason),
            "{design}: {}",
            judged.reason
        );
        assert_eq!(
            judged.jump.distance_m,
            f(&reference, "distance_m"),
            "{design}"
        );
        assert_eq!(judged.jump.energy_j, f(&reference, "energy_j"), "{design}");
        assert_eq!(judged.jump.height_m, f(&reference, "height_m"), "{design}");
        // In the default strict physics (motors, rotors' inertia, the feet standing on the
        // floor) the artefact is gone: its hips asked for far more than their motors' supply
        // (the ballistic one 296 V of 48 V), the inertia damps the in-air hold, and no floor
        // overlap pushes. Either the jump is rejected for what is left of it, or what is left
        // is a physical jump, far shorter, with its push-off's energy counted.
        let motors = eval(design, &[]);
        if default_reason.is_empty() {
            assert_eq!(motors["feasible"], Value::Bool(true), "{design}: {motors}");
            let (m, r) = (f(&motors, "distance_m"), f(&reference, "distance_m"));
            assert!(m.abs() < r.abs(), "{design}: {m} against {r}");
            let work = f(&motors["audit"], "pushoff_work_j");
            assert!(f(&motors, "energy_j") >= 0.9 * work, "{design}: {motors}");
        } else {
            assert_eq!(motors["feasible"], Value::Bool(false), "{design}");
            let why = motors["reason"].as_str().unwrap();
            assert!(why.starts_with(default_reason), "{design}: {why}");
            assert_eq!(f(&motors, "cost"), 1e6, "{design}");
        }
    }
    // The ballistic artefact's 9.3 m shrink to under a metre.
    let m = eval(ARTEFACTS[1].0, &[]);
    assert!(f(&m, "distance_m").abs() < 1.0, "{m}");
}

#[test]
fn the_floating_jump_is_a_time_step_artefact() {
    // At a quarter of the time step the 3.2 m "jump" is under 0.3 m (an earlier floating design
    // went 0.20 m), and the flight falls at close to g.
    let v = eval(
        ARTEFACTS[0].0,
        &["--physics", "reference", "--audit", "timestep"],
    );
    let ts = &v["audit"]["timestep"];
    assert!(f(ts, "distance_m").abs() < 0.3, "{ts}");
    assert!(f(ts, "com_accel_z_mps2") < -9.0, "{ts}");
}

#[test]
fn batch_writes_the_audit_columns_and_applies_the_physics_mode() {
    let dir = tempfile::tempdir().unwrap();
    let designs = ["models/designs/nominal.toml", ARTEFACTS[0].0];
    let run = |physics: &str| {
        let out_csv = dir.path().join(format!("{physics}.csv"));
        let out = fivebar()
            .args(["batch", "--quiet", "--physics", physics, "--out"])
            .arg(&out_csv)
            .args(designs)
            .output()
            .unwrap();
        succeeded(&out);
        let mut r = csv::Reader::from_path(&out_csv).unwrap();
        let header = r.headers().unwrap().clone();
        let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
        (header, rows)
    };
    let (header, strict) = run("strict");
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for k in [
        "com_accel_x_mps2",
        "com_accel_z_mps2",
        "ballistic_error_m",
        "loop_gap_max_m",
        "energy_balance_j",
        "energy_total_j",
    ] {
        col(k);
    }
    assert_eq!(&strict[0][col("feasible")], "true");
    assert_eq!(&strict[1][col("feasible")], "false");
    assert!(strict[1][col("reason")].starts_with("not a jump: the COM rises"));
    let (_, reference) = run("reference");
    assert_eq!(&reference[1][col("feasible")], "true");
    // The reference's figures are the published ones (the nominal: stage2-jump.md).
    let x: f64 = reference[0][col("distance_m")].parse().unwrap();
    assert!((x - 0.7260280614986402).abs() < 1e-12, "{x}");
    let (_, ideal) = run("strict-ideal");
    assert_eq!(&ideal[1][col("feasible")], "false");
    // The nominal's motors are never at their limits: strict is the ideal source's jump, and
    // both stand on the floor, unlike the reference.
    assert_eq!(strict[0], ideal[0]);
    assert_ne!(
        strict[0][col("distance_m")],
        reference[0][col("distance_m")]
    );
}

#[test]
fn the_animation_is_a_gif_with_one_frame_per_20_ms() {
    let dir = tempfile::tempdir().unwrap();
    let gif = dir.path().join("jump.gif");
    let out = fivebar()
        // The reference physics, whose steps stage2-jump.md gives (590).
        .args([
            "evaluate",
            "models/designs/nominal.toml",
            "--physics",
            "reference",
        ])
        .arg("--animate")
        .arg(&gif)
        .output()
        .unwrap();
    succeeded(&out);
    let bytes = fs::read(&gif).unwrap();
    assert_eq!(&bytes[..6], b"GIF89a");
    // 590 steps: the 589 records after the first, one frame every 20 and the last: 31 frames.
    let decoder = image::codecs::gif::GifDecoder::new(std::io::Cursor::new(&bytes)).unwrap();
    let frames = image::AnimationDecoder::into_frames(decoder)
        .collect_frames()
        .unwrap();
    assert_eq!(frames.len(), 31);
    assert_eq!(frames[0].delay().numer_denom_ms(), (20, 1));
}

#[test]
fn emitted_models_hold_the_start_keyframe() {
    let dir = tempfile::tempdir().unwrap();
    let out = fivebar()
        .args(["mjcf", "models/designs/nominal.toml", "-o"])
        .arg(dir.path())
        .output()
        .unwrap();
    succeeded(&out);
    let m =
        fivebar::mujoco::Model::from_mjb_bytes(&fs::read(dir.path().join("nominal.mjb")).unwrap())
            .unwrap();
    assert_eq!(m.nkey(), 1);
    // stage2-jump.md §5.5: the nominal start pose.
    let want = [
        0.0,
        0.0,
        -2.413223006306,
        2.06758349012737,
        -0.728369647283794,
        -2.06758349012737,
    ];
    for (got, want) in m.key_qpos(0).iter().zip(want) {
        assert!((got - want).abs() < 1e-12);
    }
    let xml = fs::read_to_string(dir.path().join("nominal.xml")).unwrap();
    assert!(xml.contains("<key name=\"start\""), "{xml}");
    assert!(Path::new(&dir.path().join("nominal.xml")).is_file());
}

/// The rows of a CSV file as (header, records).
fn read_csv(path: &Path) -> (csv::StringRecord, Vec<csv::StringRecord>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().clone();
    (header, r.records().map(Result::unwrap).collect())
}

/// Every column of `golden` is in `got` with the same text in every row (`got` may have more
/// columns: the audit's).
fn same_columns(golden: &Path, got: &Path) {
    let (gh, grows) = read_csv(golden);
    let (h, rows) = read_csv(got);
    assert_eq!(grows.len(), rows.len(), "{}", got.display());
    for (k, name) in gh.iter().enumerate() {
        let c = h
            .iter()
            .position(|x| x == name)
            .unwrap_or_else(|| panic!("no {name}"));
        for (i, (g, r)) in grows.iter().zip(&rows).enumerate() {
            assert_eq!(&g[k], &r[c], "row {i}, column {name}");
        }
    }
}

/// The golden files were written by fivebar before the audit existed (commit 8ac6a77):
/// reference physics must reproduce them bit for bit.
#[test]
fn reference_physics_reproduces_the_results_from_before_the_audit() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let out = fivebar()
        .args([
            "optimize",
            "--quiet",
            "--physics",
            "reference",
            "--seed",
            "5",
        ])
        .args([
            "--restarts",
            "none",
            "--popsize",
            "8",
            "--max-generations",
            "3",
            "--out",
        ])
        .arg(&run)
        .output()
        .unwrap();
    succeeded(&out);
    same_columns(
        Path::new("tests/golden/reference_optimize_seed5_3gen.csv"),
        &run.join("samples.csv"),
    );
    let batch = dir.path().join("batch.csv");
    let out = fivebar()
        .args(["batch", "--quiet", "--physics", "reference", "--out"])
        .arg(&batch)
        .arg("tests/data/random40.csv")
        .output()
        .unwrap();
    succeeded(&out);
    same_columns(
        Path::new("tests/golden/reference_batch_random40.csv"),
        &batch,
    );
}

/// The flight figures against the trajectory the same episode writes: the ground shuffle's
/// body falls along the floor and leaves it for four steps while still falling, and the
/// nominal design's COM rises as a ballistic flight from its takeoff speed.
#[test]
fn the_flight_rise_is_the_coms_rise_in_the_air_and_a_shuffle_has_none() {
    let tmp = tempfile::tempdir().unwrap();
    let traj = |design: &str, name: &str| {
        let path = tmp.path().join(name);
        let out = fivebar()
            // The reference's simulation, which the shuffle was found in.
            .args(["evaluate", "--json", "--physics", "reference", design])
            .arg("--trajectory")
            .arg(&path)
            .output()
            .unwrap();
        succeeded(&out);
        let v: Value = serde_json::from_slice(&out.stdout).unwrap();
        (v, common::csv_rows(&fs::read_to_string(path).unwrap()))
    };
    let (shuffle, rows) = traj("tests/data/ground_shuffle.toml", "shuffle.csv");
    let air: Vec<_> = rows.iter().filter(|r| r["phase"] == "air").collect();
    assert!(air.len() <= 5, "{} air rows", air.len());
    let takeoff = f(&shuffle, "takeoff_step") as usize;
    assert!(takeoff > 800, "{shuffle}");
    let z = |r: &std::collections::HashMap<String, String>| common::num(r, "com_z_m");
    // The COM is lower at every step of the air phase than where it left the floor.
    let z_takeoff = z(air[0]);
    assert!(air.iter().all(|r| z(r) <= z_takeoff), "{air:?}");
    assert_eq!(shuffle["audit"]["flight_rise_m"], Value::from(0.0));
    let judged = judged_reference("tests/data/ground_shuffle.toml", Physics::StrictIdeal);
    assert!(judged.reason.starts_with("not a jump"), "{}", judged.reason);

    let (nominal, rows) = traj("models/designs/nominal.toml", "nominal.csv");
    assert!(judged_reference("models/designs/nominal.toml", Physics::StrictIdeal).feasible);
    let air: Vec<_> = rows.iter().filter(|r| r["phase"] == "air").collect();
    let apex = air.iter().map(|r| z(r)).fold(f64::MIN, f64::max);
    let rise = f(&nominal["audit"], "flight_rise_m");
    // The flight starts when the last foot lets go, a few steps after the declared takeoff: the
    // rise is at most the apex over the takeoff row, and within 2 cm of it.
    let over_takeoff = apex - z(air[0]);
    assert!(rise <= over_takeoff + 1e-9, "{rise} {over_takeoff}");
    assert!(over_takeoff - rise < 0.02, "{rise} {over_takeoff}");
    // A ballistic flight of time T that lands at its takeoff height rises g·T²/8; one that
    // lands lower (the legs fold back to the start pose in the air) rises less.
    let t = f(&nominal["audit"], "flight_time_s");
    assert!(t > 0.2, "{t}");
    assert!(rise > 0.02 && rise < 9.81 * t * t / 8.0, "{rise} {t}");
}
