//! The checkpoint of a run (`checkpoint.json`, the whole state of the search, written
//! atomically after every generation) and the checks that decide whether a run can be resumed:
//! the same for every search, with the search's own checks added by its [`RunKind`].

use std::fs;
use std::path::Path;

use serde::de::DeserializeOwned;
use serde::Serialize;

use super::config::read_config;
use super::error::RunError;
use super::files;

/// What the run layer needs to know about a kind of run (`optimize`, `front`).
pub trait RunKind {
    /// The run's configuration (`config.toml`).
    type Config: Serialize + DeserializeOwned + PartialEq + Sync;
    /// The run's checkpoint (`checkpoint.json`).
    type Checkpoint: Serialize + DeserializeOwned;
    /// The command's name (`optimize`).
    const COMMAND: &'static str;
    /// What a `config.toml` of this kind is called in messages (`run configuration`).
    const CONFIG_NAME: &'static str;
    /// The search's own output files (besides the run layer's), whose stale temporaries a
    /// lock removes.
    const WRITTEN: &'static [&'static str];

    /// Whether `dir`'s `config.toml` is of this kind (it parses as [`RunKind::Config`]).
    fn recognises(dir: &Path) -> bool {
        read_config::<Self::Config>(dir, Self::CONFIG_NAME).is_ok()
    }
    /// Check a configuration's values.
    fn validate(config: &Self::Config) -> Result<(), String>;
    /// The configuration the run was started with.
    fn config_of(cp: &Self::Checkpoint) -> &Self::Config;
    /// Whether the run is final (all outputs written; it cannot be resumed).
    fn complete(cp: &Self::Checkpoint) -> bool;
    /// The lengths of `.samples.partial.csv` and `.generations.partial.csv` it records \[bytes\].
    fn log_bytes(cp: &Self::Checkpoint) -> [u64; 2];
    /// The run's wall time over its sessions when it was written \[s\].
    fn elapsed_s(cp: &Self::Checkpoint) -> f64;
    /// The search's own checks of a checkpoint against its configuration.
    fn check(cp: &Self::Checkpoint, config: &Self::Config) -> Result<(), String> {
        let _ = (cp, config);
        Ok(())
    }
}

/// Whether `dir` holds a run: a checkpoint, written after the first generation. A directory with
/// only a `config.toml` and partial logs (a process that died before its first generation ended)
/// holds no result and may be reused.
pub fn is_run_dir(dir: &Path) -> bool {
    dir.join(files::CHECKPOINT).is_file()
}

/// Read `checkpoint.json` of a run directory as a `T`.
pub(crate) fn load<T: DeserializeOwned>(dir: &Path) -> Result<T, RunError> {
    let path = dir.join(files::CHECKPOINT);
    let bytes = fs::read(&path).map_err(|e| RunError::io(&path, "read", e))?;
    serde_json::from_slice(&bytes).map_err(|e| RunError::File {
        path,
        message: format!("not a valid checkpoint: {e}"),
    })
}

/// Write `checkpoint.json` atomically.
pub(crate) fn save<T: Serialize>(dir: &Path, cp: &T) -> Result<(), RunError> {
    let path = dir.join(files::CHECKPOINT);
    let bytes = serde_json::to_vec(cp).map_err(|e| RunError::File {
        path: path.clone(),
        message: format!("cannot serialise the checkpoint: {e}"),
    })?;
    crate::fsutil::write_atomic(&path, &bytes).map_err(|e| RunError::io(&path, "write", e))
}

/// The configuration and checkpoint of the run in `dir` if it can be resumed, else why not
/// ([`RunError::NoSuchDir`], [`RunError::NotResumable`] with the reason).
pub fn check_resumable<K: RunKind>(dir: &Path) -> Result<(K::Config, K::Checkpoint), RunError> {
    let at = |why: String| RunError::NotResumable {
        dir: dir.to_path_buf(),
        why,
    };
    if !dir.is_dir() {
        return Err(RunError::NoSuchDir {
            dir: dir.to_path_buf(),
        });
    }
    if !is_run_dir(dir) {
        return Err(at(format!(
            "not a run directory, or a run that never finished a generation (no {})",
            files::CHECKPOINT
        )));
    }
    if !K::recognises(dir) {
        return Err(at(format!(
            "not a {} run directory (its {} is not a fivebar {} {})",
            K::COMMAND,
            files::CONFIG,
            K::COMMAND,
            K::CONFIG_NAME
        )));
    }
    let cp: K::Checkpoint = load(dir).map_err(|e| at(e.to_string()))?;
    if K::complete(&cp) {
        return Err(at(
            "this run is finished; its results are final (start a new run in another directory)"
                .into(),
        ));
    }
    let cfg: K::Config = read_config(dir, K::CONFIG_NAME).map_err(|e| at(e.to_string()))?;
    if &cfg != K::config_of(&cp) {
        return Err(at(format!(
            "{} differs from the configuration the run was started with; restore it or start a \
             new run",
            files::CONFIG
        )));
    }
    K::validate(&cfg).map_err(|e| at(format!("{}: {e}", files::CONFIG)))?;
    K::check(&cp, &cfg).map_err(|e| at(format!("{}: {e}", files::CHECKPOINT)))?;
    let [samples, generations] = K::log_bytes(&cp);
    for (name, len) in [
        (files::SAMPLES_PARTIAL, samples),
        (files::GENERATIONS_PARTIAL, generations),
    ] {
        let have = fs::metadata(dir.join(name))
            .map_err(|_| at(format!("{name} is missing")))?
            .len();
        if have < len {
            return Err(at(format!(
                "{name} is shorter ({have} bytes) than the checkpoint records ({len} bytes)"
            )));
        }
    }
    Ok((cfg, cp))
}
