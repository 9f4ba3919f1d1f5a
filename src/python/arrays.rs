//! Flat vectors as the numpy arrays the module returns.

use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray2, PyArray3};
use pyo3::prelude::*;

use super::errors::internal;

/// A flat vector as a float32 array of shape `shape`.
pub fn array2(
    py: Python<'_>,
    shape: (usize, usize),
    flat: Vec<f32>,
) -> PyResult<Bound<'_, PyArray2<f32>>> {
    Ok(Array2::from_shape_vec(shape, flat)
        .map_err(internal)?
        .into_pyarray(py))
}

/// A flat vector as a float32 array of shape `shape` (three axes).
pub fn array3(
    py: Python<'_>,
    shape: (usize, usize, usize),
    flat: Vec<f32>,
) -> PyResult<Bound<'_, PyArray3<f32>>> {
    Ok(Array3::from_shape_vec(shape, flat)
        .map_err(internal)?
        .into_pyarray(py))
}
