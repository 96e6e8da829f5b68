//! Atomic output: every file is written to a temporary file in its target
//! directory, flushed to disk, then renamed over the target, so a reader (or a
//! crash) never sees half a file. An [`OutputLog`] records what a run has
//! written, so a failure part-way can say which files are complete, and
//! [`OutputLog::check`] refuses a whole set of outputs before the first is
//! written when one of them cannot be (a directory in its place, a directory
//! that is missing or refuses new files), so the common failures leave nothing;
//! [`write_set`] does both for a run's whole set of outputs.

#![forbid(unsafe_code)]

use std::io::Write;
use std::path::{Path, PathBuf};

/// A write that failed, with the files the run had completed before it.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {path}: {source}{}", written_note(.written))]
pub struct WriteError {
    /// The file that could not be written (it is left untouched).
    pub path: PathBuf,
    /// The I/O cause.
    #[source]
    pub source: std::io::Error,
    /// Files this run wrote completely before the failure.
    pub written: Vec<PathBuf>,
}

fn written_note(written: &[PathBuf]) -> String {
    if written.is_empty() {
        " (nothing was written)".to_owned()
    } else {
        let list: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
        format!(" (already written: {})", list.join(", "))
    }
}

/// Writes `bytes` to `path` atomically: a temporary file beside it, `fsync`,
/// then rename. On error the target is unchanged and no temporary file remains.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = path.file_name().ok_or_else(|| {
        std::io::Error::new(std::io::ErrorKind::InvalidInput, "path has no file name")
    })?;
    let mut tmp = tempfile::Builder::new()
        .prefix(&format!(".{}.", name.to_string_lossy()))
        .suffix(".tmp")
        .tempfile_in(dir)?;
    tmp.write_all(bytes)?;
    // Outputs are documents for the user, not secrets: the usual file mode, not
    // the 0600 a temporary file is created with.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644))?;
    }
    tmp.as_file().sync_all()?;
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}

/// The files one run has written, in order.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct OutputLog {
    written: Vec<PathBuf>,
}

impl OutputLog {
    /// An empty log.
    pub fn new() -> Self {
        Self::default()
    }

    /// Writes one file atomically and records it; on failure the error lists
    /// what the run had written so far.
    pub fn write(&mut self, path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
        write_atomic(path, bytes).map_err(|source| WriteError {
            path: path.to_owned(),
            source,
            written: self.written.clone(),
        })?;
        self.written.push(path.to_owned());
        Ok(())
    }

    /// Checks, before anything is written, that every one of `paths` can be:
    /// no directory stands where a file goes, and each directory takes a new
    /// file (probed with a temporary file that is removed again). Failures
    /// during the writes themselves (a full disk) remain possible.
    pub fn check(&self, paths: &[PathBuf]) -> Result<(), WriteError> {
        let fail = |path: &Path, source: std::io::Error| WriteError {
            path: path.to_owned(),
            source,
            written: self.written.clone(),
        };
        let mut probed: Vec<&Path> = Vec::new();
        for path in paths {
            if path.is_dir() {
                return Err(fail(
                    path,
                    std::io::Error::new(
                        std::io::ErrorKind::IsADirectory,
                        "a directory is in the way",
                    ),
                ));
            }
            let dir = match path.parent() {
                Some(d) if !d.as_os_str().is_empty() => d,
                _ => Path::new("."),
            };
            if !probed.contains(&dir) {
                tempfile::Builder::new()
                    .prefix(".formwork-probe.")
                    .tempfile_in(dir)
                    .map_err(|e| fail(path, e))?;
                probed.push(dir);
            }
        }
        Ok(())
    }

    /// The files written so far.
    pub fn written(&self) -> &[PathBuf] {
        &self.written
    }
}

/// Writes a run's whole set of outputs, rendered in memory beforehand, into the
/// existing directory `dir` as `(file name, bytes)`: all checked first
/// ([`OutputLog::check`]), then each written atomically, so the common failures
/// leave no new file and the previous set intact. Returns the paths written, in
/// order.
pub fn write_set(dir: &Path, files: &[(&str, Vec<u8>)]) -> Result<Vec<PathBuf>, WriteError> {
    let mut log = OutputLog::new();
    let paths: Vec<PathBuf> = files.iter().map(|(name, _)| dir.join(name)).collect();
    log.check(&paths)?;
    for (path, (_, bytes)) in paths.iter().zip(files) {
        log.write(path, bytes)?;
    }
    Ok(log.written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn write_replaces_the_file_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        std::fs::write(&path, "old").unwrap();
        let mut log = OutputLog::new();
        log.write(&path, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
        assert_eq!(log.written(), std::slice::from_ref(&path));
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 1, "only the target remains");
    }

    #[test]
    fn failed_write_names_the_files_already_written() {
        let dir = tempfile::tempdir().unwrap();
        let mut log = OutputLog::new();
        let good = dir.path().join("good.txt");
        log.write(&good, b"ok").unwrap();
        let bad = dir.path().join("missing-dir").join("bad.txt");
        let err = log.write(&bad, b"x").unwrap_err();
        assert_eq!(err.written, vec![good.clone()]);
        let msg = err.to_string();
        assert!(msg.contains("bad.txt") && msg.contains("good.txt"), "{msg}");
        assert!(!bad.exists());
    }

    #[test]
    fn check_refuses_a_set_with_a_directory_in_the_way_of_its_last_file() {
        let dir = tempfile::tempdir().unwrap();
        let paths = [dir.path().join("a.txt"), dir.path().join("b.txt")];
        std::fs::create_dir(&paths[1]).unwrap();
        let log = OutputLog::new();
        let err = log.check(&paths).unwrap_err();
        assert_eq!(err.path, paths[1]);
        assert_eq!(err.source.kind(), std::io::ErrorKind::IsADirectory);
        assert!(err.to_string().ends_with("(nothing was written)"), "{err}");
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(left.len(), 1, "only the blocking directory: {left:?}");
    }

    #[test]
    fn a_set_whose_second_file_is_blocked_leaves_the_previous_set() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("a.txt"), "old").unwrap();
        std::fs::create_dir(dir.path().join("b.txt")).unwrap();
        let files = [("a.txt", b"new".to_vec()), ("b.txt", b"new".to_vec())];
        let err = write_set(dir.path(), &files).unwrap_err();
        assert_eq!(err.path, dir.path().join("b.txt"));
        assert!(err.written.is_empty(), "{err}");
        assert_eq!(
            std::fs::read_to_string(dir.path().join("a.txt")).unwrap(),
            "old"
        );
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
        std::fs::remove_dir(dir.path().join("b.txt")).unwrap();
        let written = write_set(dir.path(), &files).unwrap();
        assert_eq!(
            written,
            [dir.path().join("a.txt"), dir.path().join("b.txt")]
        );
        assert_eq!(
            std::fs::read_to_string(dir.path().join("b.txt")).unwrap(),
            "new"
        );
    }

    #[test]
    fn check_refuses_a_missing_directory_and_passes_a_writable_one() {
        let dir = tempfile::tempdir().unwrap();
        let log = OutputLog::new();
        let missing = dir.path().join("no").join("x.txt");
        assert_eq!(
            log.check(std::slice::from_ref(&missing))
                .unwrap_err()
                .source
                .kind(),
            std::io::ErrorKind::NotFound
        );
        log.check(&[dir.path().join("x.txt"), dir.path().join("y.txt")])
            .unwrap();
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            0,
            "the probe leaves nothing"
        );
    }
}
