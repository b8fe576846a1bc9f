//! `fivebar mjcf DESIGN -o DIR`: write the generated MJCF and the compiled model exactly as it
//! is simulated (anchor fix and solver settings included) as `.mjb`, in the physics
//! `--physics` names (strict: the hips carry their actuators' reflected inertia as `armature`;
//! reference: the published model, without).

use std::path::PathBuf;

use super::common;
use fivebar::sim::audit::Physics;
use fivebar::sim::built::write_model_files;

/// Write `DIR/<name>.xml` and `DIR/<name>.mjb` for a design.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Design file.
    pub design: PathBuf,
    /// Output directory (created if missing).
    #[arg(short = 'o', long = "out", value_name = "DIR")]
    pub out: PathBuf,
    /// The physics whose model is written: strict and strict-ideal give each hip its actuator's
    /// reflected inertia (`armature`), reference the published model without it (the drive is
    /// the episode's, not the model's).
    #[arg(long, value_enum, default_value_t = Physics::Strict)]
    pub physics: Physics,
}

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let table = common::actuator_table_reference()?;
    let design = common::load_design(&args.design, table.as_ref())?;
    common::check_output_dir(&args.out, "-o")?;
    let name = common::design_name(&args.design);
    let (written, _) = write_model_files(&name, &design, &args.physics.variation(), &args.out)?;
    for p in written {
        println!("{}", p.display());
    }
    Ok(())
}
