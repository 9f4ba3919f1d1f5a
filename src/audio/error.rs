//! The one error type of the audio stage.

use std::fmt;
use std::path::{Path, PathBuf};

/// Why a song could not be read.
#[derive(Debug)]
pub enum AudioErrorKind {
    /// The file does not exist.
    NotFound,
    /// The file exists but could not be read.
    Io(std::io::Error),
    /// The file is not in a format we decode, or its codec is unsupported.
    Unsupported(String),
    /// The file is in a known format but its data is damaged.
    Corrupt(String),
    /// The file decoded to no samples at all.
    NoSamples,
}

/// A song that could not be read, with the path it came from.
#[derive(Debug)]
pub struct AudioError {
    /// The song's path.
    pub path: PathBuf,
    /// What went wrong.
    pub kind: AudioErrorKind,
}

impl AudioError {
    /// An error about the file at `path`.
    pub fn new(path: &Path, kind: AudioErrorKind) -> Self {
        Self {
            path: path.to_path_buf(),
            kind,
        }
    }
}

impl fmt::Display for AudioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let path = self.path.display();
        match &self.kind {
            AudioErrorKind::NotFound => write!(f, "{path}: no such file"),
            AudioErrorKind::Io(e) => write!(f, "{path}: cannot read: {e}"),
            AudioErrorKind::Unsupported(why) => write!(f, "{path}: unsupported audio: {why}"),
            AudioErrorKind::Corrupt(why) => write!(f, "{path}: corrupt audio: {why}"),
            AudioErrorKind::NoSamples => write!(f, "{path}: the file holds no audio samples"),
        }
    }
}

impl std::error::Error for AudioError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match &self.kind {
            AudioErrorKind::Io(e) => Some(e),
            _ => None,
        }
    }
}
