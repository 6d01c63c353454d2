//! `BakeResult`: a baked matcap handed back to Python, read-only arrays and who made it,
//! and its `save`.

use std::path::PathBuf;

use matcap_core::files::{self, Format, Passes};
use matcap_core::Matcap;
use numpy::ndarray::Array3;
use numpy::{PyArray3, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::errors::{detached, to_py};

/// A baked matcap. The arrays are float32, shape (size, size, 3), linear light, row 0 = the
/// top, and read-only (copy one to change it).
#[pyclass(frozen, module = "matcap_native")]
pub struct BakeResult {
    #[pyo3(get)]
    pub(crate) size: usize,
    #[pyo3(get)]
    pub(crate) diffuse: Py<PyArray3<f32>>,
    #[pyo3(get)]
    pub(crate) specular: Py<PyArray3<f32>>,
    #[pyo3(get)]
    combined: Py<PyArray3<f32>>,
    /// Who made it: "cpu", "cpu (why not the GPU)" or "gpu: adapter (type, api)".
    #[pyo3(get)]
    backend: String,
}

fn read_only_array(py: Python<'_>, size: usize, data: Vec<f32>) -> PyResult<Py<PyArray3<f32>>> {
    let array = Array3::from_shape_vec((size, size, 3), data).expect("a bake fills size·size·3 floats");
    let array = PyArray3::from_owned_array(py, array);
    array.getattr("flags")?.setattr("writeable", false)?;
    Ok(array.unbind())
}

impl BakeResult {
    /// The bake `m`, made by `backend` (as `MadeBy` says it).
    pub fn new(py: Python<'_>, m: Matcap, backend: String) -> PyResult<BakeResult> {
        Ok(BakeResult {
            size: m.size,
            diffuse: read_only_array(py, m.size, m.diffuse)?,
            specular: read_only_array(py, m.size, m.specular)?,
            combined: read_only_array(py, m.size, m.combined)?,
            backend,
        })
    }
}

#[pymethods]
impl BakeResult {
    /// Write the matcap: format "png" (8-bit sRGB), "png16", "exr" (linear, combined) or
    /// "exr2" (Blender's two-pass diffuse + specular). An existing file is kept unless
    /// `overwrite` is true (FileExistsError).
    #[pyo3(signature = (path, format = "png", overwrite = false))]
    fn save(&self, py: Python<'_>, path: PathBuf, format: &str, overwrite: bool) -> PyResult<()> {
        let format: Format = format.parse().map_err(to_py)?;
        let (d, s, c) =
            (self.diffuse.bind(py).readonly(), self.specular.bind(py).readonly(), self.combined.bind(py).readonly());
        let passes = Passes {
            size: self.size,
            diffuse: d.as_slice().map_err(|e| PyValueError::new_err(e.to_string()))?,
            specular: s.as_slice().map_err(|e| PyValueError::new_err(e.to_string()))?,
            combined: c.as_slice().map_err(|e| PyValueError::new_err(e.to_string()))?,
        };
        detached(py, || files::save(passes, &path, format, overwrite))
    }

    fn __repr__(&self) -> String {
        format!("<BakeResult {0}×{0}>", self.size)
    }
}
