//! Images from Python: a linear image written as a file, the preview marker looked for, and
//! linear light encoded for display.

use std::path::PathBuf;

use matcap_core::files::{self, Format, ImageRef};
use matcap_core::Error;
use numpy::{PyArrayDyn, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::errors::{detached, to_py};

/// Write a linear float32 image of shape (height, width, 3 or 4) atomically as "png"
/// (8-bit sRGB), "png16" or "exr" (linear float). An existing file is kept unless
/// `overwrite` is true (FileExistsError). A `preview` PNG carries the marker `is_preview`
/// finds.
#[pyfunction]
#[pyo3(signature = (image, path, format = "png", overwrite = false, preview = false))]
pub fn save_image(
    py: Python<'_>,
    image: &Bound<'_, PyAny>,
    path: PathBuf,
    format: &str,
    overwrite: bool,
    preview: bool,
) -> PyResult<()> {
    let format: Format = format.parse().map_err(to_py)?;
    let bad =
        || to_py(Error::invalid("image", "must be a C-contiguous float32 array of shape (height, width, 3 or 4)"));
    let array: PyReadonlyArrayDyn<'_, f32> = image.extract().map_err(|_| bad())?;
    let shape = array.shape().to_vec();
    if shape.len() != 3 {
        return Err(bad());
    }
    let data = array.as_slice().map_err(|_| bad())?;
    let image = ImageRef { width: shape[1], height: shape[0], channels: shape[2], data };
    detached(py, || files::save_image(image, &path, format, overwrite, preview))
}

/// Whether `path` is a PNG that `save_image(..., preview=True)` marked as a picture drawn with
/// matcaps (a preview, a contact sheet) rather than a matcap; False for any other file, and
/// for one that cannot be read.
#[pyfunction]
pub fn is_preview(py: Python<'_>, path: PathBuf) -> bool {
    py.detach(|| files::is_preview(&path))
}

/// Linear light → sRGB-encoded values in [0, 1] (clamped first), for display: a float32
/// array of any shape, returned as a new one. The GIL is released while encoding.
#[pyfunction]
pub fn linear_to_srgb<'py>(py: Python<'py>, linear: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f32>>> {
    let array: PyReadonlyArrayDyn<'_, f32> =
        linear.extract().map_err(|_| to_py(Error::invalid("linear", "must be a float32 array")))?;
    let values = array.as_array().to_owned();
    let encoded = py.detach(|| values.mapv(matcap_core::colour::linear_to_srgb));
    Ok(PyArrayDyn::from_owned_array(py, encoded))
}
