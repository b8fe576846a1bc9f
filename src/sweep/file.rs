//! The sweep file (TOML): a command, the flags every task shares (`[fixed]`) and the axes
//! (`[axes]`), each a flag with a list of values. The tasks are the cartesian product of the
//! axes, in a fixed order: the axes nest in the order the file lists them, the first outermost
//! (it varies slowest), and each axis takes its values in the order written.
//!
//! ```toml
//! name = "seeds"
//! command = "optimize"            # optimize | front | robustness
//! [fixed]
//! case = "C"
//! max-evals = 8000
//! [axes]
//! seed = [1, 2, 3, 4]
//! lambda-distance = [0.55, 0.9]
//! ```
//!
//! A task is named after its axis values, `<flag>-<value>` joined by `_` in axis order
//! (`seed-1_lambda-distance-0.55`), and runs `fivebar <command> --out <sweep dir>/<name> --quiet
//! --threads T` followed by the fixed flags and then its axis flags, each in file order. A value
//! becomes `--flag value`; `true` a bare `--flag`, `false` nothing.

use std::fmt;
use std::path::Path;

use serde::de::{Deserializer, MapAccess, Visitor};
use serde::{Deserialize, Serialize};

use crate::error::num;

/// The flags a sweep sets itself for every task (not allowed in the file), and those that would
/// not run the command at all.
pub(crate) const CONTROLLED_FLAGS: &[&str] = &["out", "resume", "threads", "quiet"];
const NOT_A_RUN: &[&str] = &["help", "version"];

/// The longest task or sweep name (a directory name; most file systems allow 255 bytes).
pub(crate) const MAX_NAME_LEN: usize = 255;

/// The command a sweep runs for each task.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SweepCommand {
    /// `fivebar optimize`.
    Optimize,
    /// `fivebar front` (passed through to the binary).
    Front,
    /// `fivebar robustness` (passed through to the binary).
    Robustness,
}

impl SweepCommand {
    /// The subcommand's name.
    pub fn name(self) -> &'static str {
        match self {
            SweepCommand::Optimize => "optimize",
            SweepCommand::Front => "front",
            SweepCommand::Robustness => "robustness",
        }
    }

    fn parse(s: &str) -> Option<SweepCommand> {
        [
            SweepCommand::Optimize,
            SweepCommand::Front,
            SweepCommand::Robustness,
        ]
        .into_iter()
        .find(|c| c.name() == s)
    }
}

impl fmt::Display for SweepCommand {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One flag value.
#[derive(Debug, Clone, PartialEq)]
pub enum Scalar {
    /// A string, passed as it is.
    Str(String),
    /// An integer.
    Int(i64),
    /// A finite float, written as its shortest round-trip decimal ([`num`]).
    Float(f64),
    /// `true`: a bare `--flag`; `false`: no flag.
    Bool(bool),
}

impl Scalar {
    /// The value as it appears in a task name and on the command line.
    pub(crate) fn text(&self) -> String {
        match self {
            Scalar::Str(s) => s.clone(),
            Scalar::Int(i) => i.to_string(),
            Scalar::Float(v) => num(*v),
            Scalar::Bool(b) => b.to_string(),
        }
    }

    /// The arguments that pass `--flag` with this value.
    fn push_args(&self, flag: &str, args: &mut Vec<String>) {
        match self {
            Scalar::Bool(false) => {}
            Scalar::Bool(true) => args.push(format!("--{flag}")),
            v => {
                args.push(format!("--{flag}"));
                args.push(v.text());
            }
        }
    }
}

/// An axis: a flag and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The flag (without `--`).
    pub flag: String,
    /// Its values, in the order written.
    pub values: Vec<Scalar>,
}

/// A validated sweep file.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// The sweep's name (a safe directory name).
    pub name: String,
    /// The command each task runs.
    pub command: SweepCommand,
    /// The flags every task shares, in file order.
    pub fixed: Vec<(String, Scalar)>,
    /// The axes, in file order (at least one).
    pub axes: Vec<Axis>,
    /// The tasks (computed once, checked for unique names).
    tasks: Vec<Task>,
}

/// One task: one combination of axis values.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Task {
    /// Position in the sweep's order (0-based; the Slurm array index).
    pub index: usize,
    /// The run directory's name inside the sweep directory.
    pub name: String,
    /// The command's flags (fixed, then axes), without the ones the sweep sets.
    pub args: Vec<String>,
    /// The axis values of this task, `(flag, value as text)`, in axis order.
    pub values: Vec<(String, String)>,
}

/// A sweep file that cannot be used. The message is one line and names the problem.
#[derive(Debug, thiserror::Error)]
pub enum SweepFileError {
    /// The file cannot be read.
    #[error("{path}: cannot read: {source}")]
    Read {
        path: String,
        source: std::io::Error,
    },
    /// The file is not valid TOML, or not a sweep (with the line where that is known).
    #[error("{path}{}: {msg}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Invalid {
        path: String,
        line: Option<usize>,
        msg: String,
    },
}

/// Entries of a TOML table in the order the file writes them (the axes' order is the tasks'
/// order and is part of each task's name).
#[derive(Debug, Default)]
struct Entries(Vec<(String, toml::Value)>);

impl<'de> Deserialize<'de> for Entries {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Entries;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a table of flags")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<Entries, A::Error> {
                let mut v = Vec::new();
                while let Some((k, val)) = m.next_entry::<String, toml::Value>()? {
                    v.push((k, val));
                }
                Ok(Entries(v))
            }
        }
        d.deserialize_map(V)
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSweep {
    name: String,
    command: String,
    #[serde(default)]
    fixed: Entries,
    axes: Entries,
}

/// Whether `s` can be a directory name on any usual file system and in a shell or `#SBATCH`
/// line without quoting: ASCII letters, digits and `. _ + -`, not starting with `.` or `-`, at
/// most [`MAX_NAME_LEN`] bytes.
pub(crate) fn is_safe_name(s: &str) -> bool {
    !s.is_empty()
        && s.len() <= MAX_NAME_LEN
        && !s.starts_with(['.', '-'])
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '+' | '-'))
}

/// Whether `s` is written as a long flag of the command line: lower-case ASCII letters, digits
/// and `-`, starting with a letter.
fn is_flag_name(s: &str) -> bool {
    s.starts_with(|c: char| c.is_ascii_lowercase())
        && s.chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-')
}

fn scalar(where_: &str, v: &toml::Value) -> Result<Scalar, String> {
    match v {
        toml::Value::String(s) => Ok(Scalar::Str(s.clone())),
        toml::Value::Integer(i) => Ok(Scalar::Int(*i)),
        toml::Value::Float(f) if f.is_finite() => Ok(Scalar::Float(*f)),
        toml::Value::Float(f) => Err(format!("{where_} = {f} is not a finite number")),
        toml::Value::Boolean(b) => Ok(Scalar::Bool(*b)),
        toml::Value::Datetime(d) => Err(format!(
            "{where_} = {d}: a date-time is not a flag value (write it as a string)"
        )),
        toml::Value::Array(_) => Err(format!(
            "{where_} is a list: a value must be a string, a number or a boolean"
        )),
        toml::Value::Table(_) => Err(format!(
            "{where_} is a table: a value must be a string, a number or a boolean"
        )),
    }
}

fn check_flag(section: &str, flag: &str) -> Result<(), String> {
    if CONTROLLED_FLAGS.contains(&flag) {
        return Err(format!(
            "{section}.{flag}: --{flag} is set by the sweep itself for every task ({})",
            CONTROLLED_FLAGS
                .iter()
                .map(|f| format!("--{f}"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    if NOT_A_RUN.contains(&flag) {
        return Err(format!(
            "{section}.{flag}: --{flag} does not run the command"
        ));
    }
    if !is_flag_name(flag) {
        let hint = if flag.contains('_') {
            format!(
                " (write it as on the command line: {})",
                flag.replace('_', "-")
            )
        } else {
            String::new()
        };
        return Err(format!(
            "{section}.{flag:?} is not a flag name: lower-case letters, digits and '-', \
             starting with a letter{hint}"
        ));
    }
    Ok(())
}

impl Sweep {
    /// Read and validate a sweep file.
    pub fn from_file(path: &Path) -> Result<Sweep, SweepFileError> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| SweepFileError::Read {
            path: shown.clone(),
            source,
        })?;
        Sweep::parse(&text, &shown)
    }

    /// Validate the text of a sweep file; `origin` names it in messages.
    pub fn parse(text: &str, origin: &str) -> Result<Sweep, SweepFileError> {
        let invalid = |line: Option<usize>, msg: String| SweepFileError::Invalid {
            path: origin.to_string(),
            line,
            msg: crate::error::one_line(&msg),
        };
        let raw: RawSweep = toml::from_str(text).map_err(|e| {
            let line = e
                .span()
                .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
            invalid(line, e.message().to_string())
        })?;
        Sweep::validate(raw).map_err(|msg| invalid(None, msg))
    }

    fn validate(raw: RawSweep) -> Result<Sweep, String> {
        if !is_safe_name(&raw.name) {
            return Err(format!(
                "name = {:?} is not a safe directory name: use ASCII letters, digits and . _ + - \
                 (not first: . or -), at most {MAX_NAME_LEN} bytes",
                raw.name
            ));
        }
        let command = SweepCommand::parse(&raw.command).ok_or_else(|| {
            format!(
                "command = {:?}: expected \"optimize\", \"front\" or \"robustness\"",
                raw.command
            )
        })?;
        let mut fixed = Vec::new();
        for (flag, v) in &raw.fixed.0 {
            check_flag("fixed", flag)?;
            fixed.push((flag.clone(), scalar(&format!("fixed.{flag}"), v)?));
        }
        if raw.axes.0.is_empty() {
            return Err(
                "[axes] is empty: a sweep needs at least one flag with a list of values".into(),
            );
        }
        let mut axes = Vec::new();
        for (flag, v) in &raw.axes.0 {
            check_flag("axes", flag)?;
            if fixed.iter().any(|(f, _)| f == flag) {
                return Err(format!(
                    "--{flag} is both in [fixed] and in [axes]: keep one of them"
                ));
            }
            let toml::Value::Array(list) = v else {
                return Err(format!(
                    "axes.{flag} must be a list of values (for one value, put it in [fixed])"
                ));
            };
            if list.is_empty() {
                return Err(format!(
                    "axes.{flag} is an empty list: it would give no task"
                ));
            }
            let values = list
                .iter()
                .enumerate()
                .map(|(i, v)| scalar(&format!("axes.{flag}[{i}]"), v))
                .collect::<Result<Vec<_>, _>>()?;
            axes.push(Axis {
                flag: flag.clone(),
                values,
            });
        }
        let mut sweep = Sweep {
            name: raw.name,
            command,
            fixed,
            axes,
            tasks: Vec::new(),
        };
        sweep.tasks = sweep.make_tasks()?;
        Ok(sweep)
    }

    /// The number of tasks, checked against overflow.
    fn count(&self) -> Result<usize, String> {
        const MAX_TASKS: usize = 1_000_000;
        let mut n: usize = 1;
        for a in &self.axes {
            n = n
                .checked_mul(a.values.len())
                .filter(|&n| n <= MAX_TASKS)
                .ok_or_else(|| format!("the axes give more than {MAX_TASKS} tasks"))?;
        }
        Ok(n)
    }

    fn make_tasks(&self) -> Result<Vec<Task>, String> {
        let n = self.count()?;
        let mut tasks: Vec<Task> = Vec::with_capacity(n);
        let mut seen = std::collections::HashMap::new();
        for index in 0..n {
            // Mixed-radix digits of the index, the last axis fastest.
            let mut rest = index;
            let mut picks = vec![0; self.axes.len()];
            for (k, a) in self.axes.iter().enumerate().rev() {
                picks[k] = rest % a.values.len();
                rest /= a.values.len();
            }
            let mut args = Vec::new();
            for (flag, v) in &self.fixed {
                v.push_args(flag, &mut args);
            }
            let mut values = Vec::new();
            for (a, &p) in self.axes.iter().zip(&picks) {
                let v = &a.values[p];
                v.push_args(&a.flag, &mut args);
                values.push((a.flag.clone(), v.text()));
            }
            let name = values
                .iter()
                .map(|(f, v)| format!("{f}-{v}"))
                .collect::<Vec<_>>()
                .join("_");
            if !is_safe_name(&name) {
                return Err(format!(
                    "task {index} would be named {name:?}, which is not a safe directory name: \
                     axis values may use ASCII letters, digits and . _ + -, and a name at most \
                     {MAX_NAME_LEN} bytes"
                ));
            }
            if let Some(first) = seen.insert(name.clone(), index) {
                return Err(format!(
                    "tasks {first} and {index} would both be named {name}: an axis lists a value \
                     twice, or two of its values are written alike"
                ));
            }
            tasks.push(Task {
                index,
                name,
                args,
                values,
            });
        }
        Ok(tasks)
    }

    /// The tasks, in the sweep's order.
    pub fn tasks(&self) -> &[Task] {
        &self.tasks
    }

    /// The fixed flags as arguments.
    pub fn fixed_args(&self) -> Vec<String> {
        let mut args = Vec::new();
        for (flag, v) in &self.fixed {
            v.push_args(flag, &mut args);
        }
        args
    }
}

/// `args` as one shell command line, each argument quoted where the shell would split or
/// expand it.
pub fn shell_line<S: AsRef<str>>(args: &[S]) -> String {
    args.iter()
        .map(|a| shell_quote(a.as_ref()))
        .collect::<Vec<_>>()
        .join(" ")
}

/// `s` quoted for a POSIX shell (single quotes) unless it needs none.
pub(crate) fn shell_quote(s: &str) -> String {
    let plain = !s.is_empty()
        && s.chars().all(|c| {
            c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '+' | '-' | '/' | ':' | '=' | ',')
        });
    if plain {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Sweep, String> {
        Sweep::parse(text, "s.toml").map_err(|e| e.to_string())
    }

    const SEEDS: &str = r#"
name = "seeds"
command = "optimize"
[fixed]
case = "C"
max-evals = 8000
[axes]
seed = [1, 2, 3, 4]
lambda-distance = [0.55, 0.9]
"#;

    #[test]
    fn tasks_are_the_product_in_file_order_first_axis_slowest() {
        let s = parse(SEEDS).unwrap();
        assert_eq!(s.name, "seeds");
        assert_eq!(s.command, SweepCommand::Optimize);
        let names: Vec<&str> = s.tasks().iter().map(|t| t.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "seed-1_lambda-distance-0.55",
                "seed-1_lambda-distance-0.9",
                "seed-2_lambda-distance-0.55",
                "seed-2_lambda-distance-0.9",
                "seed-3_lambda-distance-0.55",
                "seed-3_lambda-distance-0.9",
                "seed-4_lambda-distance-0.55",
                "seed-4_lambda-distance-0.9",
            ]
        );
        let t = &s.tasks()[3];
        assert_eq!(t.index, 3);
        assert_eq!(
            t.args,
            [
                "--case",
                "C",
                "--max-evals",
                "8000",
                "--seed",
                "2",
                "--lambda-distance",
                "0.9"
            ]
        );
        assert_eq!(
            t.values,
            [
                ("seed".to_string(), "2".to_string()),
                ("lambda-distance".to_string(), "0.9".to_string())
            ]
        );
    }

    #[test]
    fn the_axes_order_is_the_files_not_the_alphabets() {
        let s = parse(
            "name = \"z\"\ncommand = \"front\"\n[axes]\nzeta = [1]\nalpha = [\"a\", \"b\"]\n",
        )
        .unwrap();
        let names: Vec<&str> = s.tasks().iter().map(|t| t.name.as_str()).collect();
        assert_eq!(names, ["zeta-1_alpha-a", "zeta-1_alpha-b"]);
        assert!(s.fixed.is_empty());
    }

    #[test]
    fn booleans_are_bare_flags_and_numbers_print_round_trip() {
        let s = parse(
            "name = \"b\"\ncommand = \"robustness\"\n[fixed]\nfast = true\nslow = false\n\
             [axes]\nverbose = [true, false]\nx = [1e-7, -0.5, 2.0, 1e300]\n",
        )
        .unwrap();
        let t = &s.tasks()[0];
        assert_eq!(t.name, "verbose-true_x-1e-7");
        assert_eq!(t.args, ["--fast", "--verbose", "--x", "1e-7"]);
        let t = &s.tasks()[5];
        assert_eq!(t.name, "verbose-false_x--0.5");
        assert_eq!(t.args, ["--fast", "--x", "-0.5"]);
        assert_eq!(s.tasks()[6].name, "verbose-false_x-2");
        assert_eq!(s.tasks()[7].name, "verbose-false_x-1e300");
    }

    fn refused(text: &str, needle: &str) {
        let e = parse(text).expect_err(text);
        assert!(e.contains(needle), "wanted {needle:?} in {e:?}");
        assert!(!e.contains('\n'), "{e:?}");
        assert!(e.starts_with("s.toml"), "{e}");
    }

    #[test]
    fn bad_files_are_refused_with_one_line_naming_the_problem() {
        let head = "name = \"n\"\ncommand = \"optimize\"\n";
        refused(
            &format!("{head}[axes]\nseed = [1]\nextra = 1\n[other]\n"),
            "unknown field `other`",
        );
        refused(
            "name = \"n\"\ncommand = \"optimize\"\n",
            "missing field `axes`",
        );
        refused(&format!("{head}[axes]\n"), "[axes] is empty");
        refused(
            &format!("{head}[axes]\nseed = []\n"),
            "axes.seed is an empty list",
        );
        refused(
            &format!("{head}[axes]\nseed = 3\n"),
            "axes.seed must be a list",
        );
        refused(
            &format!("{head}[fixed]\nseed = 1\n[axes]\nseed = [1, 2]\n"),
            "--seed is both in [fixed] and in [axes]",
        );
        for f in ["out", "resume", "threads", "quiet"] {
            refused(
                &format!("{head}[fixed]\n{f} = 1\n[axes]\nseed = [1]\n"),
                &format!("fixed.{f}: --{f} is set by the sweep itself"),
            );
            refused(
                &format!("{head}[axes]\n{f} = [1]\n"),
                &format!("axes.{f}: --{f} is set by the sweep"),
            );
        }
        refused(
            &format!("{head}[fixed]\nhelp = true\n[axes]\nseed = [1]\n"),
            "--help does not run the command",
        );
        refused(
            &format!("{head}[fixed]\nseed = [1, 2]\n[axes]\nx = [1]\n"),
            "fixed.seed is a list",
        );
        refused(
            &format!("{head}[fixed]\nt = {{ a = 1 }}\n[axes]\nx = [1]\n"),
            "fixed.t is a table",
        );
        refused(
            &format!("{head}[axes]\nx = [1, [2]]\n"),
            "axes.x[1] is a list",
        );
        refused(
            &format!("{head}[axes]\nx = [1979-05-27]\n"),
            "a date-time is not a flag value",
        );
        refused(&format!("{head}[axes]\nx = [nan]\n"), "not a finite number");
        refused(
            &format!("{head}[axes]\nseed = [1, 1]\n"),
            "tasks 0 and 1 would both be named seed-1",
        );
        refused(
            &format!("{head}[axes]\nx = [1, 1.0]\n"),
            "would both be named x-1",
        );
        refused(
            &format!("{head}[axes]\ncase = [\"a/b\"]\n"),
            "\"case-a/b\", which is not a safe directory name",
        );
        refused(
            &format!("{head}[axes]\ncase = [\"a b\"]\n"),
            "not a safe directory name",
        );
        refused(
            &format!("{head}[axes]\nlambda_distance = [1]\n"),
            "write it as on the command line: lambda-distance",
        );
        refused(
            "name = \"../up\"\ncommand = \"optimize\"\n[axes]\nseed = [1]\n",
            "name = \"../up\" is not a safe directory name",
        );
        refused(
            "name = \".hidden\"\ncommand = \"optimize\"\n[axes]\nseed = [1]\n",
            "not a safe directory name",
        );
        refused(
            "name = \"n\"\ncommand = \"evaluate\"\n[axes]\nseed = [1]\n",
            "command = \"evaluate\": expected",
        );
        refused("name = 3\n", "s.toml:1: invalid type");
        refused("name = \"n\"\ncommand = \n", "s.toml:2:");
        let long = "x".repeat(300);
        refused(
            &format!("{head}[axes]\nseed = [\"{long}\"]\n"),
            "not a safe directory name",
        );
    }

    #[test]
    fn safe_names_and_shell_quoting() {
        assert!(is_safe_name("seed-1_lambda-distance-0.55"));
        assert!(is_safe_name("x--0.5"));
        for bad in ["", ".", "..", "-x", "a/b", "a b", "é", "a\nb", "a$b"] {
            assert!(!is_safe_name(bad), "{bad:?}");
        }
        assert_eq!(shell_quote("a b"), "'a b'");
        assert_eq!(shell_quote("it's"), r"'it'\''s'");
        assert_eq!(shell_quote(""), "''");
        assert_eq!(shell_quote("/tmp/x-1.5"), "/tmp/x-1.5");
        assert_eq!(shell_quote("$HOME"), "'$HOME'");
    }
}
