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
    pub(crate) fn new(msg: impl Into<String>) -> Self {
        BadInput(msg.into())
    }
}

impl fmt::Display for BadInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

/// A configuration value that cannot be used: its key (the name a configuration file gives it,
/// `sigma0`), the value as given, and what is wrong with it. The library names keys; the command
/// layer renders the same error with its flags ([`ConfigError::render`]). A `{key}` in the
/// problem names another value and is rendered the same way (`needs {max_evaluations}`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ConfigError {
    /// The value's key.
    pub key: &'static str,
    /// The value as given (empty: not shown).
    pub value: String,
    /// What is wrong with it.
    pub problem: String,
}

impl ConfigError {
    /// `key` = `value` `problem`.
    pub(crate) fn new(
        key: &'static str,
        value: impl fmt::Display,
        problem: impl Into<String>,
    ) -> Self {
        ConfigError {
            key,
            value: value.to_string(),
            problem: problem.into(),
        }
    }

    /// The message with every key named by `name`, the key and its value joined by `assign`:
    /// `sigma0 = 0 must be …` as a file has it, `--sigma0 0 must be …` on the command line.
    pub fn render(&self, name: &dyn Fn(&str) -> String, assign: &str) -> String {
        let problem = render_keys(&self.problem, name);
        if self.value.is_empty() {
            // `--function: unknown …` reads better without the space.
            let sep = if problem.starts_with(':') { "" } else { " " };
            format!("{}{sep}{problem}", name(self.key))
        } else {
            format!("{}{assign}{} {problem}", name(self.key), self.value)
        }
    }
}

/// `text` with every `{key}` replaced by `name(key)`.
pub fn render_keys(text: &str, name: &dyn Fn(&str) -> String) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(open) = rest.find('{') {
        match rest[open..].find('}') {
            Some(close) => {
                out.push_str(&rest[..open]);
                out.push_str(&name(&rest[open + 1..open + close]));
                rest = &rest[open + close + 1..];
            }
            None => break,
        }
    }
    out.push_str(rest);
    out
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.render(&|k| k.to_string(), " = "))
    }
}

impl std::error::Error for ConfigError {}

/// An output that could not be made: a file that cannot be written or read back, a figure that
/// cannot be drawn, a model or a jump the output needs that cannot be made or does not reproduce.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// A file cannot be written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        path: std::path::PathBuf,
        source: std::io::Error,
    },
    /// A file the output is drawn from cannot be read.
    #[error("cannot read {}: {message}", path.display())]
    Read {
        path: std::path::PathBuf,
        message: String,
    },
    /// A figure cannot be drawn.
    #[error("cannot draw {what}: {source}")]
    Plot {
        what: String,
        source: crate::plot::figure::PlotError,
    },
    /// A model or a jump the output needs cannot be made, or does not reproduce.
    #[error("{0}")]
    Model(String),
}

impl OutputError {
    /// A figure error, naming the figure.
    pub(crate) fn plot(
        what: &str,
    ) -> impl FnOnce(crate::plot::figure::PlotError) -> OutputError + '_ {
        move |source| OutputError::Plot {
            what: what.to_string(),
            source,
        }
    }

    /// A read error of `path`.
    pub(crate) fn read(path: &std::path::Path, message: impl fmt::Display) -> OutputError {
        OutputError::Read {
            path: path.to_path_buf(),
            message: message.to_string(),
        }
    }
}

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
    fn a_config_error_names_keys_as_a_file_and_as_flags_do() {
        let e = ConfigError::new(
            "restarts",
            "bipop",
            "needs {max_evaluations} ({max_generations} limits each instance)",
        );
        assert_eq!(
            e.to_string(),
            "restarts = bipop needs max_evaluations (max_generations limits each instance)"
        );
        let flag = |k: &str| format!("--{}", k.replace('_', "-"));
        assert_eq!(
            e.render(&flag, " "),
            "--restarts bipop needs --max-evaluations (--max-generations limits each instance)"
        );
        let bare = ConfigError::new("threads", "", "must be between 1 and 1024, got 0");
        assert_eq!(
            bare.render(&flag, " "),
            "--threads must be between 1 and 1024, got 0"
        );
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
