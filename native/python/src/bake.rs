//! Baking from Python: a bake into arrays or straight into a file, on the backend asked for,
//! and the backends there are.

use std::path::PathBuf;

use matcap_core::files::Format;
use matcap_core::{bake_on, Backend};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::bake_result::BakeResult;
use crate::document::recipe_of;
use crate::errors::to_py;
use crate::job::{self, PyJob};
use crate::texture::texture_argument;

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
pub fn bake(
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
    BakeResult::new(py, m, made_by.to_string())
}

/// What can bake here: the CPU, then each GPU adapter found, as dicts with "backend" ("cpu"
/// or "gpu"), "name", "type" ("cpu" for the CPU and for software adapters, else "discrete",
/// "integrated", "virtual" or "other"), "driver", "api" and "hardware" (whether "auto" may
/// use it). The GIL is released while adapters are searched for.
#[pyfunction]
pub fn backends<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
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
pub fn warm_up(backend: &str) -> PyResult<()> {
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
pub fn bake_to_file(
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
