//! Painting from Python: a painting's texture as a numpy array.

use numpy::ndarray::Array3;
use numpy::PyArray3;
use pyo3::prelude::*;

use crate::document::painting_of;
use crate::job::{self, PyJob};

/// Paint a texture: float32 (height, width, 4), linear light, straight alpha, row 0 = top;
/// with `srgb8`, uint8 8-bit sRGB instead. The GIL is released while painting; `job` and
/// `progress` as for `bake`.
#[pyfunction]
#[pyo3(signature = (spec, srgb8 = false, job = None, progress = None))]
pub fn paint<'py>(
    py: Python<'py>,
    spec: &Bound<'py, PyAny>,
    srgb8: bool,
    job: Option<&Bound<'py, PyJob>>,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let spec = painting_of(spec)?;
    let painting = job::run(py, job, progress, |job| matcap_core::paint::paint_cancellable(&spec, job))?;
    let shape = (painting.height, painting.width, 4);
    if srgb8 {
        let codes = Array3::from_shape_vec(shape, painting.to_srgb8()).expect("a painting fills height·width·4 codes");
        return Ok(PyArray3::from_owned_array(py, codes).into_any());
    }
    let array = Array3::from_shape_vec(shape, painting.rgba).expect("a painting fills height·width·4 floats");
    Ok(PyArray3::from_owned_array(py, array).into_any())
}
