//! Helpers shared by the subcommands: loading designs as bad-input-aware errors, the Stage-1
//! table (with the cache warning on stderr), output paths.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use fivebar::actuators::{ActuatorTable, Selection, Variant};
pub use fivebar::design::design_name;
use fivebar::design::{ActuatorSource, ResolvedDesign};
use fivebar::error::{bad_input, ConfigError};
use fivebar::run::{Reproduce, RunError, Search, Start};
use fivebar::sim::audit::Physics;
use fivebar::sim::cost::Energy;
use fivebar::sim::Scoring;

/// The Stage-1 table a design without mass/efficiency overrides is resolved against (the
/// reference rules, from the shared cache: [`ActuatorTable::cached`]).
pub fn actuator_table_reference() -> anyhow::Result<Arc<ActuatorTable>> {
    ActuatorTable::cached(Selection::Reference, Variant::Reference)
}

/// Read, validate and resolve a design file; every problem is bad input (exit code 2).
pub fn load_design(path: &Path, source: &dyn ActuatorSource) -> anyhow::Result<ResolvedDesign> {
    fivebar::design::load(path, source).map_err(|e| bad_input(e.to_string()))
}

/// The scoring flags of `evaluate` and `batch`: λ1, the physics mode and the extra audit.
#[derive(Debug, Clone, clap::Args)]
pub struct ScoringArgs {
    /// Weight of distance in the cost, λ1 (λ2 = 1 − λ1).
    #[arg(long, default_value_t = fivebar::sim::cost::LAMBDA_DISTANCE, allow_negative_numbers = true)]
    pub lambda_distance: f64,
    /// strict: the hips driven by their DC motors (current and voltage limits) and a jump the
    /// physics audit finds non-physical infeasible; strict-ideal: the same with the published
    /// ideal torque source; reference: the published pipeline exactly (ideal source, the audit
    /// reported and rejecting nothing).
    #[arg(long, value_enum, default_value_t = Physics::Strict)]
    pub physics: Physics,
    /// Extra audit: `timestep` re-simulates each jump at a quarter of the time step (control
    /// held over four substeps) and reports the change in distance and energy (4× the cost).
    #[arg(long, value_enum, value_name = "WHAT")]
    pub audit: Option<ExtraAudit>,
    /// The energy E of the cost: mechanical (the paper's positive work at the hips) or
    /// electrical (what the motors draw); both are reported.
    #[arg(long, value_enum, default_value_t = Energy::Mechanical)]
    pub energy: Energy,
    /// A search's margin on the flight rise in m (strict physics): a jump rising less than the
    /// audit's 1 cm plus this is infeasible. 0: the audit's verdict alone; a run's
    /// `rise_margin_m` reproduces its samples.csv rows.
    #[arg(long, value_name = "M", default_value_t = 0.0)]
    pub rise_margin: f64,
}

/// What `--audit` adds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ExtraAudit {
    /// The quarter-time-step re-simulation.
    Timestep,
}

impl ScoringArgs {
    /// The checked scoring (λ1 out of range is bad input).
    pub fn scoring(&self) -> anyhow::Result<Scoring> {
        fivebar::codesign::setup::scoring(
            self.lambda_distance,
            self.physics,
            self.energy,
            self.audit == Some(ExtraAudit::Timestep),
            self.rise_margin,
        )
        .map_err(flag_error)
    }
}

/// Check that an output file can be written, before any work; the error names `flag`.
pub fn check_output_file(path: &Path, flag: &str) -> anyhow::Result<()> {
    fivebar::fsutil::check_output_file(path)
        .map_err(|e| bad_input(format!("{flag} {}: {e}", path.display())))
}

/// Check (and create) an output directory before any work.
pub fn check_output_dir(dir: &Path, flag: &str) -> anyhow::Result<()> {
    fivebar::fsutil::ensure_writable_dir(dir)
        .map_err(|e| bad_input(format!("{flag} {}: cannot write there: {e}", dir.display())))
}

/// The flag that sets a configuration key: `--` and the key with `-` for `_`, except where the
/// command line spells it otherwise.
pub fn flag(key: &str) -> String {
    match key {
        "max_evaluations" => "--max-evals".into(),
        "robust_samples" => "--robust".into(),
        "max_energy_j" => "--max-energy".into(),
        "rise_margin_m" => "--rise-margin".into(),
        _ => format!("--{}", key.replace('_', "-")),
    }
}

/// A help text with every `{key}` named as its flag.
pub fn key_help(text: &str) -> String {
    fivebar::error::render_keys(text, &flag)
}

/// Set `cfg.field` from every flag `args.flag` given, in order, and note the first flag given in
/// `first` (a `&str` option): `apply_flags!(args, cfg, first; seed => seed, max_evals =>
/// max_evaluations)`.
macro_rules! apply_flags {
    ($args:expr, $cfg:expr, $first:expr; $($flag:ident => $field:ident),* $(,)?) => {
        $(
            if let Some(v) = $args.$flag.clone() {
                $cfg.$field = v;
                $first = $first.or(Some(stringify!($flag)));
            }
        )*
    };
}
pub(crate) use apply_flags;

/// A configuration error as the command line gives it: bad input naming the flags.
pub fn flag_error(e: ConfigError) -> anyhow::Error {
    bad_input(e.render(&flag, " "))
}

/// A run-directory error with the flag that named the directory: `--out` for a new run,
/// `--resume` for a run to continue. Everything but a failing file is bad input.
pub fn run_error(e: RunError) -> anyhow::Error {
    match e.line_naming(&|arg, dir| format!("--{arg} {}", dir.display())) {
        Some(line) => bad_input(line),
        None => anyhow::Error::new(e),
    }
}

/// A run-directory error met while running a sweep task (its directory is the sweep's).
pub fn run_error_of_task(e: &RunError) -> anyhow::Error {
    if e.is_bad_input() {
        bad_input(e.to_string())
    } else {
        anyhow::anyhow!("{e}")
    }
}

/// The message of the first Ctrl-C of a run command (`optimize`, `front`).
pub const INTERRUPT_MESSAGE: &str =
    "fivebar: interrupted, stopping after this generation (resume with --resume)";

/// The flags every run command has besides its configuration.
#[derive(Debug, Clone, clap::Args)]
pub struct RunFlags {
    /// Evaluation threads (default: one per core). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output directory (default results/CASE-SEED, front-CASE-SEED for a front, with a
    /// suffix if that holds a run).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Continue the interrupted run in DIR (its configuration is read from DIR/config.toml).
    #[arg(long, value_name = "DIR", conflicts_with = "out")]
    pub resume: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// The flags `fivebar evaluate` needs besides λ1 to score as a run did: its physics unless
/// strict (evaluate's default), its energy unless mechanical.
pub fn evaluate_flags(physics: Physics, energy: Energy) -> String {
    let mut f = String::new();
    if physics != Physics::Strict {
        f.push_str(&format!(" --physics {}", physics.name()));
    }
    if energy != Energy::Mechanical {
        f.push_str(&format!(" --energy {}", energy.name()));
    }
    f
}

/// Run a search command: resume the run `--resume` names (refused if `config_flag`, a
/// configuration flag, is given) or start a new one with `config` (validated first) in
/// `--out` or the first free default directory; print its report. Returns the run's directory
/// and outcome; a run stopped by Ctrl-C is an [`fivebar::error::Interrupted`] error.
pub fn run_search<S: Search>(
    flags: &RunFlags,
    config: S::Config,
    config_flag: Option<&str>,
    validate: impl Fn(&S::Config) -> Result<(), ConfigError>,
    reproduce: impl Fn(&S::Config) -> Reproduce,
) -> anyhow::Result<(PathBuf, S::Outcome)> {
    fivebar::parallel::check_threads(flags.threads).map_err(flag_error)?;
    let start = match (&flags.resume, config_flag) {
        (Some(dir), Some(flag)) => {
            return Err(bad_input(format!(
                "{flag} cannot be combined with --resume: the run's configuration is in {}",
                dir.join(fivebar::run::files::CONFIG).display()
            )))
        }
        (Some(dir), None) => Start::Resume(dir.clone()),
        (None, _) => {
            validate(&config).map_err(flag_error)?;
            let out = flags.out.clone();
            Start::New { config, out }
        }
    };
    let stop = fivebar::run::interrupt::stop_flag(INTERRUPT_MESSAGE);
    let (dir, outcome) =
        fivebar::run::launch::<S>(start, flags.threads, flags.quiet, stop, reproduce)
            .map_err(|e| e.worded(run_error))?;
    if let Some(generations) = S::interrupted(&outcome) {
        return Err(anyhow::Error::new(fivebar::error::Interrupted(format!(
            "interrupted after {generations} generations; the outputs so far are in {}; continue \
             with --resume {}",
            dir.display(),
            dir.display()
        ))));
    }
    Ok((dir, outcome))
}

#[cfg(test)]
mod tests {
    use super::flag;

    /// docs/reference.md's tables of the defaults of `optimize` and `front`, their keys named as
    /// flags.
    fn defaults_tables() -> [(&'static str, String); 2] {
        [
            (
                "optimize",
                fivebar::optimize::config::table(&flag, "`--preset reference`"),
            ),
            ("front", fivebar::front::config::table(&flag)),
        ]
    }

    /// The block of docs/reference.md between `<!-- defaults: NAME -->` and
    /// `<!-- end defaults -->`.
    fn block(doc: &str, name: &str) -> Option<(usize, usize)> {
        let open = format!("<!-- defaults: {name} -->\n");
        let start = doc.find(&open)? + open.len();
        let end = start + doc[start..].find("<!-- end defaults -->")?;
        Some((start, end))
    }

    /// The tables of defaults in docs/reference.md are the configurations' own. After changing a
    /// default or a description, rewrite them with `FIVEBAR_BLESS=1 cargo test --release --bin
    /// fivebar reference_tables`.
    #[test]
    fn the_reference_tables_of_defaults_are_the_configurations_own() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/reference.md");
        let mut doc = std::fs::read_to_string(&path).expect("docs/reference.md");
        let bless = std::env::var_os("FIVEBAR_BLESS").is_some();
        for (name, table) in defaults_tables() {
            let (start, end) = block(&doc, name).unwrap_or_else(|| {
                panic!("docs/reference.md has no block <!-- defaults: {name} -->")
            });
            if bless {
                doc.replace_range(start..end, &table);
            } else {
                assert_eq!(
                    &doc[start..end],
                    table,
                    "docs/reference.md's defaults of {name} differ from the code's; rewrite them with \
                     FIVEBAR_BLESS=1 cargo test --release --bin fivebar reference_tables"
                );
            }
        }
        if bless {
            std::fs::write(&path, doc).expect("write docs/reference.md");
        }
        // The tables name real defaults: spot checks against the published set-up (stage2-jump.md
        // §8.3: σ0 0.1, λ 8, seed 5, λ1 0.55) and docs/search.md (explore-refine with λ 16 and the
        // quarter-step confirmation, in 40 000 evaluations).
        let [(_, optimize), (_, front)] = defaults_tables();
        for row in [
            "| `--sigma0` | `0.1` | same |",
            "| `--popsize` | `16` | `8` |",
            "| `--seed` | `5` | same |",
            "| `--lambda-distance` | `0.55` | same |",
            "| `--restarts` | `explore-refine` | `none` |",
            "| `--confirm-timestep` | `true` | `false` |",
            "| `--max-evals` | `40000` | `0` |",
            "| `--max-generations` | `1000` | same |",
            "| `--front-share` | `0.2` | `0` |",
            "| `--schedule` | `halving` | same |",
            "| `--scan` | `coarse` | same |",
        ] {
            assert!(optimize.contains(row), "{row} not in\n{optimize}");
        }
        assert!(front.contains("| `--max-evals` | `8000` |"), "{front}");
    }
}
