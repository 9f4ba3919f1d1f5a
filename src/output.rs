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

/// Whether two paths name the same file (or are the same path, when
/// either does not exist yet): an output that would replace an input.
pub fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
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

/// Writes a folder of files that belong together (`dir/name` for each
/// `(name, bytes)`): into a temporary folder beside `dir` first, renamed
/// into place only once every file is written, so an error leaves no folder
/// behind. An existing `dir` is an error unless `replace`, in which case it
/// is moved aside, the new folder renamed in and the old one removed.
pub fn write_folder_atomically(
    dir: &Path,
    files: &[(&str, &[u8])],
    replace: bool,
) -> Result<(), OutputError> {
    let err = |path: &Path| {
        let path = path.to_path_buf();
        move |source| OutputError { path, source }
    };
    let parent = match dir.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let tmp = tempfile::Builder::new()
        .prefix(TEMP_PREFIX)
        .suffix(TEMP_SUFFIX)
        .tempdir_in(parent)
        .map_err(err(dir))?;
    for (name, bytes) in files {
        let path = tmp.path().join(name);
        let mut file = std::fs::File::create(&path).map_err(err(&dir.join(name)))?;
        file.write_all(bytes).map_err(err(&dir.join(name)))?;
        file.sync_all().map_err(err(&dir.join(name)))?;
    }
    #[cfg(unix)]
    {
        // Temporary folders are private; the output is an ordinary folder.
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::Permissions::from_mode(0o755);
        std::fs::set_permissions(tmp.path(), mode).map_err(err(dir))?;
    }
    if dir.exists() {
        if !replace {
            return Err(OutputError {
                path: dir.to_path_buf(),
                source: std::io::Error::new(std::io::ErrorKind::AlreadyExists, "it exists"),
            });
        }
        let old = tempfile::Builder::new()
            .prefix(TEMP_PREFIX)
            .suffix(TEMP_SUFFIX)
            .tempdir_in(parent)
            .map_err(err(dir))?;
        let aside = old.path().join("old");
        std::fs::rename(dir, &aside).map_err(err(dir))?;
        if let Err(source) = std::fs::rename(tmp.path(), dir) {
            // Put the old folder back before giving up.
            let _ = std::fs::rename(&aside, dir);
            return Err(OutputError {
                path: dir.to_path_buf(),
                source,
            });
        }
        // `old` removes the old folder when dropped.
    } else {
        std::fs::rename(tmp.path(), dir).map_err(err(dir))?;
    }
    // The folder is in place: nothing left for the guard to remove.
    let _ = tmp.keep();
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

    #[test]
    fn folders_are_written_whole_and_replaced_only_when_asked() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("take");
        write_folder_atomically(&out, &[("a.json", b"1"), ("b.json", b"2")], false).unwrap();
        assert_eq!(std::fs::read(out.join("b.json")).unwrap(), b"2");
        assert!(write_folder_atomically(&out, &[("a.json", b"3")], false).is_err());
        write_folder_atomically(&out, &[("a.json", b"3")], true).unwrap();
        assert_eq!(std::fs::read(out.join("a.json")).unwrap(), b"3");
        assert!(!out.join("b.json").exists());
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("take")]);
    }
}
