//! The preview's Python face: meshes, cameras and matcaps copied into core values, the render
//! run without the GIL, the image handed back as a numpy array.

use std::path::PathBuf;
use std::sync::Arc;

use matcap_core::error::shortened;
use matcap_core::limits::MAX_SHEET_CELLS;
use matcap_core::preview::{
    self, mesh::MAX_ELEMENTS, render::mat4_of_rows, Camera, Cell, Layout, MatcapImage, Mesh, Object, Settings,
    Workbench,
};
use matcap_core::Error;
use numpy::ndarray::{Array2, Array3};
use numpy::{PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray2, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyList, PySequence, PyTuple};

use crate::bake_result::BakeResult;
use crate::errors::{detached, to_py};
use crate::job::PyJob;

/// A triangle mesh in world space (Blender's +Z up): `positions` and `normals` float32 (N, 3),
/// `indices` uint32 (M, 3). From `load_mesh`, or built from arrays.
#[pyclass(frozen, module = "matcap_native", name = "Mesh")]
pub struct PyMesh {
    pub mesh: Arc<Mesh>,
}

#[pymethods]
impl PyMesh {
    /// A mesh from arrays: positions (N, 3), normals (N, 3) or None to compute them
    /// (area-weighted), indices (M, 3) into the positions.
    #[new]
    #[pyo3(signature = (positions, normals, indices))]
    fn new(
        py: Python<'_>,
        positions: &Bound<'_, PyAny>,
        normals: Option<&Bound<'_, PyAny>>,
        indices: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        Ok(PyMesh { mesh: Arc::new(mesh_of_arrays(py, "mesh", positions, normals, indices)?) })
    }

    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        rows_array(py, &self.mesh.positions)
    }

    #[getter]
    fn normals<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        rows_array(py, &self.mesh.normals)
    }

    #[getter]
    fn indices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<u32>> {
        rows_array(py, &self.mesh.indices)
    }

    fn __repr__(&self) -> String {
        format!("<Mesh {} vertices, {} triangles>", self.mesh.positions.len(), self.mesh.indices.len())
    }
}

/// Rows of three as an (N, 3) array.
fn rows_array<'py, T: numpy::Element + Copy>(py: Python<'py>, rows: &[[T; 3]]) -> Bound<'py, PyArray2<T>> {
    let flat: Vec<T> = rows.as_flattened().to_vec();
    PyArray2::from_owned_array(py, Array2::from_shape_vec((rows.len(), 3), flat).expect("rows of three"))
}

/// An (N, 3) array-like of numbers as rows of `T`, through numpy's own conversion to `dtype`.
/// An array's shape is checked before anything is copied (a broadcast (10⁹, 3) view holds a
/// few bytes; its copy, 22.9 GB); with `whole`, its values must be whole numbers (indices).
fn rows_of<T: numpy::Element + Copy>(
    field: &str,
    value: &Bound<'_, PyAny>,
    dtype: &str,
    whole: bool,
) -> PyResult<Vec<[T; 3]>> {
    let numpy = value.py().import("numpy")?;
    let bad = |why: String| to_py(Error::invalid(field, why));
    let given = if value.is_instance_of::<PyUntypedArray>() {
        value.clone()
    } else {
        numpy.call_method1("asarray", (value,)).map_err(|e| bad(format!("must be an (N, 3) array of numbers ({e})")))?
    };
    let shape: Vec<usize> = given.getattr("shape")?.extract()?;
    if shape.len() != 2 {
        return Err(bad(format!("must be an (N, 3) array (got {} dimensions)", shape.len())));
    }
    if shape[1] != 3 {
        return Err(bad(format!("must have 3 columns (got shape {shape:?})")));
    }
    if shape[0] > MAX_ELEMENTS {
        return Err(bad(format!("has {} rows, over the {MAX_ELEMENTS} a mesh may have", shape[0])));
    }
    let kind: String = given.getattr("dtype")?.getattr("kind")?.extract()?;
    if !"biuf".contains(kind.as_str()) {
        let dtype = given.getattr("dtype")?.str()?.to_string();
        return Err(bad(format!("must hold numbers (got dtype {dtype})")));
    }
    if whole && kind == "f" && shape[0] > 0 {
        let fraction = numpy.call_method1("not_equal", (&given, numpy.call_method1("floor", (&given,))?))?;
        if fraction.call_method0("any")?.extract::<bool>()? {
            let at: usize = numpy.call_method1("argmax", (fraction,))?.extract()?;
            let first = given.call_method0("ravel")?.get_item(at)?.str()?.to_string();
            return Err(bad(format!("must be whole numbers, vertex indices (got {first} in row {})", at / 3)));
        }
    }
    let array = numpy
        .call_method1("ascontiguousarray", (&given, dtype))
        .map_err(|e| bad(format!("must be an (N, 3) array of numbers ({e})")))?;
    let array: PyReadonlyArray2<'_, T> = array.extract().map_err(|_| bad("must be an (N, 3) array".into()))?;
    let values = array.as_slice().map_err(|e| bad(e.to_string()))?;
    Ok(values.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
}

/// A mesh from Python arrays; indices are checked as integers first, so that a negative one
/// is reported rather than wrapped.
fn mesh_of_arrays(
    py: Python<'_>,
    field: &str,
    positions: &Bound<'_, PyAny>,
    normals: Option<&Bound<'_, PyAny>>,
    indices: &Bound<'_, PyAny>,
) -> PyResult<Mesh> {
    let positions = rows_of::<f32>(&format!("{field}.positions"), positions, "float32", false)?;
    let normals = normals
        .filter(|n| !n.is_none())
        .map(|n| rows_of::<f32>(&format!("{field}.normals"), n, "float32", false))
        .transpose()?;
    let wide = rows_of::<i64>(&format!("{field}.indices"), indices, "int64", true)?;
    let mut narrow = Vec::with_capacity(wide.len());
    for (t, triangle) in wide.iter().enumerate() {
        if triangle.iter().any(|&i| !(0..=u32::MAX as i64).contains(&i)) {
            return Err(to_py(Error::invalid(
                format!("{field}.indices[{t}]"),
                format!("{triangle:?} is not a vertex"),
            )));
        }
        narrow.push(triangle.map(|i| i as u32));
    }
    detached(py, || Mesh::new(field, positions, normals, narrow))
}

/// Read a mesh file (glTF 2.0 .gltf/.glb, Wavefront .obj) into world space, converted to
/// Blender's +Z up as its importers do. The GIL is released while reading.
#[pyfunction]
pub fn load_mesh(py: Python<'_>, path: PathBuf) -> PyResult<PyMesh> {
    let mesh = detached(py, || preview::load::load_mesh(&path))?;
    Ok(PyMesh { mesh: Arc::new(mesh) })
}

/// One entry of `render_preview`'s meshes, as core values.
struct SceneObject {
    mesh: Arc<Mesh>,
    matrix: glam::Mat4,
    base_color: Option<[f32; 3]>,
}

/// `meshes`: a Mesh, a (positions, normals, indices) tuple, a dict {"mesh", "matrix",
/// "base_color", "shading"}, or a list of any of those.
fn scene_of(py: Python<'_>, meshes: &Bound<'_, PyAny>) -> PyResult<Vec<SceneObject>> {
    let single =
        meshes.cast::<PyMesh>().is_ok() || meshes.is_instance_of::<PyTuple>() || meshes.is_instance_of::<PyDict>();
    let entries: Vec<Bound<'_, PyAny>> = if single {
        vec![meshes.clone()]
    } else if let Ok(list) = meshes.cast::<PyList>() {
        list.iter().collect()
    } else {
        return Err(to_py(Error::invalid(
            "meshes",
            "must be a Mesh, a (positions, normals, indices) tuple, a dict or a list of those",
        )));
    };
    // Named by index as the renderer names them, a single one too.
    entries.iter().enumerate().map(|(i, entry)| object_of(py, &format!("meshes[{i}]"), entry)).collect()
}

fn object_of(py: Python<'_>, field: &str, entry: &Bound<'_, PyAny>) -> PyResult<SceneObject> {
    let Ok(dict) = entry.cast::<PyDict>() else {
        return Ok(SceneObject {
            mesh: mesh_argument(py, field, entry)?,
            matrix: glam::Mat4::IDENTITY,
            base_color: None,
        });
    };
    for key in dict.keys() {
        let key: String = key.extract()?;
        if !["mesh", "matrix", "base_color", "shading"].contains(&key.as_str()) {
            return Err(to_py(Error::invalid(
                format!("{field}.{key}"),
                "unknown key (expected \"mesh\", \"matrix\", \"base_color\" or \"shading\")",
            )));
        }
    }
    let Some(mesh) = dict.get_item("mesh")? else {
        return Err(to_py(Error::invalid(format!("{field}.mesh"), "is missing")));
    };
    let mut mesh = mesh_argument(py, &format!("{field}.mesh"), &mesh)?;
    let matrix = match dict.get_item("matrix")? {
        Some(m) => matrix_of(&format!("{field}.matrix"), &m)?,
        None => glam::Mat4::IDENTITY,
    };
    let base_color = dict.get_item("base_color")?.map(|c| colour_of(&format!("{field}.base_color"), &c)).transpose()?;
    match dict.get_item("shading")?.map(|s| s.extract::<String>()).transpose()?.as_deref() {
        None | Some("smooth") => {}
        Some("flat") => mesh = Arc::new(py.detach(|| mesh.flat())),
        Some(other) => {
            return Err(to_py(Error::invalid(
                format!("{field}.shading"),
                format!("{other:?} is not \"smooth\" or \"flat\""),
            )))
        }
    }
    Ok(SceneObject { mesh, matrix, base_color })
}

/// A Mesh, or a (positions, normals, indices) tuple.
fn mesh_argument(py: Python<'_>, field: &str, value: &Bound<'_, PyAny>) -> PyResult<Arc<Mesh>> {
    if let Ok(mesh) = value.cast::<PyMesh>() {
        return Ok(mesh.get().mesh.clone());
    }
    let tuple = value
        .cast::<PyTuple>()
        .ok()
        .filter(|t| t.len() == 3)
        .ok_or_else(|| to_py(Error::invalid(field, "must be a Mesh or a (positions, normals, indices) tuple")))?;
    let normals = tuple.get_item(1)?;
    Ok(Arc::new(mesh_of_arrays(py, field, &tuple.get_item(0)?, Some(&normals), &tuple.get_item(2)?)?))
}

/// A row-major 4×4 array-like (a numpy array, nested lists, Blender's Matrix).
fn matrix_of(field: &str, value: &Bound<'_, PyAny>) -> PyResult<glam::Mat4> {
    let numpy = value.py().import("numpy")?;
    let bad = || to_py(Error::invalid(field, "must be a 4×4 matrix of numbers"));
    let array = numpy.call_method1("asarray", (value, "float64")).map_err(|_| bad())?;
    let array: PyReadonlyArray2<'_, f64> = array.extract().map_err(|_| bad())?;
    if array.shape() != [4, 4] {
        return Err(bad());
    }
    let a = array.as_array();
    let rows: [[f64; 4]; 4] = std::array::from_fn(|r| std::array::from_fn(|c| a[[r, c]]));
    if !rows.iter().flatten().all(|v| v.is_finite() && v.abs() <= f32::MAX as f64) {
        return Err(to_py(Error::invalid(field, "must hold finite numbers")));
    }
    Ok(mat4_of_rows(rows))
}

fn colour_of(field: &str, value: &Bound<'_, PyAny>) -> PyResult<[f32; 3]> {
    value.extract::<[f32; 3]>().map_err(|_| to_py(Error::invalid(field, "must be three numbers (r, g, b)")))
}

/// A BakeResult, or a path to a PNG / EXR / two-pass EXR (decoded once while the file is
/// unchanged).
fn matcap_of(py: Python<'_>, matcap: &Bound<'_, PyAny>) -> PyResult<Arc<MatcapImage>> {
    if let Ok(baked) = matcap.cast::<BakeResult>() {
        let baked = baked.get();
        let (d, s) = (baked.diffuse.bind(py).readonly(), baked.specular.bind(py).readonly());
        let values = |a: &numpy::PyReadonlyArray3<'_, f32>| a.as_slice().map(<[f32]>::to_vec);
        let (d, s) = (values(&d), values(&s));
        let (Ok(d), Ok(s)) = (d, s) else {
            return Err(to_py(Error::invalid("matcap", "its arrays are not contiguous")));
        };
        return Ok(Arc::new(MatcapImage::of_passes(baked.size, &d, &s)));
    }
    let path: PathBuf =
        matcap.extract().map_err(|_| to_py(Error::invalid("matcap", "must be a BakeResult or a path to an image")))?;
    detached(py, || MatcapImage::cached(&path))
}

/// Draw meshes with a matcap as Blender's Workbench does (docs/preview.md#what-it-draws), on `backend`
/// ("auto", "gpu" or "cpu", as for `bake`): float32 (height, width, 4), linear, straight
/// alpha, row 0 = the top; with `report_backend`, (that, who drew it). `view` (world →
/// camera) and `projection` (camera → OpenGL clip, as `Object.calc_matrix_camera` returns
/// it) are row-major 4×4s. The GIL is released while drawing; `job` and `progress` as for
/// `bake`.
#[pyfunction]
#[pyo3(signature = (meshes, matcap, view, projection, size = None, base_color = (0.8, 0.8, 0.8),
    background = (0.05, 0.05, 0.05, 1.0), flip = false, samples = None, backend = "auto", report_backend = false,
    job = None, progress = None, workbench = "5.0"))]
#[allow(clippy::too_many_arguments)]
pub fn render_preview<'py>(
    py: Python<'py>,
    meshes: &Bound<'py, PyAny>,
    matcap: &Bound<'py, PyAny>,
    view: &Bound<'py, PyAny>,
    projection: &Bound<'py, PyAny>,
    size: Option<&Bound<'py, PyAny>>,
    base_color: (f32, f32, f32),
    background: (f32, f32, f32, f32),
    flip: bool,
    samples: Option<&Bound<'py, PyAny>>,
    backend: &str,
    report_backend: bool,
    job: Option<&Bound<'py, PyJob>>,
    progress: Option<&Bound<'py, PyAny>>,
    workbench: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let backend: matcap_core::Backend = backend.parse().map_err(to_py)?;
    let workbench: Workbench = workbench.parse().map_err(to_py)?;
    let size = pair_or("size", size, (512, 512))?;
    let samples = whole_or("samples", samples, 1)?;
    let scene = scene_of(py, meshes)?;
    let camera = Camera::new(matrix_of("view", view)?, matrix_of("projection", projection)?)
        .map_err(to_py)?
        .for_workbench(workbench);
    let matcap = matcap_of(py, matcap)?;
    let default_colour = default_colour_of(base_color)?;
    let settings = settings_of(size, background, flip, samples);
    let (image, made_by) = crate::job::run(py, job, progress, |job| {
        let objects: Vec<Object> = scene
            .iter()
            .map(|o| Object { mesh: &o.mesh, matrix: o.matrix, base_color: o.base_color.unwrap_or(default_colour) })
            .collect();
        matcap_core::render_on(&objects, &matcap, &camera, &settings, backend, job)
    })?;
    let array = Array3::from_shape_vec((image.height, image.width, 4), image.rgba).expect("height·width·4 floats");
    let array = PyArray3::from_owned_array(py, array).into_any();
    if report_backend {
        return Ok((array, made_by.to_string()).into_pyobject(py)?.into_any());
    }
    Ok(array)
}

/// The base colour of meshes without their own, checked here: the core checks the colours of
/// the objects that take it.
fn default_colour_of(base_color: (f32, f32, f32)) -> PyResult<[f32; 3]> {
    let colour = [base_color.0, base_color.1, base_color.2];
    preview::render::check_colour("base_color", &colour).map_err(to_py)?;
    Ok(colour)
}

/// How each picture is drawn, from the Python arguments.
fn settings_of(size: (usize, usize), background: (f32, f32, f32, f32), flip: bool, samples: usize) -> Settings {
    let background = [background.0, background.1, background.2, background.3];
    Settings { width: size.0, height: size.1, background, flip, samples }
}

/// A camera's view and projection, row-major float64 4×4s.
type ViewAndProjection<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);

/// A view and projection (row-major float64 4×4s) of Blender's default perspective lens that
/// frame `mesh` in an image of `size`, looking from `direction` (from the mesh's centre
/// towards the camera; the default is Blender's front view), world Z up.
#[pyfunction]
#[pyo3(signature = (mesh, size = None, direction = (0.0, -1.0, 0.0)))]
pub fn frame<'py>(
    py: Python<'py>,
    mesh: &Bound<'py, PyAny>,
    size: Option<&Bound<'py, PyAny>>,
    direction: (f32, f32, f32),
) -> PyResult<ViewAndProjection<'py>> {
    let size = pair_or("size", size, (512, 512))?;
    let mesh = mesh_argument(py, "mesh", mesh)?;
    let camera = Camera::frame(&mesh, size.0, size.1, glam::Vec3::from(direction)).map_err(to_py)?;
    let rows = |m: glam::Mat4| {
        let rows = m.transpose().to_cols_array();
        PyArray2::from_owned_array(py, Array2::from_shape_vec((4, 4), rows.map(f64::from).to_vec()).expect("4×4"))
    };
    Ok((rows(camera.view), rows(camera.projection)))
}

/// One mesh with each of `matcaps` (BakeResults or matcap files) in a grid of `cell`-sized
/// pictures, each labelled (by default a file's name, or "bake N"): float32 (height, width, 4),
/// linear, straight alpha, row 0 = the top. Without `view` and `projection` the mesh is framed
/// from the front (`frame`). The GIL is released while drawing; `job` and `progress` as for
/// `bake` (the matcap files are decoded before, each looking for Ctrl+C after it).
#[pyfunction]
#[pyo3(signature = (mesh, matcaps, labels = None, view = None, projection = None, cell = None, columns = None,
    base_color = (0.8, 0.8, 0.8), background = (0.05, 0.05, 0.05, 1.0), flip = false, samples = None,
    workbench = "5.0", job = None, progress = None))]
#[allow(clippy::too_many_arguments)]
pub fn contact_sheet<'py>(
    py: Python<'py>,
    mesh: &Bound<'py, PyAny>,
    matcaps: &Bound<'py, PyAny>,
    labels: Option<&Bound<'py, PyAny>>,
    view: Option<&Bound<'py, PyAny>>,
    projection: Option<&Bound<'py, PyAny>>,
    cell: Option<&Bound<'py, PyAny>>,
    columns: Option<&Bound<'py, PyAny>>,
    base_color: (f32, f32, f32),
    background: (f32, f32, f32, f32),
    flip: bool,
    samples: Option<&Bound<'py, PyAny>>,
    workbench: &str,
    job: Option<&Bound<'py, PyJob>>,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray3<f32>>> {
    let workbench: Workbench = workbench.parse().map_err(to_py)?;
    let cell = pair_or("cell", cell, (256, 256))?;
    let columns = columns.filter(|c| !c.is_none()).map(|c| whole_of("columns", c)).transpose()?;
    let samples = whole_or("samples", samples, 1)?;
    let matcaps = items_of("matcaps", matcaps)?;
    let labels = labels
        .filter(|l| !l.is_none())
        .map(|l| {
            items_of("labels", l)?
                .iter()
                .enumerate()
                .map(|(i, label)| {
                    label.extract::<String>().map_err(|_| to_py(Error::invalid(format!("labels[{i}]"), "must be text")))
                })
                .collect::<PyResult<Vec<String>>>()
        })
        .transpose()?;
    let scene = scene_of(py, mesh)?;
    let [object] = scene.as_slice() else {
        return Err(to_py(Error::invalid("mesh", "must be one mesh (a Mesh, a tuple of arrays or a dict)")));
    };
    // (A thousand files take seconds to decode: Ctrl+C is looked for after each.)
    let decoded = matcaps
        .iter()
        .map(|m| {
            let matcap = matcap_of(py, m)?;
            py.check_signals()?;
            Ok(matcap)
        })
        .collect::<PyResult<Vec<_>>>()?;
    let labels = match labels {
        Some(labels) if labels.len() != matcaps.len() => {
            return Err(to_py(Error::invalid(
                "labels",
                format!("needs one label per matcap: {} (got {})", matcaps.len(), labels.len()),
            )))
        }
        Some(labels) => labels,
        None => matcaps.iter().enumerate().map(|(i, m)| default_label(m, i)).collect(),
    };
    let camera = match (view, projection) {
        (Some(v), Some(p)) => Camera::new(matrix_of("view", v)?, matrix_of("projection", p)?).map_err(to_py)?,
        (None, None) => Camera::frame(&object.mesh, cell.0, cell.1, glam::Vec3::NEG_Y).map_err(to_py)?,
        _ => return Err(to_py(Error::invalid("view", "give both view and projection, or neither"))),
    }
    .for_workbench(workbench);
    let default_colour = default_colour_of(base_color)?;
    let render = settings_of(cell, background, flip, samples);
    let sheet = crate::job::run(py, job, progress, |job| {
        let cells: Vec<Cell> = decoded.iter().zip(&labels).map(|(matcap, label)| Cell { matcap, label }).collect();
        let object = Object {
            mesh: &object.mesh,
            matrix: object.matrix,
            base_color: object.base_color.unwrap_or(default_colour),
        };
        preview::contact_sheet_cancellable(object, &cells, &camera, &Layout { columns, render }, job)
    })?;
    let array = Array3::from_shape_vec((sheet.height, sheet.width, 4), sheet.rgba).expect("height·width·4 floats");
    Ok(PyArray3::from_owned_array(py, array))
}

/// A whole number of at least 1 given for `field`, checked here: PyO3's own conversion to
/// usize would speak as Python's OverflowError ("can't convert negative int to unsigned").
fn whole_of(field: &str, value: &Bound<'_, PyAny>) -> PyResult<usize> {
    let n = if value.is_instance_of::<PyBool>() { None } else { value.extract::<u64>().ok() };
    match n.and_then(|n| usize::try_from(n).ok()).filter(|&n| n >= 1) {
        Some(n) => Ok(n),
        None => {
            let got = value.repr().map(|r| shortened(&r.to_string(), 40).into_owned()).unwrap_or_default();
            Err(to_py(Error::invalid(field, format!("must be a whole number of at least 1 (got {got})"))))
        }
    }
}

fn whole_or(field: &str, value: Option<&Bound<'_, PyAny>>, default: usize) -> PyResult<usize> {
    value.filter(|v| !v.is_none()).map_or(Ok(default), |v| whole_of(field, v))
}

/// A (width, height) pair of whole numbers given for `field`, or `default` when None.
fn pair_or(field: &str, value: Option<&Bound<'_, PyAny>>, default: (usize, usize)) -> PyResult<(usize, usize)> {
    let Some(value) = value.filter(|v| !v.is_none()) else { return Ok(default) };
    let pair = value
        .cast::<PySequence>()
        .ok()
        .filter(|p| p.len().ok() == Some(2) && !value.is_instance_of::<pyo3::types::PyString>())
        .ok_or_else(|| to_py(Error::invalid(field, "must be two whole numbers (width, height)")))?;
    Ok((whole_of(&format!("{field}[0]"), &pair.get_item(0)?)?, whole_of(&format!("{field}[1]"), &pair.get_item(1)?)?))
}

/// The items of a list or tuple given for `field`, its length checked before they are read:
/// extracting a `range(10**10)` would first ask for room for all of it.
fn items_of<'py>(field: &str, value: &Bound<'py, PyAny>) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let bad = || to_py(Error::invalid(field, "must be a list"));
    if value.is_instance_of::<pyo3::types::PyString>() {
        return Err(bad());
    }
    let sequence = value.cast::<PySequence>().map_err(|_| bad())?;
    let len = sequence.len()?;
    if len > MAX_SHEET_CELLS {
        return Err(to_py(Error::invalid(
            field,
            format!("has {len} items; a sheet has at most {MAX_SHEET_CELLS} cells"),
        )));
    }
    (0..len).map(|i| sequence.get_item(i)).collect()
}

/// A matcap's label when none is given: a file's name, or "bake N" for the Nth given.
fn default_label(matcap: &Bound<'_, PyAny>, index: usize) -> String {
    match matcap.extract::<PathBuf>() {
        Ok(path) => path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned()),
        Err(_) => format!("bake {}", index + 1),
    }
}
