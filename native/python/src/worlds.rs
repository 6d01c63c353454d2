//! Where recipes' world names are found (`matcap_core::environment::worlds`).

use std::path::PathBuf;

use pyo3::prelude::*;

/// Find the world HDRIs that recipes name in `folder` from now on; `None` (or an empty path,
/// what Blender gives where it has no such folder) finds them nowhere.
#[pyfunction]
pub(crate) fn set_worlds_folder(folder: Option<PathBuf>) {
    matcap_core::environment::worlds::set_folder(folder.filter(|f| !f.as_os_str().is_empty()));
}

/// The world HDRIs' file names in the folder `set_worlds_folder` gave, sorted; none where
/// there is none or it cannot be read.
#[pyfunction]
pub(crate) fn world_names() -> Vec<String> {
    matcap_core::environment::worlds::folder().map(|f| matcap_core::environment::worlds::names(&f)).unwrap_or_default()
}
