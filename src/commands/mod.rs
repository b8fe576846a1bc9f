//! Subcommand implementations: each parses its arguments (clap `Args`), turns them into a
//! validated configuration before any work starts, calls the library and prints. The dispatch
//! is [`crate::cli::Cli::run`]; nothing here names the top-level command line.

pub mod actuators;
pub mod batch;
pub mod bench;
pub mod cmaes_bench;
pub mod common;
pub mod evaluate;
pub mod front;
pub mod mjcf;
pub mod optimize;
pub mod report;
pub mod robustness;
pub mod sweep;
