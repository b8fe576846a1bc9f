//! `fivebar bench`: simulation throughput of a design ([`fivebar::throughput`]), printed as a table or
//! as JSON.

use std::path::PathBuf;

use super::common;
use fivebar::error::bad_input;
use fivebar::sim::audit::Physics;
use fivebar::throughput::{check_episodes, measure};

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
    /// Instead of the throughput: what the simulations of these designs (design files and/or
    /// CSV files of designs, as `batch` reads them) use of their mjData (stack, constraint
    /// rows, contacts) against the sizes the MJCF gives, for the 1 ms episode, the reference's
    /// ideal source, the quarter-step re-simulation and robustness samples.
    #[arg(long, value_name = "DESIGNS", num_args = 1.., conflicts_with_all = ["design", "episodes"])]
    pub footprint: Vec<PathBuf>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    check_episodes(args.episodes).map_err(common::flag_error)?;
    fivebar::parallel::check_threads(args.threads).map_err(common::flag_error)?;
    let table = common::actuator_table_reference()?;
    if !args.footprint.is_empty() {
        return footprint(&args, table.as_ref());
    }
    let (name, design) = match &args.design {
        Some(p) => (
            common::design_name(p),
            common::load_design(p, table.as_ref())?,
        ),
        None => {
            let (_, nominal) = fivebar::design::PUBLISHED[0];
            let d = fivebar::design::Design::from_toml_str(nominal)?.resolve(table.as_ref())?;
            ("nominal".to_string(), d)
        }
    };
    let pool = fivebar::parallel::thread_pool(args.threads)?;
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

/// `--footprint`: the mjData study over the given designs.
fn footprint(args: &Args, table: &fivebar::actuators::ActuatorTable) -> anyhow::Result<()> {
    let mut designs = Vec::new();
    let mut unresolved = 0;
    for p in &args.footprint {
        for item in fivebar::batch::read_input(p).map_err(|e| bad_input(e.to_string()))? {
            // A design that cannot be built (a start height out of the legs' reach, say) has no
            // simulation to measure.
            match item
                .design
                .map_err(|_| ())
                .and_then(|d| d.resolve(table).map_err(|_| ()))
            {
                Ok(r) => designs.push((item.name, r)),
                Err(_) => unresolved += 1,
            }
        }
    }
    if unresolved > 0 {
        eprintln!("{unresolved} designs cannot be built and are left out");
    }
    let pool = fivebar::parallel::thread_pool(args.threads)?;
    let study = fivebar::throughput::footprint_study(&designs, args.physics, &pool);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&study)?);
    } else {
        print!("{}", study.text());
    }
    Ok(())
}
