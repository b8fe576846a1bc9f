//! Helpers shared by the subcommands: loading designs as bad-input-aware errors, the actuator
//! data source, thread pools, output paths.

use std::path::{Path, PathBuf};

use anyhow::Context;

use crate::actuators::{ActuatorTable, CacheStatus, Selection, Variant, DEFAULT_CACHE_DIR};
use crate::design::{ActuatorSource, Design, ResolvedDesign};
use crate::error::bad_input;

/// Design name: the file stem (`models/designs/nominal.toml` → `nominal`).
pub fn design_name(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "design".into())
}

/// The Stage-1 actuator table with the given rules: loaded from the cache under
/// [`DEFAULT_CACHE_DIR`] (relative to the working directory), or built (a fraction of a second)
/// and cached on first use. A cache that cannot be written is a warning on stderr, not an error.
pub fn actuator_table(
    selection: Selection,
    variant: Variant,
) -> anyhow::Result<std::sync::Arc<ActuatorTable>> {
    let (table, status) =
        ActuatorTable::load_or_build(Path::new(DEFAULT_CACHE_DIR), selection, variant)
            .context("cannot build the Stage-1 actuator table")?;
    if let CacheStatus::NotWritten(e) = status {
        eprintln!("fivebar: warning: the Stage-1 table was built but not cached: {e}");
    }
    Ok(std::sync::Arc::new(table))
}

/// The Stage-1 actuator data used when a design gives no mass/efficiency overrides (the
/// reference table).
pub fn actuator_source() -> anyhow::Result<Box<dyn ActuatorSource>> {
    let table = actuator_table(Selection::Reference, Variant::Reference)?;
    Ok(Box::new(table))
}

/// Read, validate and resolve a design file; every problem is bad input (exit code 2).
pub fn load_design(path: &Path, source: &dyn ActuatorSource) -> anyhow::Result<ResolvedDesign> {
    let design = Design::from_file(path).map_err(|e| bad_input(e.to_string()))?;
    design
        .resolve(source)
        .map_err(|e| bad_input(format!("{}: {e}", path.display())))
}

/// The most evaluation threads a command accepts: far above any core count this runs on, and
/// low enough that the operating system can always start them.
pub const MAX_THREADS: usize = 1024;

/// The largest `--popsize` accepted (optimize, cmaes-bench): far above useful values (IPOP from
/// λ = 8 reaches 8·2⁹ = 4096), low enough that a population always fits in memory.
pub const MAX_POPSIZE: usize = 100_000;

/// Check a `--threads` value: 1 to [`MAX_THREADS`], or `None` for one per core.
pub fn check_threads(threads: Option<usize>) -> anyhow::Result<()> {
    match threads {
        Some(n) if !(1..=MAX_THREADS).contains(&n) => Err(bad_input(format!(
            "--threads must be between 1 and {MAX_THREADS}, got {n}"
        ))),
        _ => Ok(()),
    }
}

/// A rayon pool with `threads` threads (`None`: one per core), checked with [`check_threads`].
pub fn thread_pool(threads: Option<usize>) -> anyhow::Result<rayon::ThreadPool> {
    check_threads(threads)?;
    let n = threads.unwrap_or(0);
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .context("cannot start the thread pool")
}

/// Check that the parent directory of an output file exists and is writable, before any work.
pub fn check_output_file(path: &Path, flag: &str) -> anyhow::Result<PathBuf> {
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !parent.is_dir() {
        return Err(bad_input(format!(
            "{flag} {}: directory {} does not exist",
            path.display(),
            parent.display()
        )));
    }
    if path.is_dir() {
        return Err(bad_input(format!(
            "{flag} {}: is a directory",
            path.display()
        )));
    }
    crate::fsutil::ensure_writable_dir(&parent).map_err(|e| {
        bad_input(format!(
            "{flag} {}: cannot write in {}: {e}",
            path.display(),
            parent.display()
        ))
    })?;
    Ok(path.to_path_buf())
}

/// Check (and create) an output directory before any work.
pub fn check_output_dir(dir: &Path, flag: &str) -> anyhow::Result<()> {
    crate::fsutil::ensure_writable_dir(dir)
        .map_err(|e| bad_input(format!("{flag} {}: cannot write there: {e}", dir.display())))
}
