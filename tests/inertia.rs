//! The hips' reflected inertia through the real binary: the armature `fivebar mjcf` writes is
//! the Stage-1 row's (`fivebar actuators`), the energy an evaluation says the rotors keep at
//! takeoff is ½·J·ω² of its own trajectory's hip speeds, the overrides change the armature as
//! documented, and bad overrides are refused naming the key (docs/motors.md).

mod common;

use std::collections::HashMap;
use std::fs;
use std::path::Path;

use common::{actuator_table, csv_rows, evaluate_json, fivebar, num, refused, succeeded, write};

type Row = HashMap<String, String>;

/// The table row of `motor` at target ratio `target`.
fn row<'a>(table: &'a [Row], motor: &str, target: f64) -> &'a Row {
    table
        .iter()
        .find(|r| r["motor"] == motor && (num(r, "target_ratio") - target).abs() < 1e-9)
        .unwrap_or_else(|| panic!("{motor} @ {target} in the table"))
}

/// The `armature` of each hip in the MJCF that `fivebar mjcf` writes for `design` (`None`: the
/// attribute is absent).
fn armatures(dir: &Path, design: &Path, physics: &str) -> [Option<f64>; 2] {
    let out_dir = dir.join(format!("mjcf-{physics}"));
    let out = fivebar()
        .args(["mjcf", "--physics", physics, "-o"])
        .arg(&out_dir)
        .arg(design)
        .output()
        .unwrap();
    succeeded(&out);
    let stem = design.file_stem().unwrap().to_string_lossy();
    let xml = fs::read_to_string(out_dir.join(format!("{stem}.xml"))).unwrap();
    ["hip_left", "hip_right"].map(|hip| {
        let at = xml.find(&format!("name=\"{hip}\"")).unwrap();
        let line = &xml[at..at + xml[at..].find('>').unwrap()];
        line.find("armature=\"").map(|i| {
            let rest = &line[i + 10..];
            rest[..rest.find('"').unwrap()].parse().unwrap()
        })
    })
}

#[test]
fn the_armature_is_the_stage1_rows_and_the_rotor_energy_is_half_j_omega_squared() {
    let tmp = tempfile::tempdir().unwrap();
    let table = actuator_table(tmp.path());
    // The former default optimum: MAD M6C12 at 4.6 (SSPG) and at 22.8 (WPG).
    let design = Path::new("tests/data/former_default_optimum.toml");
    let want = [
        num(row(&table, "MAD_M6C12", 4.6), "reflected_inertia_kgm2"),
        num(row(&table, "MAD_M6C12", 22.8), "reflected_inertia_kgm2"),
    ];
    // The row's total is its rotor's J·t² plus its gears.
    for (t, r) in [
        (4.6, row(&table, "MAD_M6C12", 4.6)),
        (22.8, row(&table, "MAD_M6C12", 22.8)),
    ] {
        let j = num(r, "rotor_inertia_kgm2");
        assert!((num(r, "rotor_reflected_kgm2") - j * t * t).abs() <= 1e-15);
        let sum = num(r, "rotor_reflected_kgm2") + num(r, "gearbox_reflected_kgm2");
        assert!((num(r, "reflected_inertia_kgm2") - sum).abs() <= 1e-15);
    }
    assert_eq!(armatures(tmp.path(), design, "strict"), want.map(Some));
    assert_eq!(
        armatures(tmp.path(), design, "strict-ideal"),
        want.map(Some)
    );
    assert_eq!(armatures(tmp.path(), design, "reference"), [None, None]);

    // The trajectory's hip speeds at the takeoff step give the reported rotor energy.
    let csv = tmp.path().join("t.csv");
    let out = fivebar()
        .arg("evaluate")
        .arg(design)
        .arg("--trajectory")
        .arg(&csv)
        .output()
        .unwrap();
    succeeded(&out);
    let rows = csv_rows(&fs::read_to_string(&csv).unwrap());
    let v = evaluate_json(design, &[]);
    let takeoff = v["takeoff_step"].as_u64().unwrap();
    let at = rows
        .iter()
        .find(|r| num(r, "step") as u64 == takeoff)
        .unwrap();
    for (k, side) in ["left", "right"].iter().enumerate() {
        let w = num(at, &format!("hip_speed_{side}_radps"));
        let e = 0.5 * want[k] * w * w;
        let reported = v["rotor_energy_takeoff_j"][k].as_f64().unwrap();
        assert!(
            (e - reported).abs() <= 1e-12 * e.max(1e-9),
            "{side}: {e} recomputed, {reported} reported"
        );
        assert_eq!(v["reflected_inertia_kgm2"][k].as_f64(), Some(want[k]));
    }
    // The right hip keeps more than 5 J (8.8 J of a 27.4 J push-off): the 22.8:1 rotor turns
    // at more than 70 % of its no-load speed (77 %).
    let right = v["rotor_energy_takeoff_j"][1].as_f64().unwrap();
    assert!(right > 5.0, "{right}");
    let share = v["motor_speed_share"][1].as_f64().unwrap();
    assert!(share > 0.7 && share <= 1.0, "{share}");
}

#[test]
fn the_overrides_set_the_rotor_or_the_whole_armature() {
    let tmp = tempfile::tempdir().unwrap();
    let table = actuator_table(tmp.path());
    let u10 = row(&table, "U10", 6.0);
    let (rotor, gears) = (
        num(u10, "rotor_inertia_kgm2"),
        num(u10, "gearbox_reflected_kgm2"),
    );
    let nominal = fs::read_to_string("models/designs/nominal.toml").unwrap();
    let with = |name: &str, left: &str| {
        write(
            tmp.path(),
            name,
            &nominal.replacen(
                "gear_ratio = 6.0\n",
                &format!("gear_ratio = 6.0\n{left}\n"),
                1,
            ),
        )
    };
    // Twice the rotor: 2·J·6² plus the same gears, on the left hip only.
    let twice = with(
        "twice.toml",
        &format!("rotor_inertia_kgm2 = {}", 2.0 * rotor),
    );
    let [l, r] = armatures(tmp.path(), &twice, "strict");
    assert!((l.unwrap() - (2.0 * rotor * 36.0 + gears)).abs() <= 1e-15);
    assert_eq!(r, Some(num(u10, "reflected_inertia_kgm2")));
    // The whole armature, and 0 for none.
    let whole = with("whole.toml", "reflected_inertia_kgm2 = 0.01");
    assert_eq!(armatures(tmp.path(), &whole, "strict")[0], Some(0.01));
    let none = with("none.toml", "reflected_inertia_kgm2 = 0");
    assert_eq!(armatures(tmp.path(), &none, "strict")[0], None);
    // A batch CSV row gives the same as the design file.
    let csv = write(
        tmp.path(),
        "d.csv",
        &format!(
            "l1,l2,l3,z0,K,C,T,l0,alpha0,left.motor,left.gear_ratio,left.rotor_inertia_kgm2,right.motor,right.gear_ratio\n\
             0.297,0.302,0.125,0.3000163232768618,197.4,7.7,11.0,4.200087274579142,1.5033841106897363,U10,6.0,{},U10,6.0\n",
            2.0 * rotor
        ),
    );
    let out = fivebar()
        .args(["batch", "--quiet"])
        .arg(&csv)
        .output()
        .unwrap();
    succeeded(&out);
    let rows = csv_rows(&String::from_utf8(out.stdout).unwrap());
    let file = evaluate_json(&twice, &[]);
    assert_eq!(
        num(&rows[0], "reflected_inertia_kgm2_left"),
        file["reflected_inertia_kgm2"][0].as_f64().unwrap()
    );
    assert_eq!(
        num(&rows[0], "distance_m"),
        file["distance_m"].as_f64().unwrap()
    );
    // Twice the rotors on both hips shorten the nominal jump (0.654 → 0.634 m; the left hip
    // alone, which hardly turns, changes it by 2 mm).
    let both = write(
        tmp.path(),
        "both.toml",
        &nominal.replace(
            "gear_ratio = 6.0\n",
            &format!("gear_ratio = 6.0\nrotor_inertia_kgm2 = {}\n", 2.0 * rotor),
        ),
    );
    let nominal_x = evaluate_json(Path::new("models/designs/nominal.toml"), &[])["distance_m"]
        .as_f64()
        .unwrap();
    let both_x = evaluate_json(&both, &[])["distance_m"].as_f64().unwrap();
    assert!(both_x < nominal_x - 0.01, "{both_x} against {nominal_x}");
}

#[test]
fn bad_inertia_overrides_are_refused_naming_the_key() {
    let tmp = tempfile::tempdir().unwrap();
    let nominal = fs::read_to_string("models/designs/nominal.toml").unwrap();
    for (line, needle) in [
        (
            "rotor_inertia_kgm2 = -1e-4",
            "actuator.left.rotor_inertia_kgm2 = -0.0001 must not be negative",
        ),
        (
            "reflected_inertia_kgm2 = nan",
            "actuator.left.reflected_inertia_kgm2 = NaN is not a finite number",
        ),
        ("reflected_inertia_kgm2 = \"big\"", "reflected_inertia_kgm2"),
    ] {
        let d = write(
            tmp.path(),
            "bad.toml",
            &nominal.replacen(
                "gear_ratio = 6.0\n",
                &format!("gear_ratio = 6.0\n{line}\n"),
                1,
            ),
        );
        let out = fivebar().args(["evaluate"]).arg(&d).output().unwrap();
        let msg = refused(&out, needle);
        assert_eq!(msg.lines().count(), 1, "{msg}");
    }
}
