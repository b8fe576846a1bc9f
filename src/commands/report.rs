//! `fivebar report DIR... [--out report.md]`: one table comparing optimisation runs in the
//! layout of the paper's Table I, with the change in distance and energy against the Nominal
//! run (the first run of case `nominal` among the arguments).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context;
use serde::Deserialize;

use crate::design::{Design, ResolvedActuator};
use crate::error::bad_input;
use crate::optimize::run::{self, files};

/// Compare runs.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Run directories (written by `fivebar optimize`).
    #[arg(required = true)]
    pub runs: Vec<PathBuf>,
    /// Also write the table here.
    #[arg(long, value_name = "FILE", default_value = "report.md")]
    pub out: PathBuf,
}

/// What the report reads from `best.json`.
#[derive(Debug, Deserialize)]
struct Best {
    distance_m: f64,
    energy_j: f64,
    height_m: f64,
    cost: f64,
    design: Design,
    left: ResolvedActuator,
    right: ResolvedActuator,
    z0_m: f64,
}

struct Run {
    dir: PathBuf,
    cfg: run::OptimizeConfig,
    best: Best,
    evaluations: Option<u64>,
}

fn read_run(dir: &Path) -> anyhow::Result<Run> {
    if !run::is_run_dir(dir) {
        return Err(bad_input(format!("{}: not a run directory", dir.display())));
    }
    let cfg = run::read_config(dir).map_err(|e| bad_input(format!("{e:#}")))?;
    let path = dir.join(files::BEST_JSON);
    let text = std::fs::read_to_string(&path).map_err(|_| {
        bad_input(format!(
            "{}: no {} (the run found no feasible design or is not finished)",
            dir.display(),
            files::BEST_JSON
        ))
    })?;
    let best: Best =
        serde_json::from_str(&text).map_err(|e| bad_input(format!("{}: {e}", path.display())))?;
    let evaluations = std::fs::read_to_string(dir.join(files::GENERATIONS))
        .ok()
        .and_then(|t| t.lines().last().map(str::to_string))
        .and_then(|l| l.split(',').nth(3).and_then(|v| v.parse().ok()));
    Ok(Run {
        dir: dir.to_path_buf(),
        cfg,
        best,
        evaluations,
    })
}

fn pct(new: f64, old: f64) -> String {
    format!("{:+.1}%", 100.0 * (new - old) / old)
}

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    crate::commands::common::check_output_file(&args.out, "--out")?;
    let runs: Vec<Run> = args
        .runs
        .iter()
        .map(|d| read_run(d))
        .collect::<anyhow::Result<_>>()?;
    let nominal = runs
        .iter()
        .find(|r| r.cfg.case == crate::optimize::space::Case::Nominal);
    let mut s = String::new();
    s.push_str("| case | l1 (m) | l2 (m) | l3 (m) | z0 (m) | M_l / M_r | g_l / g_r | gearboxes | K | C | T | l0 (m) | α0 (rad) | X (m) | E (J) | ΔX | ΔE | cost | run |\n");
    s.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in &runs {
        let b = &r.best;
        let l = &b.design.legs;
        let c = &b.design.controller;
        let (dx, de) = match nominal {
            Some(n) => (
                pct(b.distance_m.abs(), n.best.distance_m.abs()),
                pct(b.energy_j, n.best.energy_j),
            ),
            None => ("–".into(), "–".into()),
        };
        let _ = writeln!(
            s,
            "| {} | {:.3} | {:.3} | {:.3} | {:.3} | {} / {} | {:.1} / {:.1} | {} / {} | {:.1} | {:.1} | {:.1} | {:.2} | {:.2} | {:.3} | {:.2} | {dx} | {de} | {:.4} | {} (seed {}, λ1 {}, {} evals) |",
            r.cfg.case,
            l.l1,
            l.l2,
            l.l3,
            b.z0_m,
            b.left.motor,
            b.right.motor,
            b.left.gear_ratio,
            b.right.gear_ratio,
            b.left.gearbox,
            b.right.gearbox,
            c.k,
            c.c,
            c.t,
            c.l0,
            c.alpha0,
            b.distance_m.abs(),
            b.energy_j,
            b.cost,
            r.dir.display(),
            r.cfg.seed,
            r.cfg.lambda_distance,
            r.evaluations.map_or("?".to_string(), |e| e.to_string())
        );
        let _ = b.height_m;
    }
    match nominal {
        Some(n) => {
            let _ = writeln!(
                s,
                "\nΔX and ΔE: change of |X| and E against the nominal run ({}).",
                n.dir.display()
            );
        }
        None => s.push_str("\nNo nominal run among the arguments: ΔX and ΔE are not computed.\n"),
    }
    print!("{s}");
    crate::fsutil::write_atomic_str(&args.out, &s)
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    Ok(())
}
