//! `fivebar actuators`: Stage 1, the planetary-gearbox brute force and the gear-ratio → actuator
//! table (stage1-actuators.md).
//!
//! Outputs in `--out` (default `results/actuators`):
//! - `<TYPE>_<MOTOR>.csv`: the per-type sweep rows (plain comma-separated CSV with the §8 column
//!   names and a leading `target` column; floats in Python `repr` form). These are always the
//!   reference sweeps (SSPG 4.0–7.2, CPG 4.0–18.0, WPG 4.0–60, accumulated targets); in
//!   `--variant paper` every type is swept over 4.0–60.
//! - `actuator_table.csv` / `.json`: the selection over the `--gr-min/--gr-max/--gr-step` grid.
//! - `config.json`: the resolved configuration.
//! - `mass_<MOTOR>.{svg,png}`, `efficiency_<MOTOR>.{svg,png}`: per-type curves and the selection.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use fivebar::actuators::brute_force::TypeSweep;
use fivebar::actuators::outputs::{self, pick, Config};
use fivebar::actuators::{BuildConfig, GearboxType, Selection, TargetGrid, Variant};
use fivebar::error::bad_input;
use fivebar::fsutil::ensure_writable_dir;
use fivebar::motors::Motor;

/// Arguments of `fivebar actuators`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Motor(s) to run (repeatable or comma-separated; default: all six). U8, U10, U12, MN8014,
    /// VT8020, MAD_M6C12.
    #[arg(long = "motor", value_name = "M", value_delimiter = ',')]
    pub motors: Vec<String>,
    /// Gearbox type(s) taking part (repeatable or comma-separated; default: all): sspg, cpg, wpg.
    #[arg(long = "gearbox", value_name = "TYPE", value_delimiter = ',')]
    pub gearboxes: Vec<String>,
    /// First target ratio of the selection grid.
    #[arg(long, default_value_t = 4.0, allow_negative_numbers = true)]
    pub gr_min: f64,
    /// Last target ratio of the selection grid.
    #[arg(long, default_value_t = 35.0, allow_negative_numbers = true)]
    pub gr_max: f64,
    /// Step of the selection grid (targets are rounded to 0.1).
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub gr_step: f64,
    /// Selection rule [default: reference; min-cost with --variant paper].
    #[arg(long, value_enum)]
    pub selection: Option<Selection>,
    /// Model variant.
    #[arg(long, value_enum, default_value_t = Variant::Reference)]
    pub variant: Variant,
    /// Output directory.
    #[arg(long, default_value = "results/actuators")]
    pub out: PathBuf,
    /// No progress bar and no timing line.
    #[arg(long)]
    pub quiet: bool,
}

impl Args {
    /// Turn the arguments into a validated configuration (bad input → exit code 2).
    pub fn validate(&self) -> anyhow::Result<Config> {
        let motors = pick(&self.motors, &Motor::ALL).map_err(bad_input)?;
        let gearboxes = pick(&self.gearboxes, &GearboxType::all()).map_err(bad_input)?;
        let grid = TargetGrid {
            min: self.gr_min,
            max: self.gr_max,
            step: self.gr_step,
        };
        grid.validate().map_err(|e| match e {
            fivebar::actuators::Stage1Error::InvalidGrid(c) => super::common::flag_error(c),
            other => bad_input(other.to_string()),
        })?;
        let selection = self.selection.unwrap_or(self.variant.implied_selection());
        Ok(Config {
            build: BuildConfig {
                motors,
                gearboxes,
                grid,
                selection,
                variant: self.variant,
            },
            out: self.out.clone(),
            quiet: self.quiet,
        })
    }
}

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let cfg = args.validate()?;
    ensure_writable_dir(&cfg.out).map_err(|e| {
        bad_input(format!(
            "--out {}: not a writable directory: {e}",
            cfg.out.display()
        ))
    })?;
    let start = Instant::now();
    let jobs = (cfg.build.motors.len() * cfg.build.gearboxes.len()) as u64;
    let quiet = cfg.quiet || !std::io::stderr().is_terminal();
    let bar = fivebar::run::progress::bar("stage 1".into(), "sweeps", jobs, 0, quiet);
    let outcome = outputs::run(&cfg, &|s: &TypeSweep| {
        bar.set_message(format!("{} {}", s.motor, s.gearbox));
        bar.inc(1);
    })?;
    bar.finish_and_clear();
    print!(
        "{}",
        outputs::summary(&cfg.build, &outcome.sweeps, &outcome.rows)
    );
    if !cfg.quiet {
        let threads = rayon::current_num_threads();
        let total_s = start.elapsed().as_secs_f64();
        eprintln!(
            "{}",
            outputs::timing(&cfg.build, &outcome, threads, total_s)
        );
    }
    Ok(())
}
