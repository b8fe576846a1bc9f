//! `fivebar evaluate DESIGN [--json] [--trajectory FILE.csv] [--plot PATH] [--animate FILE.gif]
//! [--lambda-distance L] [--energy mechanical|electrical] [--physics strict|strict-ideal|reference]
//! [--audit timestep]`
//!
//! `--plot PATH` writes PATH with its extension replaced by `.svg` and by `.png` (see
//! [`fivebar::sim::trajectory::plot_paths`]). No output may be the design file or another output:
//! such a command is refused before anything is simulated or written.

use std::path::{Path, PathBuf};

use anyhow::Context;

use super::common;
use fivebar::error::bad_input;
use fivebar::fsutil::{same_path, write_atomic_str};
use fivebar::sim::dc_motor::DcMotor;
use fivebar::sim::evaluate;
use fivebar::sim::trajectory;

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
    /// Plot the trajectory to PATH with its extension replaced by .svg and by .png
    /// (`--plot jump`, `--plot jump.svg` and `--plot jump.png` all write jump.svg and jump.png).
    #[arg(long, value_name = "PATH")]
    pub plot: Option<PathBuf>,
    /// Write an animated side view of the jump (GIF): links, hips, feet, the ground, the path of
    /// the centre of mass and its ballistic prediction from takeoff.
    #[arg(long, value_name = "FILE.gif")]
    pub animate: Option<PathBuf>,
    /// Cost weight, physics mode and extra audit.
    #[command(flatten)]
    pub scoring: common::ScoringArgs,
}

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let scoring = args.scoring.scoring()?;
    check_outputs(&args)?;
    let table = common::actuator_table_reference()?;
    let design = common::load_design(&args.design, table.as_ref())?;
    let name = common::design_name(&args.design);
    let want_trace = args.trajectory.is_some() || args.plot.is_some() || args.animate.is_some();
    let mut trace = Vec::new();
    let eval = evaluate(&name, &design, &scoring, want_trace.then_some(&mut trace));

    if let Some(p) = &args.trajectory {
        write_atomic_str(p, &trajectory::to_csv(&trace))
            .with_context(|| format!("cannot write {}", p.display()))?;
    }
    if let Some(p) = &args.plot {
        let motors = [DcMotor::of(&design.left), DcMotor::of(&design.right)];
        trajectory::plot(&trace, &motors, &format!("{name}: one jump"), p)?;
    }
    if let Some(p) = &args.animate {
        trajectory::animate(&trace, &name, p)
            .with_context(|| format!("cannot write the animation {}", p.display()))?;
    }
    if args.json {
        println!("{}", serde_json::to_string(&eval)?);
    } else {
        print!("{}", eval.summary(&name, &design));
    }
    Ok(())
}

/// Check every output file (the trajectory, the plot's SVG and PNG) before any work: its
/// directory is writable, and it is neither the design file nor another output.
fn check_outputs(args: &Args) -> anyhow::Result<()> {
    let mut outputs: Vec<(&str, &Path)> = Vec::new();
    if let Some(p) = &args.trajectory {
        outputs.push(("--trajectory", p));
    }
    let plot = args.plot.as_deref().map(trajectory::plot_paths);
    if let Some(files) = &plot {
        outputs.extend(files.iter().map(|f| ("--plot", f.as_path())));
    }
    if let Some(p) = &args.animate {
        outputs.push(("--animate", p));
    }
    for (i, &(flag, path)) in outputs.iter().enumerate() {
        common::check_output_file(path, flag)?;
        if same_path(path, &args.design) {
            return Err(bad_input(format!(
                "{flag} would write {}, which is the design file {}",
                path.display(),
                args.design.display()
            )));
        }
        if let Some((other, _)) = outputs[..i].iter().find(|(_, p)| same_path(p, path)) {
            return Err(bad_input(format!(
                "{other} and {flag} would both write {} (--plot PATH writes PATH with the extensions .svg and .png)",
                path.display()
            )));
        }
    }
    Ok(())
}
