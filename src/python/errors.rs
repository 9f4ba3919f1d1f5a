//! Rust errors as ordinary Python exceptions, and running work with the GIL
//! released.
//!
//! | error | exception |
//! |---|---|
//! | missing song | `FileNotFoundError` |
//! | a folder given as the song | `IsADirectoryError` |
//! | unreadable song, unwritable output | `OSError` |
//! | undecodable or too short audio, no beat, bad options or output name | `ValueError` |
//! | anything else (the model, a bug) | `RuntimeError` |

use std::panic::{AssertUnwindSafe, catch_unwind};

use pyo3::exceptions::{
    PyFileNotFoundError, PyIsADirectoryError, PyOSError, PyRuntimeError, PyValueError,
};
use pyo3::prelude::*;

use crate::audio::{AudioError, AudioErrorKind};
use crate::export::ExportError;
use crate::features::SongError;
use crate::pipeline::DanceError;

/// Runs `work` with the GIL released. A panic in it becomes a
/// `RuntimeError` rather than pyo3's `PanicException` (which
/// `except Exception` does not catch).
pub fn run_detached<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    F: FnOnce() -> PyResult<T> + Send,
    T: Send,
{
    py.detach(|| catch_unwind(AssertUnwindSafe(work)))
        .unwrap_or_else(|panic| {
            let why = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown cause".to_string());
            Err(PyRuntimeError::new_err(format!("dance2gltf failed: {why}")))
        })
}

/// An error with no better exception: `RuntimeError`.
pub fn internal(e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// A pipeline error as the Python exception it stands for.
pub fn from_dance(e: DanceError) -> PyErr {
    match e {
        DanceError::Song(e) => from_song(e),
        e @ (DanceError::Options(_) | DanceError::NoBeat(_)) => {
            PyValueError::new_err(e.to_string())
        }
        e @ (DanceError::Model(_) | DanceError::Library(_) | DanceError::Retarget(_)) => {
            internal(e)
        }
    }
}

/// A song that could not be read or analysed as the Python exception it
/// stands for.
pub fn from_song(e: SongError) -> PyErr {
    match e {
        SongError::Audio(e) => from_audio(e),
        e @ SongError::Features { .. } => PyValueError::new_err(e.to_string()),
    }
}
fn from_audio(e: AudioError) -> PyErr {
    let message = e.to_string();
    match e.kind {
        AudioErrorKind::NotFound => PyFileNotFoundError::new_err(message),
        _ if e.path.is_dir() => PyIsADirectoryError::new_err(message),
        AudioErrorKind::Io(_) => PyOSError::new_err(message),
        AudioErrorKind::Unsupported(_) | AudioErrorKind::Corrupt(_) | AudioErrorKind::NoSamples => {
            PyValueError::new_err(message)
        }
    }
}

/// An export error as the Python exception it stands for.
pub fn from_export(e: ExportError) -> PyErr {
    match e {
        e @ ExportError::Output(_) => PyOSError::new_err(e.to_string()),
        e @ (ExportError::UnknownFormat(_) | ExportError::Empty | ExportError::FrameRate(_)) => {
            PyValueError::new_err(e.to_string())
        }
        e @ ExportError::Gltf(_) => internal(e),
    }
}
