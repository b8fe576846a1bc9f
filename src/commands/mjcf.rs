//! `fivebar mjcf DESIGN -o DIR`: write the generated MJCF and the compiled model exactly as it
//! is simulated (anchor fix and solver settings included) as `.mjb`.

use std::path::PathBuf;

use anyhow::Context;

use super::common;
use crate::episode::BuiltModel;
use crate::fsutil::write_atomic_str;

/// Write `DIR/<name>.xml` and `DIR/<name>.mjb` for a design.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Design file.
    pub design: PathBuf,
    /// Output directory (created if missing).
    #[arg(short = 'o', long = "out", value_name = "DIR")]
    pub out: PathBuf,
}

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let source = common::actuator_source()?;
    let design = common::load_design(&args.design, source.as_ref())?;
    common::check_output_dir(&args.out, "-o")?;
    let name = common::design_name(&args.design);
    let (written, _) = write_model_files(&name, &design, &args.out)?;
    for p in written {
        println!("{}", p.display());
    }
    Ok(())
}

/// Build the model of `design` and write `<dir>/<name>.xml` and `<dir>/<name>.mjb`. Returns the
/// paths written and the built model.
pub fn write_model_files(
    name: &str,
    design: &crate::design::ResolvedDesign,
    dir: &std::path::Path,
) -> anyhow::Result<([PathBuf; 2], BuiltModel)> {
    let (built, xml) = BuiltModel::new(name, design).context("cannot build the model")?;
    let xml_path = dir.join(format!("{name}.xml"));
    let mjb_path = dir.join(format!("{name}.mjb"));
    write_atomic_str(&xml_path, &xml)
        .with_context(|| format!("cannot write {}", xml_path.display()))?;
    built
        .model
        .save_mjb(&mjb_path)
        .with_context(|| format!("cannot write {}", mjb_path.display()))?;
    Ok(([xml_path, mjb_path], built))
}
