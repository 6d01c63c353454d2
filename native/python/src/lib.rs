//! `matcap_native`: the Python face of `matcap_core`. It copies Python values into Rust values,
//! releases the GIL, runs the core and converts results and errors back; no logic lives here.

use std::path::PathBuf;
use std::sync::Arc;

use matcap_core::files::{self, Format, ImageRef, Passes};
use matcap_core::paint::PaintSpec;
use matcap_core::texture::{Encoding, Texture};
use matcap_core::{bake_on, At, Backend, Error, Recipe, ValidRecipe};
use numpy::ndarray::Array3;
use numpy::{PyArray3, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{
    PyBool, PyByteArray, PyBytes, PyDict, PyFloat, PyFrozenSet, PyInt, PyList, PyMapping, PyMemoryView, PySequence,
    PySet, PyString, PyTuple,
};
use serde::Deserialize;
use serde_json::Value;

mod errors;
mod job;
mod plain;
mod preview;

use errors::{to_py, InternalError};
use job::PyJob;

/// A panic's message, as the core's `expect`s and `assert`s word it.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> &str {
    payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("(no message)")
}

/// A panic caught at the boundary, as an ordinary exception: PyO3's own PanicException is a
/// BaseException, which `except Exception` lets through, so one fault would stop a batch or
/// a background worker for good.
fn internal_error(payload: Box<dyn std::any::Any + Send>) -> PyErr {
    InternalError::new_err(format!(
        "internal error, please report it with the input that caused it: {}",
        panic_message(&*payload)
    ))
}

/// Run core work `f` with the GIL released, a panic in it an `InternalError`.
fn detached<T: Send>(py: Python<'_>, f: impl FnOnce() -> matcap_core::Result<T> + Send) -> PyResult<T> {
    py.detach(|| std::panic::catch_unwind(std::panic::AssertUnwindSafe(f))).map_err(internal_error)?.map_err(to_py)
}

/// The most values (numbers, text, lists, objects) a recipe or painting given as Python
/// values may hold in all: a painting of `MAX_SHAPES` triangles holds about 3 million. Counted
/// as they are converted, and a sequence's length checked before it is read, so that a
/// `range(10**10)` is refused at once rather than filling memory.
const MAX_DOCUMENT_VALUES: usize = 1 << 23;

/// The deepest nesting a recipe may have. Its own deepest field is 7 levels down
/// (`texture.paint.shapes[i].points[j][k]`); the bound keeps the conversion's recursion far
/// below any thread's stack, Blender's smaller ones included.
const MAX_DEPTH: usize = 32;

/// A Python recipe or painting (any Mapping of plain values: numbers, numpy scalars and
/// arrays, text, os.PathLike, lists, tuples) as a JSON value, with errors that name the
/// field as the core does. Text JSON cannot hold (a file name that is not UTF-8, decoded by
/// Python with surrogate escapes) is kept aside in `os_paths` for the core's `set_path`.
struct ToJson<'py> {
    /// What the whole document is called in errors: "recipe" or "painting".
    root: &'static str,
    /// `numpy.generic`, the type of numpy's scalars.
    numpy_scalar: Bound<'py, PyAny>,
    /// The containers being converted, by address: meeting one again is a cycle.
    open: Vec<usize>,
    os_paths: Vec<(String, PathBuf)>,
    /// Values converted so far, within `MAX_DOCUMENT_VALUES`.
    values: usize,
}

/// A container met by `ToJson`: a mapping's items, or a sequence (iterated in place).
enum Container<'py> {
    Object(Vec<(Bound<'py, PyAny>, Bound<'py, PyAny>)>),
    Array,
}

impl<'py> ToJson<'py> {
    fn new(py: Python<'py>, root: &'static str) -> PyResult<Self> {
        let numpy_scalar = py.import("numpy")?.getattr("generic")?;
        Ok(ToJson { root, numpy_scalar, open: Vec::new(), os_paths: Vec::new(), values: 0 })
    }

    fn invalid(&self, at: &At<'_>, message: impl Into<String>) -> PyErr {
        let field = at.to_string();
        to_py(Error::invalid(if field.is_empty() { self.root } else { &field }, message))
    }

    /// The common types first (exact checks), the abstract ones (numpy, os.PathLike, any
    /// Mapping or Sequence) after: a recipe of 100,000 shapes converts at memory speed.
    fn value(&mut self, obj: &Bound<'py, PyAny>, at: &At<'_>) -> PyResult<Value> {
        let py = obj.py();
        self.count(1, at)?;
        // A painting's values are mostly floats in lists: those by exact type first.
        if let Ok(float) = obj.cast_exact::<PyFloat>() {
            return self.number(float.value(), at);
        }
        if obj.is_none() {
            return Ok(Value::Null);
        }
        if obj.is_instance_of::<PyBool>() {
            return Ok(Value::Bool(obj.extract()?));
        }
        if obj.is_instance_of::<PyFloat>() {
            return self.number(obj.extract()?, at);
        }
        if obj.is_instance_of::<PyInt>() {
            // Past i64, as the float it is close to: the field's own check then says what
            // is allowed (`size: must be a whole number between 1 and 8192 (got 1e30)`).
            return match (obj.extract::<i64>(), obj.extract::<f64>()) {
                (Ok(v), _) => Ok(Value::from(v)),
                (_, Ok(v)) => self.number(v, at),
                _ => {
                    Err(self.invalid(at, format!("must be a number (got an integer of {} digits)", obj.str()?.len()?)))
                }
            };
        }
        if let Ok(text) = obj.cast::<PyString>() {
            return self.text(text, at);
        }
        let container = if let Ok(dict) = obj.cast::<PyDict>() {
            Container::Object(dict.iter().collect())
        } else if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
            Container::Array
        } else if obj.is_instance_of::<PyUntypedArray>() || obj.is_instance(&self.numpy_scalar)? {
            // numpy scalars and arrays of numbers as the Python values they hold (a 0-d array:
            // its scalar). Only numbers: an object array may hold anything, itself included.
            let kind: String = obj.getattr("dtype")?.getattr("kind")?.extract()?;
            if !"biuf".contains(kind.as_str()) {
                let dtype = obj.getattr("dtype")?.str()?.to_string();
                return Err(self.invalid(at, format!("numpy values must be numbers or booleans (got dtype {dtype})")));
            }
            return self.value(&obj.call_method0("tolist")?, at);
        } else if obj.is_instance_of::<PyBytes>()
            || obj.is_instance_of::<PyByteArray>()
            || obj.is_instance_of::<PyMemoryView>()
        {
            return Err(self.invalid(at, "bytes are not text: give a str"));
        } else if obj.hasattr("__fspath__")? {
            // A bytes path (os.fspath may return one) as Python decodes file names.
            let os = py.import("os")?;
            let name = os.call_method1("fsdecode", (os.call_method1("fspath", (obj,))?,))?;
            return self.text(name.cast::<PyString>()?, at);
        } else if obj.is_instance_of::<PySet>() || obj.is_instance_of::<PyFrozenSet>() {
            return Err(self.invalid(at, "a set has no order: give a list"));
        } else if let Ok(mapping) = obj.cast::<PyMapping>() {
            Container::Object(mapping.items()?.iter().map(|item| item.extract()).collect::<PyResult<_>>()?)
        } else if obj.cast::<PySequence>().is_ok() {
            Container::Array
        } else if obj.hasattr("__index__")? {
            return self.value(&py.import("operator")?.call_method1("index", (obj,))?, at);
        } else if obj.hasattr("__float__")? {
            return self.number(obj.call_method0("__float__")?.extract()?, at);
        } else {
            return Err(self.invalid(at, format!("unsupported value of type {}", obj.get_type().name()?)));
        };
        let address = obj.as_ptr() as usize;
        if self.open.contains(&address) {
            return Err(self.invalid(at, "contains itself"));
        }
        if self.open.len() >= MAX_DEPTH {
            return Err(self.invalid(at, format!("nested more than {MAX_DEPTH} levels deep")));
        }
        self.open.push(address);
        let converted = match container {
            Container::Object(items) => self.object(items, at),
            Container::Array => self.array(obj, at),
        };
        self.open.pop();
        converted
    }

    /// Takes `n` more values from the document's budget, or refuses them.
    fn count(&mut self, n: usize, at: &At<'_>) -> PyResult<()> {
        self.values = self.values.saturating_add(n);
        if self.values > MAX_DOCUMENT_VALUES {
            let what = if n > 1 { format!("has {n} items: ") } else { String::new() };
            return Err(self.invalid(
                at,
                format!(
                    "{what}the {} holds more than {MAX_DOCUMENT_VALUES} values in all, more than any needs",
                    self.root
                ),
            ));
        }
        Ok(())
    }

    fn number(&self, v: f64, at: &At<'_>) -> PyResult<Value> {
        serde_json::Number::from_f64(v)
            .map(Value::Number)
            .ok_or_else(|| self.invalid(at, format!("must be a finite number (got {v})")))
    }

    fn text(&mut self, text: &Bound<'_, PyString>, at: &At<'_>) -> PyResult<Value> {
        if let Ok(utf8) = text.to_str() {
            return Ok(Value::String(utf8.to_owned()));
        }
        // Not UTF-8: a file name decoded with surrogate escapes becomes its OS path; other
        // lone surrogates name no file.
        let os_path: PathBuf = text.extract().map_err(|_| self.invalid(at, "is not valid text (a lone surrogate)"))?;
        let shown = os_path.to_string_lossy().into_owned();
        self.os_paths.push((at.to_string(), os_path));
        Ok(Value::String(shown))
    }

    fn object(&mut self, items: Vec<(Bound<'py, PyAny>, Bound<'py, PyAny>)>, at: &At<'_>) -> PyResult<Value> {
        let mut map = serde_json::Map::new();
        for (key, value) in items {
            let Some(key) = key.cast::<PyString>().ok().and_then(|k| k.to_str().ok()).map(str::to_owned) else {
                return Err(self.invalid(at, format!("keys must be text (got {key:?})")));
            };
            let converted = self.value(&value, &at.field(&key))?;
            map.insert(key, converted);
        }
        Ok(Value::Object(map))
    }

    fn array(&mut self, sequence: &Bound<'py, PyAny>, at: &At<'_>) -> PyResult<Value> {
        // Its length checked against what is left before any room is made for its items (each
        // item counts again as it is read).
        let len = sequence.len().unwrap_or_default();
        self.count(len, at)?;
        self.values -= len;
        let mut items = Vec::with_capacity(len);
        // A list read by index, not through Python's iterator protocol.
        if let Ok(list) = sequence.cast_exact::<PyList>() {
            for (i, item) in list.iter().enumerate() {
                items.push(self.value(&item, &at.index(i))?);
            }
            return Ok(Value::Array(items));
        }
        for (i, item) in sequence.try_iter()?.enumerate() {
            items.push(self.value(&item?, &at.index(i))?);
        }
        Ok(Value::Array(items))
    }
}

/// A recipe or painting given as a Mapping, as a JSON value and the OS paths set aside by
/// `ToJson`.
fn document_of(obj: &Bound<'_, PyAny>, root: &'static str) -> PyResult<(Value, Vec<(String, PathBuf)>)> {
    if obj.cast::<PyMapping>().is_err() {
        return Err(to_py(Error::invalid(root, "must be a mapping (a dict) or JSON text")));
    }
    let mut convert = ToJson::new(obj.py(), root)?;
    let value = convert.value(obj, &At::root(""))?;
    Ok((value, convert.os_paths))
}

/// JSON text given for the document `root`, which must be UTF-8 (no lone surrogates).
fn json_text<'a>(text: &'a Bound<'_, PyString>, root: &str) -> PyResult<&'a str> {
    text.to_str().map_err(|_| to_py(Error::invalid(root, "is not valid text: the JSON holds a lone surrogate")))
}

/// A recipe from a dict (or any Mapping) or a JSON string, validated.
fn recipe_of(recipe: &Bound<'_, PyAny>) -> PyResult<ValidRecipe> {
    if let Ok(text) = recipe.cast::<PyString>() {
        return Recipe::from_json(json_text(text, "recipe")?).map_err(to_py);
    }
    let (value, os_paths) = document_of(recipe, "recipe")?;
    let mut recipe = Recipe::from_value(value).map_err(to_py)?;
    for (field, path) in os_paths {
        recipe.set_path(&field, path).map_err(to_py)?;
    }
    Ok(recipe)
}

/// A painting (the object under a recipe's `texture.paint`) from a dict or JSON string.
fn painting_of(spec: &Bound<'_, PyAny>) -> PyResult<PaintSpec> {
    if let Ok(text) = spec.cast::<PyString>() {
        return PaintSpec::from_json(json_text(text, "painting")?).map_err(to_py);
    }
    // Plain values straight into the types (`plain`); anything else, or anything wrong, through
    // the JSON value, whose checks name what is wrong.
    if let Ok(typed) = PaintSpec::deserialize(plain::Plain::new(spec)) {
        if let Ok(spec) = typed.checked() {
            return Ok(spec);
        }
    }
    let (value, os_paths) = document_of(spec, "painting")?;
    let mut spec = PaintSpec::from_value(value).map_err(to_py)?;
    for (field, path) in os_paths {
        spec.set_path(&field, path).map_err(to_py)?;
    }
    Ok(spec)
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
struct PyTexture {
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
fn texture_argument(texture: Option<&Bound<'_, PyAny>>, texture_srgb: bool) -> PyResult<Option<Arc<Texture>>> {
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

/// Bake a recipe (dict or JSON string) on `backend` ("auto", "gpu" or "cpu"); the GIL is
/// released while baking. `texture`, a `Texture` or a float32 (height, width, 3 or 4) array
/// with row 0 = the top, replaces the recipe's own; an array is linear light, or
/// sRGB-encoded values in [0, 1] with `texture_srgb`, and is decoded for this bake only.
/// Long work (here and in `bake_to_file`, `paint`, `render_preview`): Ctrl+C stops it within
/// a band of rows and raises KeyboardInterrupt; `progress(fraction)` is called on the calling
/// thread every 50 ms while it runs (an exception it raises stops the work and is raised);
/// `job` (a `Job`) lets another thread read the progress and cancel (`Cancelled` is raised).
#[pyfunction]
#[pyo3(signature = (recipe, texture = None, texture_srgb = false, backend = "auto", job = None, progress = None))]
#[allow(clippy::too_many_arguments)]
fn bake(
    py: Python<'_>,
    recipe: &Bound<'_, PyAny>,
    texture: Option<&Bound<'_, PyAny>>,
    texture_srgb: bool,
    backend: &str,
    job: Option<&Bound<'_, PyJob>>,
    progress: Option<&Bound<'_, PyAny>>,
) -> PyResult<BakeResult> {
    let recipe = recipe_of(recipe)?;
    let backend: Backend = backend.parse().map_err(to_py)?;
    let texture = texture_argument(texture, texture_srgb)?;
    let (m, made_by) = job::run(py, job, progress, |job| bake_on(&recipe, texture.as_deref(), backend, job))?;
    Ok(BakeResult {
        size: m.size,
        diffuse: read_only_array(py, m.size, m.diffuse)?,
        specular: read_only_array(py, m.size, m.specular)?,
        combined: read_only_array(py, m.size, m.combined)?,
        backend: made_by.to_string(),
    })
}

/// What can bake here: the CPU, then each GPU adapter found, as dicts with "backend" ("cpu"
/// or "gpu"), "name", "type" ("cpu" for the CPU and for software adapters, else "discrete",
/// "integrated", "virtual" or "other"), "driver", "api" and "hardware" (whether "auto" may
/// use it). The GIL is released while adapters are searched for.
#[pyfunction]
fn backends<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
    let adapters = py.detach(matcap_core::backend::adapters);
    let list = PyList::empty(py);
    let cpu = PyDict::new(py);
    for (key, value) in [("backend", "cpu"), ("name", "CPU"), ("type", "cpu"), ("driver", ""), ("api", "")] {
        cpu.set_item(key, value)?;
    }
    cpu.set_item("hardware", true)?;
    list.append(cpu)?;
    for adapter in adapters {
        let entry = PyDict::new(py);
        entry.set_item("backend", "gpu")?;
        entry.set_item("name", &adapter.name)?;
        entry.set_item("type", adapter.kind)?;
        entry.set_item("driver", &adapter.driver)?;
        entry.set_item("api", &adapter.api)?;
        entry.set_item("hardware", adapter.is_hardware())?;
        list.append(entry)?;
    }
    Ok(list)
}

/// Start opening the GPU device `backend` would use, on a thread of its own, so that the
/// first GPU bake does not wait for it. Returns at once.
#[pyfunction]
#[pyo3(signature = (backend = "auto"))]
fn warm_up(backend: &str) -> PyResult<()> {
    matcap_core::backend::warm_up(backend.parse().map_err(to_py)?);
    Ok(())
}

/// Bake a recipe straight into a file on `backend` (as for `bake`) and say who made it. On
/// the CPU, and for files over 4096², a band of rows at a time, so that the whole float
/// passes are never in memory; on the GPU baked whole, then written. The file is as
/// `bake(recipe).save(path, format, overwrite)` writes it. `texture` and `texture_srgb` are
/// as for `bake`. The GIL is released while baking and writing. `job` and `progress` as for
/// `bake`: work stopped leaves no file, and an earlier file of that name as it was.
#[pyfunction]
#[pyo3(signature = (recipe, path, format = "png", overwrite = false, texture = None, texture_srgb = false,
    backend = "auto", job = None, progress = None))]
#[allow(clippy::too_many_arguments)]
fn bake_to_file(
    py: Python<'_>,
    recipe: &Bound<'_, PyAny>,
    path: PathBuf,
    format: &str,
    overwrite: bool,
    texture: Option<&Bound<'_, PyAny>>,
    texture_srgb: bool,
    backend: &str,
    job: Option<&Bound<'_, PyJob>>,
    progress: Option<&Bound<'_, PyAny>>,
) -> PyResult<String> {
    let recipe = recipe_of(recipe)?;
    let format: Format = format.parse().map_err(to_py)?;
    let backend: Backend = backend.parse().map_err(to_py)?;
    let texture = texture_argument(texture, texture_srgb)?;
    let made_by = job::run(py, job, progress, |job| {
        matcap_core::bake_to_file_on(&recipe, texture.as_deref(), &path, format, overwrite, backend, job)
    })?;
    Ok(made_by.to_string())
}

/// Paint a texture: float32 (height, width, 4), linear light, straight alpha, row 0 = top;
/// with `srgb8`, uint8 8-bit sRGB instead. The GIL is released while painting; `job` and
/// `progress` as for `bake`.
#[pyfunction]
#[pyo3(signature = (spec, srgb8 = false, job = None, progress = None))]
fn paint<'py>(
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

/// Write a linear float32 image of shape (height, width, 3 or 4) atomically as "png"
/// (8-bit sRGB), "png16" or "exr" (linear float). An existing file is kept unless
/// `overwrite` is true (FileExistsError). A `preview` PNG carries the marker `is_preview`
/// finds.
#[pyfunction]
#[pyo3(signature = (image, path, format = "png", overwrite = false, preview = false))]
fn save_image(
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
fn is_preview(py: Python<'_>, path: PathBuf) -> bool {
    py.detach(|| files::is_preview(&path))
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
fn default_recipe() -> PyResult<String> {
    Recipe::default().to_json().map_err(to_py)
}

/// Validate a recipe (dict or JSON string) and return it as JSON with every default filled in,
/// written as the version its fields need (`Recipe::to_json`).
#[pyfunction]
fn normalize_recipe(recipe: &Bound<'_, PyAny>) -> PyResult<String> {
    recipe_of(recipe)?.to_json().map_err(to_py)
}

/// Read and validate a recipe file; relative texture paths are resolved against its folder.
/// Returns the recipe as JSON text, as `normalize_recipe` writes it.
#[pyfunction]
fn read_recipe(py: Python<'_>, path: PathBuf) -> PyResult<String> {
    detached(py, || Recipe::from_file(&path).and_then(|r| r.to_json()))
}

/// Load an environment image as a bake would (it stays cached for the bake) and return what
/// about it is accepted but worth telling the user (an image that is not 2:1), as a tuple.
#[pyfunction]
fn environment_warnings<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyTuple>> {
    let warnings = detached(py, || matcap_core::environment::check_image(&path))?;
    PyTuple::new(py, warnings)
}

/// Panics inside the module, with the GIL released (`in_job`: on a long call's worker thread),
/// so that the tests can hold the boundary to turning every panic into an `InternalError`.
#[pyfunction]
#[pyo3(name = "_panic_for_tests")]
fn panic_for_tests(py: Python<'_>, in_job: bool) -> PyResult<()> {
    let fault = || -> matcap_core::Result<()> { panic!("a fault the tests asked for") };
    if in_job {
        job::run(py, None, None, |_| fault())
    } else {
        detached(py, fault)
    }
}

#[pymodule]
fn matcap_native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("FORMATS", ("png", "png16", "exr", "exr2"))?;
    m.add("MAX_SIZE", matcap_core::limits::MAX_SIZE)?;
    m.add_class::<BakeResult>()?;
    m.add_class::<PyTexture>()?;
    m.add_class::<preview::PyMesh>()?;
    m.add_class::<PyJob>()?;
    m.add("Cancelled", m.py().get_type::<job::Cancelled>())?;
    m.add("InternalError", m.py().get_type::<InternalError>())?;
    let errors = errors::module(m.py())?;
    for name in errors::NAMES {
        m.add(name, errors.getattr(name)?)?;
    }
    m.add_function(wrap_pyfunction!(bake, m)?)?;
    m.add_function(wrap_pyfunction!(bake_to_file, m)?)?;
    m.add_function(wrap_pyfunction!(backends, m)?)?;
    m.add_function(wrap_pyfunction!(warm_up, m)?)?;
    m.add_function(wrap_pyfunction!(paint, m)?)?;
    m.add_function(wrap_pyfunction!(save_image, m)?)?;
    m.add_function(wrap_pyfunction!(is_preview, m)?)?;
    m.add_function(wrap_pyfunction!(linear_to_srgb, m)?)?;
    m.add_function(wrap_pyfunction!(default_recipe, m)?)?;
    m.add_function(wrap_pyfunction!(normalize_recipe, m)?)?;
    m.add_function(wrap_pyfunction!(read_recipe, m)?)?;
    m.add_function(wrap_pyfunction!(environment_warnings, m)?)?;
    m.add_function(wrap_pyfunction!(panic_for_tests, m)?)?;
    m.add_function(wrap_pyfunction!(preview::load_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(preview::render_preview, m)?)?;
    m.add_function(wrap_pyfunction!(preview::frame, m)?)?;
    m.add_function(wrap_pyfunction!(preview::contact_sheet, m)?)?;
    Ok(())
}
