//! `fivebar bench`: simulation throughput of a design ([`crate::bench`]), printed as a table or
//! as JSON.

use std::path::PathBuf;

use super::common;
use crate::bench::{check_episodes, measure};
use crate::sim::audit::Physics;

/// Measure simulation throughput.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Design to benchmark (default: the published nominal design).
    #[arg(long)]
    pub design: Option<PathBuf>,
    /// Episodes per measurement; the candidate measurements (MJCF + load + episode) use half as
    /// many.
    #[arg(long, default_value_t = 200)]
    pub episodes: usize,
    /// Threads for the parallel measurements (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// How the hips are driven in the episodes and candidates: strict (the DC motors),
    /// strict-ideal or reference (the ideal torque source).
    #[arg(long, value_enum, default_value_t = Physics::Strict)]
    pub physics: Physics,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    check_episodes(args.episodes).map_err(common::flag_error)?;
    crate::parallel::check_threads(args.threads).map_err(common::flag_error)?;
    let table = common::actuator_table_reference()?;
    let (name, design) = match &args.design {
        Some(p) => (
            common::design_name(p),
            common::load_design(p, table.as_ref())?,
        ),
        None => {
            let (_, nominal) = crate::design::PUBLISHED[0];
            let d = crate::design::Design::from_toml_str(nominal)?.resolve(table.as_ref())?;
            ("nominal".to_string(), d)
        }
    };
    let pool = crate::parallel::thread_pool(args.threads)?;
    let report = measure(&name, &design, args.episodes, args.physics, &pool)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!(
            "{}",
            report.text(&name, args.episodes, pool.current_num_threads())
        );
    }
    Ok(())
}
