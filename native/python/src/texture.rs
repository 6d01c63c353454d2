//! `Texture`: a texture decoded once from a numpy array or an image file, and a bake's
//! `texture` argument.

use std::path::PathBuf;
use std::sync::Arc;

use matcap_core::texture::{Encoding, Texture};
use matcap_core::Error;
use numpy::PyReadonlyArrayDyn;
use pyo3::prelude::*;

use crate::errors::{detached, to_py};

/// A float32 array of shape (height, width, 3 or 4), any strides, decoded to a texture.
/// Decoding is the copy out of Python: it reads the array where it lies, with the GIL held
/// (the array may change once the GIL is let go), on rayon's threads, none of which ever
/// takes the GIL.
fn texture_of_array(pixels: &Bound<'_, PyAny>, encoding: Encoding) -> PyResult<Texture> {
    let bad = || to_py(Error::invalid("texture", "must be a float32 array of shape (height, width, 3 or 4)"));
    let array: PyReadonlyArrayDyn<'_, f32> = pixels.extract().map_err(|_| bad())?;
    let view = array.as_array();
    let &[height, width, channels] = view.shape() else { return Err(bad()) };
    // Blender's bottom-up rows arrive as a view with a negative stride, each row contiguous
    // and read in place; any other layout is made contiguous first.
    let rows: Option<Vec<&[f32]>> = view.outer_iter().map(|row| row.to_slice()).collect();
    match rows {
        Some(rows) => Texture::from_rows(width, height, channels, |y| rows[y], encoding),
        None => {
            let standard = view.as_standard_layout();
            let values = standard.as_slice().ok_or_else(bad)?;
            Texture::from_pixels(width, height, channels, values, encoding)
        }
    }
    .map_err(to_py)
}

/// A texture decoded to linear light once, from a float32 (height, width, 3 or 4) array
/// (row 0 = the top; linear, or sRGB-encoded values in [0, 1] with `srgb`) or an image file
/// (`Texture.load`), for `bake(recipe, texture=...)` to use again without decoding.
#[pyclass(frozen, module = "matcap_native", name = "Texture")]
pub struct PyTexture {
    texture: Arc<Texture>,
}

#[pymethods]
impl PyTexture {
    #[new]
    #[pyo3(signature = (pixels, srgb = false))]
    fn new(pixels: &Bound<'_, PyAny>, srgb: bool) -> PyResult<Self> {
        let encoding = if srgb { Encoding::Srgb } else { Encoding::Linear };
        Ok(PyTexture { texture: Arc::new(texture_of_array(pixels, encoding)?) })
    }

    /// Decode an image file (PNG and JPEG as sRGB, EXR and HDR linear), once while it is
    /// unchanged: decoded files are kept in a bounded cache.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let texture = detached(py, || Texture::cached(&path))?;
        Ok(PyTexture { texture })
    }

    #[getter]
    fn width(&self) -> usize {
        self.texture.width
    }

    #[getter]
    fn height(&self) -> usize {
        self.texture.height
    }

    fn __repr__(&self) -> String {
        format!("<Texture {}×{}>", self.texture.width, self.texture.height)
    }
}

/// A bake's `texture` argument: a `Texture`, or a float32 (height, width, 3 or 4) array with
/// row 0 = the top, linear light or sRGB-encoded values in [0, 1] with `texture_srgb`, decoded
/// for this bake only. None: the recipe's own texture.
pub fn texture_argument(texture: Option<&Bound<'_, PyAny>>, texture_srgb: bool) -> PyResult<Option<Arc<Texture>>> {
    let Some(t) = texture.filter(|t| !t.is_none()) else { return Ok(None) };
    match t.cast::<PyTexture>() {
        Ok(_) if texture_srgb => Err(to_py(Error::invalid(
            "texture_srgb",
            "a Texture is decoded already: give srgb to Texture(...) instead",
        ))),
        Ok(decoded) => Ok(Some(decoded.get().texture.clone())),
        Err(_) => Ok(Some(PyTexture::new(t, texture_srgb)?.texture)),
    }
}
