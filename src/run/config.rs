//! A run's `config.toml`: the resolved configuration under a header naming the command that
//! runs it again.

use std::fs;
use std::path::Path;

use serde::de::DeserializeOwned;
use serde::Serialize;

use super::error::RunError;
use super::files;
use crate::fsutil::write_atomic_str;

/// Read `config.toml` of a run directory as a `T` (`what` names it in the error).
pub fn read_config<T: DeserializeOwned>(dir: &Path, what: &str) -> Result<T, RunError> {
    let path = dir.join(files::CONFIG);
    let text = fs::read_to_string(&path).map_err(|_| RunError::NotResumable {
        dir: dir.to_path_buf(),
        why: format!("not a run directory (no {})", files::CONFIG),
    })?;
    toml::from_str(&text).map_err(|e| RunError::File {
        path,
        message: format!(
            "not a valid {what}: {}",
            crate::error::one_line(e.message())
        ),
    })
}

/// Write `config.toml` atomically, under a header naming the line that runs it again (none if
/// `again` is empty).
pub(crate) fn write_config<C: Serialize>(
    dir: &Path,
    command: &str,
    again: &str,
    config: &C,
) -> Result<(), RunError> {
    let path = dir.join(files::CONFIG);
    let header = if again.is_empty() {
        format!("# fivebar {command} run configuration.\n\n")
    } else {
        format!("# fivebar {command} run configuration. The same run again:\n#   {again}\n\n")
    };
    let text = format!(
        "{header}{}",
        toml::to_string(config).map_err(|e| RunError::File {
            path: path.clone(),
            message: format!("cannot serialise the configuration: {e}"),
        })?
    );
    write_atomic_str(&path, &text).map_err(|e| RunError::io(&path, "write", e))
}
