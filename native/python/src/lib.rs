//! `matcap_native`: the Python face of `matcap_core`. It copies Python values into Rust values,
//! releases the GIL, runs the core and converts results and errors back; no logic lives here.
//! Python documents are read in `document`, the result and texture classes live in
//! `bake_result` and `texture`, and the functions are grouped by family: `bake`, `paint`,
//! `images`, `recipes`, `worlds` and `preview`; `job` holds `Job` (progress and cancel) and
//! `errors` the exceptions and the panic boundary.

mod bake;
mod bake_result;
mod document;
mod errors;
mod images;
mod job;
mod paint;
mod preview;
mod recipes;
mod texture;
mod worlds;

use pyo3::prelude::*;

#[pymodule]
fn matcap_native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("FORMATS", ("png", "png16", "exr", "exr2"))?;
    m.add("MAX_SIZE", matcap_core::limits::MAX_SIZE)?;
    m.add_class::<bake_result::BakeResult>()?;
    m.add_class::<texture::PyTexture>()?;
    m.add_class::<preview::PyMesh>()?;
    m.add_class::<job::PyJob>()?;
    m.add("Cancelled", m.py().get_type::<errors::Cancelled>())?;
    m.add("InternalError", m.py().get_type::<errors::InternalError>())?;
    let errors = errors::module(m.py())?;
    for name in errors::NAMES {
        m.add(name, errors.getattr(name)?)?;
    }
    m.add_function(wrap_pyfunction!(bake::bake, m)?)?;
    m.add_function(wrap_pyfunction!(bake::bake_to_file, m)?)?;
    m.add_function(wrap_pyfunction!(bake::backends, m)?)?;
    m.add_function(wrap_pyfunction!(bake::warm_up, m)?)?;
    m.add_function(wrap_pyfunction!(paint::paint, m)?)?;
    m.add_function(wrap_pyfunction!(images::save_image, m)?)?;
    m.add_function(wrap_pyfunction!(images::is_preview, m)?)?;
    m.add_function(wrap_pyfunction!(images::linear_to_srgb, m)?)?;
    m.add_function(wrap_pyfunction!(recipes::default_recipe, m)?)?;
    m.add_function(wrap_pyfunction!(recipes::normalize_recipe, m)?)?;
    m.add_function(wrap_pyfunction!(recipes::read_recipe, m)?)?;
    m.add_function(wrap_pyfunction!(recipes::environment_warnings, m)?)?;
    m.add_function(wrap_pyfunction!(worlds::set_worlds_folder, m)?)?;
    m.add_function(wrap_pyfunction!(worlds::world_names, m)?)?;
    m.add_function(wrap_pyfunction!(job::panic_for_tests, m)?)?;
    m.add_function(wrap_pyfunction!(preview::load_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(preview::render_preview, m)?)?;
    m.add_function(wrap_pyfunction!(preview::frame, m)?)?;
    m.add_function(wrap_pyfunction!(preview::contact_sheet, m)?)?;
    Ok(())
}
