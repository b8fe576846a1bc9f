//! `fivebar bench`: simulation throughput of a design ([`crate::bench`]), printed as a table or
//! as JSON.

use std::path::PathBuf;

use super::common;
use crate::bench::measure;
use crate::error::bad_input;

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
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Largest `--episodes`: about an hour per measurement on one core.
const MAX_EPISODES: usize = 1_000_000;

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    if !(1..=MAX_EPISODES).contains(&args.episodes) {
        return Err(bad_input(format!(
            "--episodes must be between 1 and {MAX_EPISODES}, got {}",
            args.episodes
        )));
    }
    crate::parallel::check_threads(args.threads).map_err(common::flag_error)?;
    let table = common::actuator_table_reference()?;
    let design_path = args
        .design
        .clone()
        .unwrap_or_else(|| PathBuf::from("models/designs/nominal.toml"));
    let design = match &args.design {
        Some(p) => common::load_design(p, table.as_ref())?,
        None => {
            crate::design::Design::from_toml_str(include_str!("../../models/designs/nominal.toml"))?
                .resolve(table.as_ref())?
        }
    };
    let name = common::design_name(&design_path);
    let pool = crate::parallel::thread_pool(args.threads)?;
    let all = pool.current_num_threads();
    let report = measure(&name, &design, args.episodes, &pool)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!(
        "fivebar bench: {name}, {} steps per episode, {} episodes per measurement, {all} threads",
        report.steps_per_episode, args.episodes
    );
    println!(
        "{:<34} {:>7} {:>9} {:>13} {:>12}",
        "measurement", "threads", "time [s]", "steps/s", "items/s"
    );
    for m in &report.measurements {
        println!(
            "{:<34} {:>7} {:>9.3} {:>13.0} {:>12.1}",
            m.what, m.threads, m.seconds, m.steps_per_s, m.items_per_s
        );
    }
    println!(
        "episode / raw mj_step: {:.3} (1 thread), {:.3} ({all} threads)   target >= 0.90",
        report.episode_over_raw_1, report.episode_over_raw_all
    );
    println!(
        "scaling {all} threads / 1 thread: episodes {:.2}x, candidates {:.2}x   target >= 1.8x on 2 cores",
        report.episode_scaling, report.candidate_scaling
    );
    Ok(())
}
