//! A batch's output folder for Python ([`crate::batch::OutputFolder`]): held
//! by one batch at a time, cleared of what killed runs left, the dances
//! written into it all or nothing and the summary table written as
//! `dance2gltf batch` writes it. The Ray example (`examples/ray_batch.py`)
//! keeps its outputs with it while workers elsewhere dance the songs.

use std::path::PathBuf;

use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use super::errors::{from_batch, from_export, run_detached};
use crate::batch::summary::{hundredths, write_csv};
use crate::batch::{OutputFolder, Row, Status};
use crate::export::{self, File};

/// A batch's output folder, made if need be and locked against other
/// batches (``dance2gltf batch`` among them) until ``close()`` or the end of
/// a ``with`` block.
///
/// Raises OSError when the folder cannot be made or another batch holds it.
#[pyclass(name = "BatchFolder", module = "dance2gltf")]
pub struct PyBatchFolder {
    /// The folder while held; `None` once closed.
    folder: Option<OutputFolder>,
}

impl PyBatchFolder {
    /// The folder, or ValueError once closed.
    fn held(&self) -> PyResult<&OutputFolder> {
        self.folder
            .as_ref()
            .ok_or_else(|| PyValueError::new_err("the batch folder is closed"))
    }
}

#[pymethods]
impl PyBatchFolder {
    #[new]
    fn new(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let folder = run_detached(py, || OutputFolder::open(&path).map_err(from_batch))?;
        Ok(PyBatchFolder {
            folder: Some(folder),
        })
    }

    /// The folder, as given.
    #[getter]
    fn path(&self) -> PyResult<PathBuf> {
        Ok(self.held()?.path().to_path_buf())
    }

    /// Where ``write_summary`` writes: ``summary.csv`` in the folder.
    #[getter]
    fn summary_path(&self) -> PyResult<PathBuf> {
        Ok(self.held()?.summary_path())
    }

    /// Removes the temporary files (``.dance2gltf-*.part``) that killed runs
    /// left in the folders ``outputs`` go to; returns how many there were.
    fn clear_leftovers(&self, py: Python<'_>, outputs: Vec<PathBuf>) -> PyResult<usize> {
        let folder = self.held()?;
        run_detached(py, || {
            folder
                .clear_leftovers(outputs.iter().map(PathBuf::as_path))
                .map_err(from_batch)
        })
    }

    /// Writes a dance's files, a list of (path, bytes) as
    /// ``Dance.render`` gives them, all or nothing, making their folder if
    /// need be. Each file is staged in a temporary file and renamed into
    /// place, a ``.gltf`` after its ``.bin``.
    ///
    /// Raises OSError when a file or its folder cannot be written.
    fn write(&self, py: Python<'_>, files: Vec<(PathBuf, Bound<'_, PyBytes>)>) -> PyResult<()> {
        self.held()?;
        let files: Vec<File> = files
            .into_iter()
            .map(|(path, bytes)| File {
                path,
                bytes: bytes.as_bytes().to_vec(),
            })
            .collect();
        run_detached(py, || {
            for folder in files.iter().filter_map(|f| f.path.parent()) {
                std::fs::create_dir_all(folder).map_err(|e| {
                    PyOSError::new_err(format!("cannot make folder {}: {e}", folder.display()))
                })?;
            }
            export::write_files(&files).map_err(from_export)
        })
    }

    /// Writes the summary table, ``summary.csv`` in the folder, all or
    /// nothing, as ``dance2gltf batch`` writes it: one row per song, each a
    /// dict with the keys of ``SUMMARY_COLUMNS`` (``path``, ``output`` and
    /// ``status``, one of ``done``, ``skipped`` and ``failed``, required;
    /// the others None or left out where they do not apply). Numbers
    /// (probability, tempos, duration, seconds) are rounded to hundredths.
    /// Returns the table's path.
    ///
    /// Raises ValueError for a row that is not one and OSError when the
    /// table cannot be written.
    fn write_summary(&self, py: Python<'_>, rows: Vec<SummaryRow>) -> PyResult<PathBuf> {
        let folder = self.held()?;
        let rows = rows
            .into_iter()
            .map(SummaryRow::row)
            .collect::<PyResult<Vec<Row>>>()?;
        let path = folder.summary_path();
        run_detached(py, || write_csv(&path, &rows).map_err(from_batch))?;
        Ok(path)
    }

    /// Lets go of the folder: another batch may write into it. Closing
    /// again does nothing.
    fn close(&mut self) {
        self.folder = None;
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    fn __exit__(
        &mut self,
        _kind: &Bound<'_, PyAny>,
        _value: &Bound<'_, PyAny>,
        _traceback: &Bound<'_, PyAny>,
    ) -> bool {
        self.close();
        false
    }

    fn __repr__(&self) -> String {
        match &self.folder {
            Some(folder) => format!("<dance2gltf.BatchFolder {}>", folder.path().display()),
            None => "<dance2gltf.BatchFolder (closed)>".to_string(),
        }
    }
}

/// A summary row as Python gives it: a dict keyed by the columns.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct SummaryRow {
    path: String,
    output: String,
    status: String,
    #[pyo3(default)]
    style: Option<String>,
    #[pyo3(default)]
    style_probability: Option<f64>,
    #[pyo3(default)]
    tempo: Option<f64>,
    #[pyo3(default)]
    dance_tempo: Option<f64>,
    #[pyo3(default)]
    beats_per_bar: Option<usize>,
    #[pyo3(default)]
    metre_confidence: Option<f64>,
    #[pyo3(default)]
    duration: Option<f64>,
    #[pyo3(default)]
    frames: Option<usize>,
    #[pyo3(default)]
    seconds: Option<f64>,
    #[pyo3(default)]
    error: Option<String>,
}

impl SummaryRow {
    /// The summary's row, or ValueError for an unknown status.
    fn row(self) -> PyResult<Row> {
        let status = match self.status.as_str() {
            "done" => Status::Done,
            "skipped" => Status::Skipped,
            "failed" => Status::Failed,
            other => {
                return Err(PyValueError::new_err(format!(
                    "{}: unknown status {other:?}: use done, skipped or failed",
                    self.path
                )));
            }
        };
        Ok(Row {
            path: self.path,
            output: self.output,
            status,
            style: self.style,
            style_probability: self.style_probability.map(hundredths),
            tempo: self.tempo.map(hundredths),
            dance_tempo: self.dance_tempo.map(hundredths),
            beats_per_bar: self.beats_per_bar,
            metre_confidence: self.metre_confidence.map(hundredths),
            duration: self.duration.map(hundredths),
            frames: self.frames,
            seconds: self.seconds.map(hundredths),
            error: self.error,
        })
    }
}
