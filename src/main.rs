//! `fivebar` command-line entry point: parse, validate, run, map the result to an exit code
//! (0 ok, 1 failure, 2 bad usage or bad input).

use std::process::ExitCode;

use clap::error::ErrorKind;
use clap::Parser;

fn main() -> ExitCode {
    let cli = match fivebar::cli::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) => {
            e.exit()
        }
        Err(e) if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => e.exit(),
        Err(e) => {
            // Usage errors: clap's first line only (it names the argument and the problem).
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("invalid arguments");
            let first = first.strip_prefix("error: ").unwrap_or(first);
            eprintln!("fivebar: error: {first}");
            return ExitCode::from(2);
        }
    };
    match fivebar::commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("fivebar: error: {}", fivebar::error::one_line(&err));
            ExitCode::from(fivebar::error::exit_code(&err) as u8)
        }
    }
}
