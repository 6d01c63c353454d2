//! Recipes from Python: the default, a recipe normalised or read from its file, and what an
//! environment image is worth telling the user.

use std::path::PathBuf;

use matcap_core::Recipe;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::document::recipe_of;
use crate::errors::{detached, to_py};

/// The default recipe as JSON text: what `{}` means.
#[pyfunction]
pub fn default_recipe() -> PyResult<String> {
    Recipe::default().to_json().map_err(to_py)
}

/// Validate a recipe (dict or JSON string) and return it as JSON with every default filled in,
/// written as the version its fields need (`Recipe::to_json`).
#[pyfunction]
pub fn normalize_recipe(recipe: &Bound<'_, PyAny>) -> PyResult<String> {
    recipe_of(recipe)?.to_json().map_err(to_py)
}

/// Read and validate a recipe file; relative texture paths are resolved against its folder.
/// Returns the recipe as JSON text, as `normalize_recipe` writes it.
#[pyfunction]
pub fn read_recipe(py: Python<'_>, path: PathBuf) -> PyResult<String> {
    detached(py, || Recipe::from_file(&path).and_then(|r| r.to_json()))
}

/// Load an environment image as a bake would (it stays cached for the bake) and return what
/// about it is accepted but worth telling the user (an image that is not 2:1), as a tuple.
#[pyfunction]
pub fn environment_warnings<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyTuple>> {
    let warnings = detached(py, || matcap_core::environment::check_image(&path))?;
    PyTuple::new(py, warnings)
}
