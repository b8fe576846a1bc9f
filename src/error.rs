//! Top-level error classification: which failures are the user's input (exit code 2) and which
//! are run-time failures (exit code 1).

use std::fmt;

/// Marks an error as caused by bad usage or bad input: the process exits with code 2.
///
/// Wrap the module error (with its context) in this type, e.g.
/// `return Err(BadInput::new(format!("{path}: {err}")).into())`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BadInput(pub String);

impl BadInput {
    /// A bad-input error with a one-line message naming the problem.
    pub fn new(msg: impl Into<String>) -> Self {
        BadInput(msg.into())
    }
}

impl fmt::Display for BadInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

/// Shorthand: an `anyhow::Error` carrying [`BadInput`].
pub fn bad_input(msg: impl Into<String>) -> anyhow::Error {
    anyhow::Error::new(BadInput::new(msg))
}

/// Marks a run stopped by the user (Ctrl-C) after writing what it had: the process exits with
/// code 130 (128 + SIGINT, the shell convention), so that scripts do not take it for a finished
/// run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Interrupted(pub String);

impl fmt::Display for Interrupted {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Interrupted {}

/// Exit code for an error: 2 if any error in the chain is [`BadInput`], 130 if it is
/// [`Interrupted`], else 1.
pub fn exit_code(err: &anyhow::Error) -> i32 {
    if err.chain().any(|e| e.downcast_ref::<BadInput>().is_some()) {
        2
    } else if err
        .chain()
        .any(|e| e.downcast_ref::<Interrupted>().is_some())
    {
        130
    } else {
        1
    }
}

/// `text` on one line: every run of whitespace (newlines included) becomes one space, and the
/// ends are trimmed. Every message fivebar prints or records goes through this.
pub fn one_line(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The error as one line (causes joined with ": ", whitespace collapsed by [`one_line`]).
pub fn error_line(err: &anyhow::Error) -> String {
    // The chain joined with ": ", skipping a cause whose text its parent already ends with
    // (errors such as `cannot write {path}: {source}` print their source themselves).
    let mut text = String::new();
    for cause in err.chain() {
        let part = cause.to_string();
        if text.is_empty() {
            text = part;
        } else if !text.ends_with(&part) {
            text.push_str(": ");
            text.push_str(&part);
        }
    }
    one_line(&text)
}

/// Condense a rendered clap usage error into the one line that `fivebar` prints: the lines of
/// its first paragraph (the problem, then the missing arguments or the possible values),
/// trimmed and joined, without clap's `error: ` prefix, usage block and tips.
pub fn usage_error_line(rendered: &str) -> String {
    let line = rendered
        .lines()
        .take_while(|l| !l.trim().is_empty())
        .map(str::trim)
        .collect::<Vec<_>>()
        .join(" ");
    let line = line.strip_prefix("error: ").unwrap_or(&line);
    if line.is_empty() {
        "invalid arguments".to_string()
    } else {
        line.to_string()
    }
}

/// A number for a message: shortest round-trip decimal, in exponent form when very large or
/// very small (`1e300`, not 301 digits; `2.5e-7`), plain otherwise (`0.297`, `6`).
pub fn num(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || !v.is_finite() || (1e-4..1e16).contains(&a) {
        v.to_string()
    } else {
        format!("{v:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_print_compactly() {
        assert_eq!(num(1e300), "1e300");
        assert_eq!(num(-1.5e-300), "-1.5e-300");
        assert_eq!(num(0.297), "0.297");
        assert_eq!(num(6.0), "6");
        assert_eq!(num(1e6), "1000000");
        assert_eq!(num(f64::NAN), "NaN");
        assert_eq!(num(f64::NEG_INFINITY), "-inf");
    }

    #[test]
    fn bad_input_anywhere_in_the_chain_gives_exit_2() {
        let e = bad_input("design.toml: missing key legs.l1").context("evaluate");
        assert_eq!(exit_code(&e), 2);
        assert_eq!(error_line(&e), "evaluate: design.toml: missing key legs.l1");
        let e = anyhow::anyhow!("disk full");
        assert_eq!(exit_code(&e), 1);
    }

    #[derive(Debug, thiserror::Error)]
    #[error("cannot write out.csv: {source}")]
    struct WriteError {
        source: std::io::Error,
    }

    #[test]
    fn a_cause_already_printed_by_its_parent_is_not_repeated() {
        let io = std::io::Error::new(std::io::ErrorKind::PermissionDenied, "Permission denied");
        let e = anyhow::Error::new(WriteError { source: io }).context("cannot build the table");
        assert_eq!(
            error_line(&e),
            "cannot build the table: cannot write out.csv: Permission denied"
        );
    }
}
