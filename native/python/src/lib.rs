//! `matcap_native`: the Python face of `matcap_core`. It copies Python values into Rust values,
//! releases the GIL, runs the core and converts results and errors back; no logic lives here.

use std::path::PathBuf;

use matcap_core::files::{self, Format, ImageRef, Passes};
use matcap_core::paint::PaintSpec;
use matcap_core::texture::{Encoding, Texture};
use matcap_core::{Error, Recipe};
use numpy::ndarray::Array3;
use numpy::{PyArray3, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyFileExistsError, PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// The one conversion of core errors into Python exceptions.
fn to_py(e: Error) -> PyErr {
    match e {
        Error::Invalid { .. } => PyValueError::new_err(e.to_string()),
        Error::Exists { .. } => PyFileExistsError::new_err(e.to_string()),
        Error::File { .. } => PyOSError::new_err(e.to_string()),
    }
}

/// A Python recipe (dict-like or JSON text) as a JSON value. Non-finite floats, which JSON
/// cannot hold, are rejected here with the path of the field, as the core names fields.
fn to_json(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<serde_json::Value> {
    use serde_json::Value;
    let invalid = |message: String| to_py(Error::invalid(if path.is_empty() { "recipe" } else { path }, message));
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(Value::Bool(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() || (!obj.is_instance_of::<PyFloat>() && obj.hasattr("__index__")?) {
        if let Ok(v) = obj.extract::<i64>() {
            return Ok(Value::from(v));
        }
        return Err(invalid(format!("integer {obj} is out of range")));
    }
    if obj.is_instance_of::<PyFloat>() || obj.hasattr("__float__")? && !obj.is_instance_of::<PyString>() {
        let v: f64 = obj.extract().or_else(|_| obj.call_method0("__float__")?.extract())?;
        return serde_json::Number::from_f64(v)
            .map(Value::Number)
            .ok_or_else(|| invalid(format!("must be a finite number (got {v})")));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.to_str()?.to_owned()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut map = serde_json::Map::new();
        for (k, v) in d.iter() {
            let key: String = k.extract().map_err(|_| invalid(format!("keys must be strings (got {k:?})")))?;
            let at = if path.is_empty() { key.clone() } else { format!("{path}.{key}") };
            map.insert(key, to_json(&v, &at)?);
        }
        return Ok(Value::Object(map));
    }
    let is_sequence = obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() || obj.hasattr("__len__")?;
    if is_sequence {
        if let Ok(iter) = obj.try_iter() {
            let items = iter
                .enumerate()
                .map(|(i, item)| to_json(&item?, &format!("{path}[{i}]")))
                .collect::<PyResult<Vec<_>>>()?;
            return Ok(Value::Array(items));
        }
    }
    Err(invalid(format!("unsupported value of type {}", obj.get_type().name()?)))
}

/// A recipe from a dict (or any mapping of plain values) or a JSON string, validated.
fn recipe_of(recipe: &Bound<'_, PyAny>) -> PyResult<Recipe> {
    if let Ok(text) = recipe.cast::<PyString>() {
        let text = text.to_str()?.to_owned();
        return Recipe::from_json(&text).map_err(to_py);
    }
    if !recipe.is_instance_of::<PyDict>() {
        return Err(to_py(Error::invalid("recipe", "must be a dict or a JSON string")));
    }
    Recipe::from_value(to_json(recipe, "")?).map_err(to_py)
}

/// A painting (the object under a recipe's `texture.paint`) from a dict or JSON string.
fn painting_of(spec: &Bound<'_, PyAny>) -> PyResult<PaintSpec> {
    let value = if let Ok(text) = spec.cast::<PyString>() {
        serde_json::from_str(text.to_str()?).map_err(|e| to_py(Error::invalid("painting", e.to_string())))?
    } else if spec.is_instance_of::<PyDict>() {
        to_json(spec, "")?
    } else {
        return Err(to_py(Error::invalid("painting", "must be a dict or a JSON string")));
    };
    PaintSpec::from_value(value).map_err(to_py)
}

/// A baked matcap. The arrays are float32, shape (size, size, 3), linear light, row 0 = the
/// top, and read-only (copy one to change it).
#[pyclass(frozen, module = "matcap_native")]
struct BakeResult {
    #[pyo3(get)]
    size: usize,
    #[pyo3(get)]
    diffuse: Py<PyArray3<f32>>,
    #[pyo3(get)]
    specular: Py<PyArray3<f32>>,
    #[pyo3(get)]
    combined: Py<PyArray3<f32>>,
}

fn read_only_array(py: Python<'_>, size: usize, data: Vec<f32>) -> PyResult<Py<PyArray3<f32>>> {
    let array = Array3::from_shape_vec((size, size, 3), data).expect("a bake fills size·size·3 floats");
    let array = PyArray3::from_owned_array(py, array);
    array.getattr("flags")?.setattr("writeable", false)?;
    Ok(array.unbind())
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
        py.detach(|| files::save(passes, &path, format, overwrite)).map_err(to_py)
    }

    fn __repr__(&self) -> String {
        format!("<BakeResult {0}×{0}>", self.size)
    }
}

/// A texture array's values, copied out of Python so that decoding runs without the GIL.
struct Pixels {
    width: usize,
    height: usize,
    channels: usize,
    data: Vec<f32>,
}

/// A float32 array of shape (height, width, 3 or 4), any strides, copied.
fn pixels_of(texture: &Bound<'_, PyAny>) -> PyResult<Pixels> {
    let bad = || to_py(Error::invalid("texture", "must be a float32 array of shape (height, width, 3 or 4)"));
    let array: PyReadonlyArrayDyn<'_, f32> = texture.extract().map_err(|_| bad())?;
    let shape = array.shape().to_vec();
    if shape.len() != 3 {
        return Err(bad());
    }
    // Copied row by row: Blender's bottom-up rows arrive as a view with a negative stride.
    let view = array.as_array();
    let mut data = Vec::with_capacity(view.len());
    for row in view.outer_iter() {
        match row.as_slice() {
            Some(values) => data.extend_from_slice(values),
            None => data.extend(row.iter().copied()),
        }
    }
    Ok(Pixels { width: shape[1], height: shape[0], channels: shape[2], data })
}

/// Bake a recipe (dict or JSON string); the GIL is released while baking. `texture`, a
/// float32 (height, width, 3 or 4) array with row 0 = the top, replaces the recipe's own:
/// linear light, or sRGB-encoded values in [0, 1] with `texture_srgb`.
#[pyfunction]
#[pyo3(signature = (recipe, texture = None, texture_srgb = false))]
fn bake(
    py: Python<'_>,
    recipe: &Bound<'_, PyAny>,
    texture: Option<&Bound<'_, PyAny>>,
    texture_srgb: bool,
) -> PyResult<BakeResult> {
    let recipe = recipe_of(recipe)?;
    let pixels = texture.filter(|t| !t.is_none()).map(pixels_of).transpose()?;
    let encoding = if texture_srgb { Encoding::Srgb } else { Encoding::Linear };
    let m = py
        .detach(|| match &pixels {
            Some(p) => Texture::from_pixels(p.width, p.height, p.channels, &p.data, encoding)
                .map(|texture| matcap_core::bake_with_texture(&recipe, Some(&texture))),
            None => matcap_core::bake(&recipe),
        })
        .map_err(to_py)?;
    Ok(BakeResult {
        size: m.size,
        diffuse: read_only_array(py, m.size, m.diffuse)?,
        specular: read_only_array(py, m.size, m.specular)?,
        combined: read_only_array(py, m.size, m.combined)?,
    })
}

/// Paint a texture: float32 (height, width, 4), linear light, straight alpha, row 0 = top;
/// with `srgb8`, uint8 8-bit sRGB instead. The GIL is released while painting.
#[pyfunction]
#[pyo3(signature = (spec, srgb8 = false))]
fn paint<'py>(py: Python<'py>, spec: &Bound<'py, PyAny>, srgb8: bool) -> PyResult<Bound<'py, PyAny>> {
    let spec = painting_of(spec)?;
    let painting = py.detach(|| matcap_core::paint::paint(&spec)).map_err(to_py)?;
    let shape = (painting.height, painting.width, 4);
    if srgb8 {
        let codes = Array3::from_shape_vec(shape, painting.to_srgb8()).expect("a painting fills height·width·4 codes");
        return Ok(PyArray3::from_owned_array(py, codes).into_any());
    }
    let array = Array3::from_shape_vec(shape, painting.rgba).expect("a painting fills height·width·4 floats");
    Ok(PyArray3::from_owned_array(py, array).into_any())
}

/// Write a linear float32 image of shape (height, width, 3 or 4) atomically as "png"
/// (8-bit sRGB), "png16" or "exr" (linear float). An existing file is kept unless
/// `overwrite` is true (FileExistsError).
#[pyfunction]
#[pyo3(signature = (image, path, format = "png", overwrite = false))]
fn save_image(py: Python<'_>, image: &Bound<'_, PyAny>, path: PathBuf, format: &str, overwrite: bool) -> PyResult<()> {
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
    py.detach(|| files::save_image(image, &path, format, overwrite)).map_err(to_py)
}

/// Linear light → sRGB-encoded values in [0, 1] (clamped first), for display: a float32
/// array of any shape, returned as a new one. The GIL is released while encoding.
#[pyfunction]
fn linear_to_srgb<'py>(py: Python<'py>, linear: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f32>>> {
    let array: PyReadonlyArrayDyn<'_, f32> =
        linear.extract().map_err(|_| to_py(Error::invalid("linear", "must be a float32 array")))?;
    let values = array.as_array().to_owned();
    let encoded = py.detach(|| values.mapv(matcap_core::colour::linear_to_srgb));
    Ok(PyArrayDyn::from_owned_array(py, encoded))
}

/// The default recipe as JSON text: what `{}` means.
#[pyfunction]
fn default_recipe() -> String {
    Recipe::default().to_json()
}

/// Validate a recipe (dict or JSON string) and return it as JSON with every default filled in.
#[pyfunction]
fn normalize_recipe(recipe: &Bound<'_, PyAny>) -> PyResult<String> {
    Ok(recipe_of(recipe)?.to_json())
}

/// Read and validate a recipe file; relative texture paths are resolved against its folder.
/// Returns the recipe as JSON text.
#[pyfunction]
fn read_recipe(path: PathBuf) -> PyResult<String> {
    Ok(Recipe::from_file(&path).map_err(to_py)?.to_json())
}

#[pymodule]
fn matcap_native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("FORMATS", ("png", "png16", "exr", "exr2"))?;
    m.add("MAX_SIZE", matcap_core::recipe::MAX_SIZE)?;
    m.add_class::<BakeResult>()?;
    m.add_function(wrap_pyfunction!(bake, m)?)?;
    m.add_function(wrap_pyfunction!(paint, m)?)?;
    m.add_function(wrap_pyfunction!(save_image, m)?)?;
    m.add_function(wrap_pyfunction!(linear_to_srgb, m)?)?;
    m.add_function(wrap_pyfunction!(default_recipe, m)?)?;
    m.add_function(wrap_pyfunction!(normalize_recipe, m)?)?;
    m.add_function(wrap_pyfunction!(read_recipe, m)?)?;
    Ok(())
}
