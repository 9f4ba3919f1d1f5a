//! The output folder of a batch: made if need be, held by one batch at a
//! time, and cleared of the temporary files a killed run left behind.
//!
//! Outputs are staged in temporary files and renamed into place
//! ([`crate::output`]); a run killed while it writes leaves its temporary
//! file (never a partial output). The next batch into the folder removes
//! them, which is safe because it holds the folder's lock: no other batch
//! is writing there. The lock is an advisory lock on a hidden file in the
//! folder, let go of when the batch ends, however it ends.

use std::collections::BTreeSet;
use std::fs::File;
use std::path::{Path, PathBuf};

use super::BatchError;

/// The lock file's name, in the output folder.
const LOCK: &str = ".dance2gltf-batch.lock";

/// The summary table's name, in the output folder.
pub const SUMMARY: &str = "summary.csv";

/// An output folder held by this batch until it is dropped.
#[derive(Debug)]
pub struct OutputFolder {
    path: PathBuf,
    /// Holds the lock while open.
    _lock: File,
}

impl OutputFolder {
    /// Makes the folder (and its parents) if need be and takes its lock;
    /// fails when another batch holds it.
    pub fn open(path: &Path) -> Result<OutputFolder, BatchError> {
        let err = |path: &Path| {
            let path = path.to_path_buf();
            move |error| BatchError::Output { path, error }
        };
        if path.exists() && !path.is_dir() {
            return Err(err(path)(std::io::ErrorKind::NotADirectory.into()));
        }
        std::fs::create_dir_all(path).map_err(err(path))?;
        let lock_path = path.join(LOCK);
        let lock = File::options()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&lock_path)
            .map_err(err(&lock_path))?;
        match lock.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                return Err(BatchError::Busy(path.to_path_buf()));
            }
            Err(std::fs::TryLockError::Error(error)) => return Err(err(&lock_path)(error)),
        }
        Ok(OutputFolder {
            path: path.to_path_buf(),
            _lock: lock,
        })
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Where the summary table goes: `summary.csv` in the folder.
    pub fn summary_path(&self) -> PathBuf {
        self.path.join(SUMMARY)
    }

    /// Removes the temporary files that killed runs left in the folders
    /// `outputs` go to; returns how many there were.
    pub fn clear_leftovers<'a>(
        &self,
        outputs: impl IntoIterator<Item = &'a Path>,
    ) -> Result<usize, BatchError> {
        let folders: BTreeSet<&Path> = outputs.into_iter().filter_map(Path::parent).collect();
        let mut removed = 0;
        for folder in folders {
            let Ok(entries) = std::fs::read_dir(folder) else {
                // Not made yet: nothing left in it.
                continue;
            };
            for entry in entries.flatten() {
                if crate::output::is_temporary(&entry.file_name())
                    && entry.file_type().is_ok_and(|t| t.is_file())
                {
                    std::fs::remove_file(entry.path()).map_err(|error| BatchError::Output {
                        path: entry.path(),
                        error,
                    })?;
                    removed += 1;
                }
            }
        }
        Ok(removed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_batch_at_a_time_holds_a_folder() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("dances");
        let held = OutputFolder::open(&out).unwrap();
        assert!(matches!(OutputFolder::open(&out), Err(BatchError::Busy(_))));
        drop(held);
        assert!(OutputFolder::open(&out).is_ok(), "free again once dropped");
    }

    #[test]
    fn leftovers_go_and_outputs_stay() {
        let dir = tempfile::tempdir().unwrap();
        let folder = OutputFolder::open(dir.path()).unwrap();
        let sub = dir.path().join("a");
        std::fs::create_dir(&sub).unwrap();
        std::fs::write(sub.join(".dance2gltf-x1.part"), b"half").unwrap();
        std::fs::write(sub.join("b.glb"), b"whole").unwrap();
        let out = sub.join("b.glb");
        assert_eq!(folder.clear_leftovers([out.as_path()]).unwrap(), 1);
        let left: Vec<_> = std::fs::read_dir(&sub)
            .unwrap()
            .flatten()
            .map(|e| e.file_name())
            .collect();
        assert_eq!(left, ["b.glb"]);
    }
}
