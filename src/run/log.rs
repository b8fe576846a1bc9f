//! The append-only logs of a run (`samples.csv`, `generations.csv`): rows are appended to a
//! partial file while the run goes on, its length is recorded in every checkpoint, a resume
//! cuts rows written after the last checkpoint off, and the published file is written
//! atomically when the run ends or is interrupted.

use std::fs::OpenOptions;
use std::io::Write;
use std::path::{Path, PathBuf};

use super::error::RunError;
use crate::fsutil::{copy_atomic, csv_text, write_atomic_str};

/// One append-only log.
#[derive(Debug, Clone)]
pub struct AppendLog {
    path: PathBuf,
    bytes: u64,
}

impl AppendLog {
    /// A new log at `path` holding the CSV header `header`.
    pub(crate) fn create<S: AsRef<str>>(
        path: PathBuf,
        header: &[S],
    ) -> Result<AppendLog, RunError> {
        let text = csv_text([header.iter().map(AsRef::as_ref).collect::<Vec<&str>>()]);
        write_atomic_str(&path, &text).map_err(|e| RunError::io(&path, "write", e))?;
        Ok(AppendLog {
            bytes: text.len() as u64,
            path,
        })
    }

    /// The log at `path`, cut back to the `bytes` its checkpoint records (rows written after
    /// the last checkpoint are dropped; they are written again when the run goes on).
    pub fn resume(path: PathBuf, bytes: u64) -> Result<AppendLog, RunError> {
        let f = OpenOptions::new()
            .write(true)
            .open(&path)
            .map_err(|e| RunError::io(&path, "open to resume", e))?;
        let have = f
            .metadata()
            .map_err(|e| RunError::io(&path, "read", e))?
            .len();
        if have < bytes {
            return Err(RunError::File {
                path,
                message: format!(
                    "shorter ({have} bytes) than the checkpoint records ({bytes} bytes): cannot resume"
                ),
            });
        }
        f.set_len(bytes)
            .map_err(|e| RunError::io(&path, "cut back", e))?;
        Ok(AppendLog { path, bytes })
    }

    /// Append `text`; returns the log's new length \[bytes\].
    pub(crate) fn append(&mut self, text: &str) -> Result<u64, RunError> {
        let mut f = OpenOptions::new()
            .append(true)
            .open(&self.path)
            .map_err(|e| RunError::io(&self.path, "append to", e))?;
        f.write_all(text.as_bytes())
            .map_err(|e| RunError::io(&self.path, "append to", e))?;
        self.bytes = f
            .metadata()
            .map_err(|e| RunError::io(&self.path, "read", e))?
            .len();
        Ok(self.bytes)
    }

    /// Append CSV rows; returns the log's new length \[bytes\].
    pub(crate) fn append_rows<R, F>(
        &mut self,
        rows: impl IntoIterator<Item = R>,
    ) -> Result<u64, RunError>
    where
        R: IntoIterator<Item = F>,
        F: AsRef<[u8]>,
    {
        self.append(&csv_text(rows))
    }

    /// The log's length \[bytes\] (what a checkpoint records).
    pub(crate) fn bytes(&self) -> u64 {
        self.bytes
    }

    /// Copy the log to its published name `to`, atomically (file to file: a default run's
    /// samples are 26 MB, which reading them into memory added to the run's peak).
    pub(crate) fn publish(&self, to: &Path) -> Result<(), RunError> {
        // A missing log is named as such, not as a failed write of `to`.
        std::fs::metadata(&self.path).map_err(|e| RunError::io(&self.path, "read", e))?;
        copy_atomic(&self.path, to).map_err(|e| RunError::io(to, "write", e))
    }

    /// Remove the partial log (the run is final).
    pub(crate) fn remove(self) {
        let _ = std::fs::remove_file(&self.path);
    }
}
