//! `fivebar evaluate DESIGN [--json] [--trajectory FILE.csv] [--plot FILE.svg]`

use std::path::PathBuf;

use anyhow::Context;

use super::common;
use crate::episode::CostWeights;
use crate::evaluate::{evaluate, Evaluation};
use crate::fsutil::write_atomic_str;

/// Simulate one design for one jump.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Design file (TOML, or JSON with a .json extension).
    pub design: PathBuf,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Write the per-step trajectory as CSV.
    #[arg(long, value_name = "FILE.csv")]
    pub trajectory: Option<PathBuf>,
    /// Plot the trajectory (SVG; a PNG is written next to it).
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Weight of distance in the cost, λ1 (λ2 = 1 − λ1).
    #[arg(long, default_value_t = crate::episode::LAMBDA_DISTANCE, allow_negative_numbers = true)]
    pub lambda_distance: f64,
}

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    if !(0.0..=1.0).contains(&args.lambda_distance) {
        return Err(crate::error::bad_input(format!(
            "--lambda-distance {} must be in [0, 1]",
            args.lambda_distance
        )));
    }
    if let Some(p) = &args.trajectory {
        common::check_output_file(p, "--trajectory")?;
    }
    if let Some(p) = &args.plot {
        common::check_output_file(p, "--plot")?;
    }
    let source = common::actuator_source()?;
    let design = common::load_design(&args.design, source.as_ref())?;
    let name = common::design_name(&args.design);
    let weights = CostWeights {
        lambda_distance: args.lambda_distance,
        ..CostWeights::default()
    };
    let want_trace = args.trajectory.is_some() || args.plot.is_some();
    let mut trace = Vec::new();
    let eval = evaluate(&name, &design, &weights, want_trace.then_some(&mut trace));

    if let Some(p) = &args.trajectory {
        write_atomic_str(p, &crate::trajectory::to_csv(&trace))
            .with_context(|| format!("cannot write {}", p.display()))?;
    }
    if let Some(p) = &args.plot {
        crate::trajectory::plot(&trace, &format!("{name}: one jump"), p)?;
    }
    if args.json {
        println!("{}", serde_json::to_string(&eval)?);
    } else {
        print_summary(&name, &design, &eval);
    }
    Ok(())
}

fn print_summary(name: &str, d: &crate::design::ResolvedDesign, e: &Evaluation) {
    let l = &d.design.legs;
    let c = &d.design.controller;
    println!("design   {name}");
    println!(
        "legs     l1 {:.4} m  l2 {:.4} m  l3 {:.4} m  z0 {:.4} m (clipped from {})",
        l.l1, l.l2, l.l3, d.z0, l.z0
    );
    println!(
        "control  K {}  C {}  T {}  l0 {:.4}  alpha0 {:.4}",
        c.k, c.c, c.t, c.l0, c.alpha0
    );
    for (side, a) in [("left", &d.left), ("right", &d.right)] {
        println!(
            "{side:<8} {} @ {} ({}): mass {:.3} kg, efficiency {:.3}, torque limit {:.3} N·m (applied ≤ {:.3})",
            a.motor,
            a.gear_ratio,
            a.gearbox,
            a.mass_kg,
            a.efficiency,
            a.torque_limit_nm,
            a.ctrl_limit()
        );
    }
    if e.feasible {
        println!(
            "jump     distance {:+.6} m  energy {:.6} J  height {:.6} m",
            e.distance_m, e.energy_j, e.height_m
        );
    } else {
        println!("jump     INFEASIBLE: {}", e.reason);
    }
    println!(
        "steps    {} (start {}, takeoff {}, landing {}, done {})",
        e.steps, e.start_step, e.takeoff_step, e.landing_step, e.done_step
    );
    println!("cost     {:.6}", e.cost);
}
