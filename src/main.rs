//! `fivebar` command-line entry point: parse, validate, run, map the result to an exit code
//! (0 ok, 1 failure, 2 bad usage or bad input).

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = fivebar::cli::Cli::parse();
    match fivebar::commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("fivebar: error: {}", fivebar::error::one_line(&err));
            ExitCode::from(fivebar::error::exit_code(&err) as u8)
        }
    }
}
