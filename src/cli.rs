//! Command-line definition (clap). Each subcommand's arguments live next to its implementation
//! in `src/commands/`.

use clap::{Parser, Subcommand};

use crate::commands;

/// Co-design of a five-bar jumping monoped: actuators (planetary gearboxes), legs and jump
/// controller, simulated in MuJoCo 2.2.
#[derive(Debug, Parser)]
#[command(name = "fivebar", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate one design for one jump and print distance, energy and cost.
    Evaluate(commands::evaluate::Args),
    /// Evaluate many designs in parallel (headless), one result row per design.
    Batch(commands::batch::Args),
    /// Write the generated MJCF and the compiled model (.mjb) of a design.
    Mjcf(commands::mjcf::Args),
    /// Measure raw mj_step throughput, episode throughput and per-candidate cost.
    Bench(commands::bench::Args),
    /// Stage 1: brute-force planetary gearboxes and build the gear-ratio → actuator table.
    Actuators(commands::actuators::Args),
    /// Benchmark the CMA-ES implementation on standard test functions.
    CmaesBench(commands::cmaes_bench::Args),
    /// Stage 2: the co-design search (cases nominal, A, B, C).
    Optimize(commands::optimize::Args),
    /// Compare several optimisation runs in the paper's table layout.
    Report(commands::report::Args),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn command_definition_is_consistent() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }
}
