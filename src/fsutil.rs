//! File helpers shared by every command: atomic writes, so that no output is ever left
//! half-written.

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// Write `bytes` to `path` atomically: write a temporary file in the same directory, flush it to
/// disk, then rename it over `path`. On error the temporary file is removed and `path` is left
/// as it was.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    replace_via_temp(path, |tmp| {
        let mut f = fs::File::create(tmp)?;
        f.write_all(bytes)?;
        f.sync_all()
    })
}

/// Copy the file `from` to `to` atomically, as [`write_atomic`] writes. The bytes go file to
/// file (the kernel's copy), never through memory: a run's published logs are tens of MB.
pub(crate) fn copy_atomic(from: &Path, to: &Path) -> io::Result<()> {
    replace_via_temp(to, |tmp| {
        fs::copy(from, tmp)?;
        fs::File::open(tmp)?.sync_all()
    })
}

/// Let `fill` write and flush the temporary sibling of `path`, then rename it over `path`; on
/// any error remove the temporary file and leave `path` as it was.
fn replace_via_temp(path: &Path, fill: impl FnOnce(&Path) -> io::Result<()>) -> io::Result<()> {
    let tmp = temp_path(path);
    let result = fill(&tmp).and_then(|()| fs::rename(&tmp, path));
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// [`write_atomic`] of an output: the error names the file.
pub(crate) fn write_output(path: &Path, text: &str) -> Result<(), crate::error::OutputError> {
    write_atomic_str(path, text).map_err(|source| crate::error::OutputError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// [`write_atomic`] for text.
pub fn write_atomic_str(path: &Path, text: &str) -> io::Result<()> {
    write_atomic(path, text.as_bytes())
}

/// The temporary sibling used by [`write_atomic`]: `.<name>.tmp-<pid>` in the same directory.
fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = format!(".{name}.tmp-{}", std::process::id());
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.join(tmp),
        _ => PathBuf::from(tmp),
    }
}

/// CSV text of `records`, each a row of fields already formatted as they are to appear
/// (numbers as shortest round-trip decimals, so that they read back exactly), written with the
/// csv crate: comma-separated, `\n`-terminated, a field quoted only when it holds a comma, a
/// quote or a line break.
pub(crate) fn csv_text<R, F>(records: impl IntoIterator<Item = R>) -> String
where
    R: IntoIterator<Item = F>,
    F: AsRef<[u8]>,
{
    let mut w = csv::WriterBuilder::new()
        .flexible(true)
        .from_writer(Vec::new());
    for r in records {
        w.write_record(r)
            .expect("writing CSV to memory cannot fail");
    }
    let bytes = w.into_inner().expect("flushing CSV to memory cannot fail");
    String::from_utf8(bytes).expect("the fields are UTF-8")
}

/// Create `dir` (and parents) and check that a file can be written in it. Used to reject an
/// unwritable output directory before any work starts.
pub fn ensure_writable_dir(dir: &Path) -> io::Result<()> {
    fs::create_dir_all(dir)?;
    let probe = dir.join(format!(".fivebar-write-test-{}", std::process::id()));
    fs::write(&probe, b"")?;
    fs::remove_file(&probe)
}

/// Why a path cannot be an output file.
#[derive(Debug, thiserror::Error)]
pub enum OutputPathError {
    /// Its directory does not exist.
    #[error("directory {} does not exist", .0.display())]
    NoDir(PathBuf),
    /// It is a directory.
    #[error("is a directory")]
    IsDir,
    /// Nothing can be written in its directory.
    #[error("cannot write in {}: {source}", dir.display())]
    NotWritable { dir: PathBuf, source: io::Error },
}

/// Check that `path` can be written as an output file, before any work: its directory exists
/// and is writable, and it is not a directory.
pub fn check_output_file(path: &Path) -> Result<(), OutputPathError> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        return Err(OutputPathError::NoDir(dir));
    }
    if path.is_dir() {
        return Err(OutputPathError::IsDir);
    }
    ensure_writable_dir(&dir).map_err(|source| OutputPathError::NotWritable { dir, source })
}

/// True if `a` and `b` name the same file: equal once the directory part is resolved (`./x`
/// and `x`, `d/../x` and `x`, a symlinked directory), or, for existing files, the same file
/// after following symlinks. A path whose directory does not exist is compared as given.
pub fn same_path(a: &Path, b: &Path) -> bool {
    resolved(a) == resolved(b)
}

/// `path` canonicalised if it exists, else its canonical directory joined with its file name.
fn resolved(path: &Path) -> PathBuf {
    if let Ok(p) = path.canonicalize() {
        return p;
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    match (dir.canonicalize(), path.file_name()) {
        (Ok(d), Some(name)) => d.join(name),
        _ => path.to_path_buf(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_path_sees_through_spelling_and_symlinks() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        fs::create_dir(d.join("sub")).unwrap();
        fs::write(d.join("a.toml"), "").unwrap();
        assert!(same_path(&d.join("a.toml"), &d.join("sub/../a.toml")));
        assert!(same_path(&d.join("new.csv"), &d.join("sub/../new.csv")));
        assert!(!same_path(&d.join("a.toml"), &d.join("b.toml")));
        std::os::unix::fs::symlink(d.join("a.toml"), d.join("link.toml")).unwrap();
        assert!(same_path(&d.join("a.toml"), &d.join("link.toml")));
    }

    #[test]
    fn csv_text_quotes_only_what_needs_it() {
        let text = csv_text([
            vec!["a", "1.5", ""],
            vec!["x, y", "say \"hi\"", "two\nlines"],
        ]);
        assert_eq!(text, "a,1.5,\n\"x, y\",\"say \"\"hi\"\"\",\"two\nlines\"\n");
    }

    #[test]
    fn atomic_write_replaces_and_leaves_no_temp() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_atomic_str(&p, "one").unwrap();
        write_atomic_str(&p, "two").unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "two");
        let names: Vec<_> = fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "{names:?}");
    }

    #[test]
    fn failed_write_leaves_target_untouched() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("no/such/dir/a.txt");
        assert!(write_atomic_str(&missing, "x").is_err());
        assert!(!missing.exists());
    }

    #[test]
    fn copy_atomic_copies_every_byte_and_a_failed_copy_leaves_the_target() {
        let dir = tempfile::tempdir().unwrap();
        let (from, to) = (dir.path().join("log.csv"), dir.path().join("out.csv"));
        // Larger than any buffer a copy might use, and not a multiple of a page.
        let bytes: Vec<u8> = (0..3_000_001u32).map(|i| (i * 7 % 251) as u8).collect();
        fs::write(&from, &bytes).unwrap();
        fs::write(&to, "old").unwrap();
        copy_atomic(&from, &to).unwrap();
        assert_eq!(fs::read(&to).unwrap(), bytes);
        assert!(copy_atomic(&dir.path().join("missing.csv"), &to).is_err());
        assert_eq!(fs::read(&to).unwrap(), bytes);
        let names: Vec<_> = fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 2, "no temporary file left: {names:?}");
    }
}
