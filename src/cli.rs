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
    /// The distance–energy front: a multi-objective search of every best trade-off.
    Front(commands::front::Args),
    /// Compare several optimisation runs in the paper's table layout, or aggregate a sweep.
    Report(commands::report::Args),
    /// How far a design jumps on a real robot: a Monte Carlo over model uncertainties.
    Robustness(commands::robustness::Args),
    /// Studies of many runs (a sweep file's tasks) on this machine or a Slurm cluster.
    Sweep(commands::sweep::Args),
}

impl Cli {
    /// Run the parsed command line: check the MuJoCo library, then the subcommand.
    pub fn run(self) -> anyhow::Result<()> {
        // The shared library must be the 2.2.2 the crate was built against (mj_version()); this
        // also installs the error/warning capture before any MuJoCo call.
        fivebar::mujoco::init().map_err(|e| fivebar::error::bad_input(e.to_string()))?;
        match self.command {
            Command::Evaluate(a) => commands::evaluate::run(a),
            Command::Batch(a) => commands::batch::run(a),
            Command::Mjcf(a) => commands::mjcf::run(a),
            Command::Bench(a) => commands::bench::run(a),
            Command::Actuators(a) => commands::actuators::run(a),
            Command::CmaesBench(a) => commands::cmaes_bench::run(a),
            Command::Optimize(a) => commands::optimize::run(a),
            Command::Front(a) => commands::front::run(a),
            Command::Report(a) => commands::report::run(a),
            Command::Robustness(a) => commands::robustness::run(a),
            Command::Sweep(a) => commands::sweep::run(a),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn command_definition_is_consistent() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }

    fn parse_error(args: &[&str]) -> String {
        let err = Cli::try_parse_from(args).expect_err("must not parse");
        fivebar::error::usage_error_line(&err.render().to_string())
    }

    #[test]
    fn usage_errors_become_one_line_naming_the_problem() {
        let missing = parse_error(&["fivebar", "evaluate"]);
        assert_eq!(
            missing,
            "the following required arguments were not provided: <DESIGN>"
        );
        let invalid = parse_error(&["fivebar", "optimize", "--case", "D"]);
        assert!(
            invalid.starts_with("invalid value 'D' for '--case <CASE>'"),
            "{invalid}"
        );
        assert!(invalid.contains("possible values:"), "{invalid}");
        assert!(!invalid.contains('\n'));
        let unknown = parse_error(&["fivebar", "frob"]);
        assert!(
            unknown.starts_with("unrecognized subcommand 'frob'"),
            "{unknown}"
        );
        assert_eq!(fivebar::error::usage_error_line(""), "invalid arguments");
    }
}
