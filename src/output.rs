//! Writing output files safely: all or nothing.
//!
//! Every file goes to a temporary file in its target's folder first and is
//! renamed into place only once it (and every file written with it) is
//! complete, so an error never leaves a half-written file or clobbers an
//! existing one. A process killed while it writes leaves its temporary
//! file behind ([`is_temporary`] tells one apart), never a partial output.

use std::ffi::OsStr;
use std::io::Write;
use std::path::{Path, PathBuf};

/// How the name of a temporary file begins.
const TEMP_PREFIX: &str = ".dance2gltf-";
/// How the name of a temporary file ends.
const TEMP_SUFFIX: &str = ".part";

/// Whether a file name is one of the temporary files outputs are staged in
/// (`.dance2gltf-*.part`), as a killed run can leave them.
pub fn is_temporary(name: &OsStr) -> bool {
    name.to_str()
        .is_some_and(|n| n.starts_with(TEMP_PREFIX) && n.ends_with(TEMP_SUFFIX))
}

/// A file that could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct OutputError {
    /// The file we meant to write.
    pub path: PathBuf,
    /// The underlying failure.
    #[source]
    pub source: std::io::Error,
}

/// Writes `bytes` to `path` through a temporary file beside it.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_all_atomically(&[(path, bytes)])
}

/// Writes several files that belong together (a .gltf and its .bin): each
/// to a temporary file beside it first, and only when all of them are
/// written, renames them into place.
pub fn write_all_atomically(files: &[(&Path, &[u8])]) -> Result<(), OutputError> {
    let mut staged = Vec::with_capacity(files.len());
    for (path, bytes) in files {
        staged.push((*path, stage(path, bytes)?));
    }
    for (path, tmp) in staged {
        tmp.persist(path).map_err(|e| OutputError {
            path: path.to_path_buf(),
            source: e.error,
        })?;
    }
    Ok(())
}

/// A temporary file in `path`'s folder holding `bytes`, flushed to disk.
fn stage(path: &Path, bytes: &[u8]) -> Result<tempfile::NamedTempFile, OutputError> {
    let err = |source| OutputError {
        path: path.to_path_buf(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(TEMP_PREFIX)
        .suffix(TEMP_SUFFIX)
        .tempfile_in(dir)
        .map_err(err)?;
    tmp.write_all(bytes).map_err(err)?;
    #[cfg(unix)]
    {
        // Temporary files are private; the output is an ordinary file.
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::Permissions::from_mode(0o644);
        tmp.as_file().set_permissions(mode).map_err(err)?;
    }
    tmp.as_file().sync_all().map_err(err)?;
    Ok(tmp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn staged_files_are_known_as_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let tmp = stage(&dir.path().join("out.glb"), b"glb").unwrap();
        assert!(is_temporary(tmp.path().file_name().unwrap()));
        assert!(!is_temporary(OsStr::new("out.glb")));
        assert!(!is_temporary(OsStr::new(".dance2gltf-batch.lock")));
    }
}
