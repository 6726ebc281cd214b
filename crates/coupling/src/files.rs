//! The one atomic file writer of the project: the workflow's results and checkpoints and the
//! OpenFOAM exchange files are all written through it, so that a reader (a resumed run, a
//! solver polling its sources) sees the old file or the new one, never a part.

use std::io::Write;
use std::os::unix::fs::PermissionsExt;
use std::path::Path;

/// Writes `bytes` to `path` atomically: into a temporary file beside it (creating the folder
/// if needed), flushed to disk, then renamed over `path`. The file gets the permissions a
/// plain write gives a new file (0666 less the umask), not a temporary file's 0600: an
/// OpenFOAM solver run as another user (`nobody`, without user namespaces) must read the
/// exchange files. On an error `path` is untouched and the error names the file it concerns.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), AtomicWriteError> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let fail = |what: &'static str, at: &Path| {
        let at = at.to_path_buf();
        move |error| AtomicWriteError { what, path: at, error }
    };
    std::fs::create_dir_all(dir).map_err(fail("cannot create folder", dir))?;
    let mut tmp = tempfile::Builder::new()
        .permissions(std::fs::Permissions::from_mode(0o666))
        .tempfile_in(dir)
        .map_err(fail("cannot write in", dir))?;
    tmp.write_all(bytes).map_err(fail("cannot write", path))?;
    tmp.as_file().sync_all().map_err(fail("cannot write", path))?;
    tmp.persist(path).map_err(|e| fail("cannot write", path)(e.error))?;
    Ok(())
}

/// An atomic write that failed: what could not be done, where, and the system's reason.
#[derive(Debug, thiserror::Error)]
#[error("{what} {}: {error}", path.display())]
pub struct AtomicWriteError {
    /// What could not be done ("cannot write", "cannot create folder", ...).
    pub what: &'static str,
    /// The file or folder.
    pub path: std::path::PathBuf,
    /// The system's reason.
    #[source]
    pub error: std::io::Error,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A write replaces the file whole and leaves no temporary file beside it; a folder that
    /// is a file is refused with its name.
    #[test]
    fn a_write_replaces_the_file_whole_and_leaves_nothing_beside_it() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a/b/result.json");
        write_atomically(&path, b"first").unwrap();
        write_atomically(&path, b"second").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second");
        assert_eq!(std::fs::read_dir(path.parent().unwrap()).unwrap().count(), 1);
        let blocked = dir.path().join("a/b/result.json/inside");
        let e = write_atomically(&blocked, b"x").unwrap_err().to_string();
        assert!(e.contains("result.json"), "{e}");
    }

    /// Regression: the atomic writer left its files at a temporary file's 0600, so a
    /// pimpleFoam run as `nobody` could not open the `constant/sources` the orchestrator
    /// (root) wrote. A file written atomically has the mode of a plain write beside it.
    #[test]
    fn an_atomic_write_is_as_readable_as_a_plain_write() {
        let dir = tempfile::tempdir().unwrap();
        let (atomic, plain) = (dir.path().join("atomic"), dir.path().join("plain"));
        write_atomically(&atomic, b"x").unwrap();
        std::fs::write(&plain, b"x").unwrap();
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode(&atomic), mode(&plain));
    }
}
