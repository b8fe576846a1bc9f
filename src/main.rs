//! `fivebar` command-line entry point: parse, validate, run, map the result to an exit code
//! (0 ok, 1 failure, 2 bad usage or bad input).

use std::process::ExitCode;

use clap::error::ErrorKind;
use clap::Parser;

mod cli;
mod commands;

/// A closed pipe (`fivebar evaluate --json | head`) ends the program quietly, as it ends any Unix
/// tool. Rust ignores SIGPIPE, so that a print to a closed pipe fails, and `println!` then
/// panics; the default action instead ends the process when the reader has gone.
fn end_on_closed_pipe() {
    // SAFETY: `signal` with the default disposition, before any other thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> ExitCode {
    end_on_closed_pipe();
    let cli = match cli::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) => {
            e.exit()
        }
        Err(e) if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => e.exit(),
        Err(e) => {
            // Usage errors: one line naming the argument and the problem.
            let line = fivebar::error::usage_error_line(&e.render().to_string());
            eprintln!("fivebar: error: {line}");
            return ExitCode::from(2);
        }
    };
    match cli.run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("fivebar: error: {}", fivebar::error::error_line(&err));
            ExitCode::from(fivebar::error::exit_code(&err) as u8)
        }
    }
}
