//! Generated bad input never panics: design files, designs-CSV rows, sweep files and checkpoints
//! with NaN, ±inf, huge numbers, wrong types, missing and unknown keys, ragged rows and broken
//! text. Each gets one of the documented outcomes: a parsed value or an error with a message (a
//! design that parses is resolved and simulated: an evaluation, feasible or with its reason).
//! 10 000 inputs per kind (`PROPTEST_CASES` overrides), from proptest's fixed seed by default.

mod common;

use std::path::Path;
use std::sync::Arc;

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

use fivebar::actuators::ActuatorTable;
use fivebar::design::Design;
use fivebar::sim::cost::CostWeights;
use fivebar::sim::Scoring;
use fivebar::sweep::file::Sweep;

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10_000)
}

fn runner() -> TestRunner {
    TestRunner::new(Config {
        cases: cases(),
        failure_persistence: None,
        ..Config::default()
    })
}

fn table() -> Arc<ActuatorTable> {
    fivebar::mujoco::init().expect("MuJoCo loads");
    let (table, _) = ActuatorTable::load_or_build(
        std::path::Path::new(fivebar::actuators::DEFAULT_CACHE_DIR),
        fivebar::actuators::Selection::Reference,
        fivebar::actuators::Variant::Reference,
    )
    .expect("the Stage-1 table");
    Arc::new(table)
}

/// TOML value texts a user may write anywhere.
fn toml_value() -> impl Strategy<Value = String> {
    prop_oneof![
        (-1.0f64..2.0).prop_map(|v| format!("{v:?}")),
        (0.0f64..1000.0).prop_map(|v| format!("{v:?}")),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("1e308".to_string()),
        Just("-0.0".to_string()),
        any::<i64>().prop_map(|v| v.to_string()),
        Just("99999999999999999999".to_string()),
        prop_oneof![
            Just("U8"),
            Just("U99"),
            Just("MAD_M6C12"),
            Just(""),
            Just("ideal")
        ]
        .prop_map(|s| format!("\"{s}\"")),
        Just("true".to_string()),
        Just("[1, 2]".to_string()),
        Just("{ a = 1 }".to_string()),
        "[a-z0-9 .=\"\\[\\]-]{0,8}",
    ]
}

const KEYS: [(&str, &str, &str); 14] = [
    ("legs", "l1", "0.297"),
    ("legs", "l2", "0.302"),
    ("legs", "l3", "0.125"),
    ("legs", "z0", "0.32"),
    ("controller", "K", "300.0"),
    ("controller", "C", "5.0"),
    ("controller", "T", "20.0"),
    ("controller", "l0", "0.9"),
    ("controller", "alpha0", "1.2"),
    ("actuator.left", "motor", "\"U10\""),
    ("actuator.left", "gear_ratio", "6.0"),
    ("actuator.right", "motor", "\"U10\""),
    ("actuator.right", "gear_ratio", "6.0"),
    ("actuator.right", "rotor_inertia_kgm2", "1e-4"),
];

/// A design file: the nominal one with some values replaced, some keys left out, an unknown key
/// added, or broken text.
fn design_text() -> impl Strategy<Value = String> {
    let edits = proptest::collection::vec((0..KEYS.len(), 0..4u8, toml_value()), 1..4);
    (edits, any::<bool>(), 0usize..400).prop_map(|(edits, truncate, cut)| {
        let mut text = String::new();
        let mut section = "";
        for (k, (sec, key, v)) in KEYS.iter().enumerate() {
            if *sec != section {
                text.push_str(&format!("[{sec}]\n"));
                section = sec;
            }
            match edits.iter().find(|e| e.0 == k) {
                Some((_, 0, _)) => {} // left out
                Some((_, 1, _)) => text.push_str(&format!("{key} = {v}\nfrob = 1\n")),
                Some((_, _, new)) => text.push_str(&format!("{key} = {new}\n")),
                None => text.push_str(&format!("{key} = {v}\n")),
            }
        }
        if truncate {
            let cut = cut.min(text.len());
            let cut = (0..=cut)
                .rev()
                .find(|&c| text.is_char_boundary(c))
                .unwrap_or(0);
            text.truncate(cut);
        }
        text
    })
}

#[test]
fn generated_design_files_parse_resolve_and_simulate_or_say_why() {
    let table = table();
    let scoring = Scoring::strict(CostWeights::default());
    let simulated = std::cell::Cell::new(0usize);
    runner()
        .run(&design_text(), |text| {
            match Design::from_toml_str(&text).and_then(|d| d.resolve(table.as_ref())) {
                Ok(d) => {
                    simulated.set(simulated.get() + 1);
                    let e = fivebar::sim::evaluate("fuzz", &d, &scoring, None);
                    prop_assert_eq!(e.feasible, e.reason.is_empty(), "{}", e.reason);
                }
                Err(e) => {
                    let m = e.to_string();
                    prop_assert!(!m.trim().is_empty() && !m.contains('\n'), "{:?}", m);
                }
            }
            Ok(())
        })
        .unwrap();
    // The generator reaches the simulation, not only the parser.
    assert!(simulated.get() > 0);
}

/// A designs-CSV cell: a number, a motor, an empty cell, text, a quote.
fn cell() -> impl Strategy<Value = String> {
    prop_oneof![
        (-1.0f64..2.0).prop_map(|v| v.to_string()),
        (0.0f64..1000.0).prop_map(|v| v.to_string()),
        Just("NaN".to_string()),
        Just("inf".to_string()),
        Just("-1e400".to_string()),
        Just(String::new()),
        Just("U8".to_string()),
        Just("MAD_M6C12".to_string()),
        Just("U99".to_string()),
        "[ -~]{0,6}",
    ]
}

const HEADER: &str =
    "name,l1,l2,l3,z0,K,C,T,l0,alpha0,left.motor,left.gear_ratio,right.motor,right.gear_ratio";

#[test]
fn generated_csv_rows_read_and_resolve_or_say_why() {
    let table = table();
    let header: Vec<String> = HEADER.split(',').map(String::from).collect();
    let rows = proptest::collection::vec(proptest::collection::vec(cell(), 0..16), 1..4);
    runner()
        .run(&rows, |cells| {
            match fivebar::design::csv::read_cells(&header, &cells, "rows") {
                Ok(rows) => {
                    prop_assert_eq!(rows.len(), cells.len());
                    for (k, r) in rows.iter().enumerate() {
                        match &r.design {
                            Ok(d) => {
                                let _ = d.resolve(table.as_ref());
                            }
                            Err(why) => {
                                let at = format!("rows[{k}]: ");
                                prop_assert!(why.starts_with(&at), "{:?}", why);
                            }
                        }
                    }
                }
                Err(e) => prop_assert!(!e.to_string().is_empty()),
            }
            Ok(())
        })
        .unwrap();
}

/// A sweep file: a command, axes and fixed flags with any values, or broken text.
fn sweep_text() -> impl Strategy<Value = String> {
    let key = prop_oneof![
        Just("seed"),
        Just("case"),
        Just("max-evals"),
        Just("lambda-distance"),
        Just("popsize"),
        Just("frob"),
        Just("out"),
        Just("samples"),
    ];
    let values = proptest::collection::vec(toml_value(), 0..3);
    (
        prop_oneof![
            Just("optimize"),
            Just("front"),
            Just("robustness"),
            Just("nope")
        ],
        proptest::collection::vec((key.clone(), values), 0..3),
        proptest::collection::vec((key, toml_value()), 0..3),
        any::<bool>(),
    )
        .prop_map(|(command, axes, fixed, name)| {
            let mut t = String::new();
            if name {
                t.push_str("name = \"s\"\n");
            }
            t.push_str(&format!("command = \"{command}\"\n[fixed]\n"));
            for (k, v) in fixed {
                t.push_str(&format!("{k} = {v}\n"));
            }
            t.push_str("[axes]\n");
            for (k, vs) in axes {
                t.push_str(&format!("{k} = [{}]\n", vs.join(", ")));
            }
            t
        })
}

#[test]
fn generated_sweep_files_parse_or_say_why() {
    runner()
        .run(&sweep_text(), |text| {
            match Sweep::parse(&text, "sweep.toml") {
                Ok(s) => {
                    let _ = (s.tasks().len(), s.fixed_args());
                }
                Err(e) => {
                    let m = e.to_string();
                    prop_assert!(m.starts_with("sweep.toml"), "{:?}", m);
                }
            }
            Ok(())
        })
        .unwrap();
}

/// A token of a checkpoint's JSON replaced: a number by another or by text, a string by a
/// number, a bracket removed, or the text cut short.
fn mutate(json: &str, at: usize, how: u8, with: &str) -> String {
    let mut s = json.to_string();
    let at = (0..=at.min(s.len()))
        .rev()
        .find(|&c| s.is_char_boundary(c))
        .unwrap_or(0);
    match how {
        0 => s.truncate(at),
        1 => {
            // The number (or word) starting at or after `at`.
            let start = s[at..]
                .find(|c: char| c.is_ascii_digit() || c == '-')
                .map_or(s.len(), |i| at + i);
            let end = s[start..]
                .find(|c: char| !(c.is_ascii_alphanumeric() || "+-.".contains(c)))
                .map_or(s.len(), |i| start + i);
            s.replace_range(start..end, with);
        }
        2 => {
            if let Some(i) = s[at..].find(['[', ']', '{', '}']) {
                s.remove(at + i);
            }
        }
        _ => s.insert_str(at, with),
    }
    s
}

#[test]
fn mutated_checkpoints_resume_or_say_why() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    let out = common::fivebar()
        .args([
            "optimize",
            "--case",
            "B",
            "--restarts",
            "none",
            "--popsize",
            "8",
        ])
        .args([
            "--max-generations",
            "2",
            "--seed",
            "3",
            "--confirm-timestep",
            "false",
        ])
        .args(["--quiet", "--out"])
        .arg(&run)
        .output()
        .unwrap();
    common::succeeded(&out);
    let json = std::fs::read_to_string(run.join("checkpoint.json")).unwrap();
    let with = prop_oneof![
        Just("NaN"),
        Just("1e999"),
        Just("-1"),
        Just("0"),
        Just("18446744073709551616"),
        Just("\"x\""),
        Just("null"),
        Just("[]"),
        Just("{}"),
        Just("3.5"),
    ];
    let dir = tmp.path().join("fuzz");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(run.join("config.toml"), dir.join("config.toml")).unwrap();
    let resumable = std::cell::Cell::new(0usize);
    let resumed = std::cell::Cell::new(0usize);
    runner()
        .run(&(0..json.len(), 0u8..4, with), |(at, how, with)| {
            let text = mutate(&json, at, how, with);
            std::fs::write(dir.join("checkpoint.json"), &text).unwrap();
            let checked = fivebar::run::checkpoint::check_resumable::<
                fivebar::optimize::checkpoint::Optimize,
            >(&dir);
            match checked {
                Ok(_) => {
                    resumable.set(resumable.get() + 1);
                    // Resuming runs a generation: a sample of the resumable ones is resumed
                    // through the command, which must end with a result or a one-line error.
                    if resumable.get() % 50 == 1 && resumed.get() < 40 {
                        resumed.set(resumed.get() + 1);
                        let copy = tmp.path().join(format!("resume-{}", resumed.get()));
                        copy_dir(&dir, &copy);
                        let out = common::fivebar()
                            .args(["optimize", "--quiet", "--resume"])
                            .arg(&copy)
                            .output()
                            .unwrap();
                        let code = out.status.code();
                        prop_assert!(
                            code == Some(0) || code == Some(2) || code == Some(1),
                            "{:?}: {}",
                            code,
                            String::from_utf8_lossy(&out.stderr)
                        );
                        prop_assert!(
                            !String::from_utf8_lossy(&out.stderr).contains("panicked"),
                            "{}",
                            String::from_utf8_lossy(&out.stderr)
                        );
                    }
                }
                Err(e) => {
                    let m = e.to_string();
                    prop_assert!(!m.is_empty() && !m.contains('\n'), "{:?}", m);
                }
            }
            Ok(())
        })
        .unwrap();
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
}
