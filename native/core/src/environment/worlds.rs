//! Blender's bundled studio-light world HDRIs, which a recipe's environment may name
//! (`"world": "forest.exr"`) so that a recipe or preset works on any install: the folder that
//! holds them is set once by the caller that knows it (the add-on, as it starts), and a name
//! is found there as a bake loads its environment.

use std::path::{Path, PathBuf};
use std::sync::RwLock;

use crate::error::{Error, Result};

/// The file endings of a world HDRI.
const EXTENSIONS: [&str; 2] = ["exr", "hdr"];

/// Where `environment.world` names are found; none until `set_folder`.
static FOLDER: RwLock<Option<PathBuf>> = RwLock::new(None);

/// Find world names in `folder` from now on (`None`: nowhere).
pub fn set_folder(folder: Option<PathBuf>) {
    *FOLDER.write().unwrap_or_else(|p| p.into_inner()) = folder;
}

/// The folder `set_folder` gave.
pub fn folder() -> Option<PathBuf> {
    FOLDER.read().unwrap_or_else(|p| p.into_inner()).clone()
}

/// The world HDRIs' file names in `folder`, sorted; none where it cannot be read.
pub fn names(folder: &Path) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(folder) else { return Vec::new() };
    let mut names: Vec<String> = entries
        .filter_map(|entry| entry.ok()?.file_name().into_string().ok())
        .filter(|name| {
            let ending = name.rsplit_once('.').map(|(_, e)| e.to_ascii_lowercase());
            ending.is_some_and(|e| EXTENSIONS.contains(&e.as_str()))
        })
        .collect();
    names.sort();
    names
}

/// The file of world `name` in `folder` (the set folder's, for a bake), its case ignored
/// ("Forest.exr"), as on a file system that ignores it. The error names
/// `environment.world` and says which worlds there are.
pub fn path(folder: Option<&Path>, name: &str) -> Result<PathBuf> {
    let Some(folder) = folder else {
        return Err(Error::invalid(
            "environment.world",
            format!(
                "{name:?} names one of Blender's bundled world HDRIs, but no folder of them is set (the add-on and the batch command set Blender's; in Python, matcap_native.set_worlds_folder); elsewhere give environment.image, the file's path"
            ),
        ));
    };
    let names = names(folder);
    match names.iter().find(|n| n.to_lowercase() == name.to_lowercase()) {
        Some(found) => Ok(folder.join(found)),
        None => {
            let bundled = if names.is_empty() { "none".to_owned() } else { names.join(", ") };
            Err(Error::invalid(
                "environment.world",
                format!("Blender has no studio-light world HDRI '{name}' (it has {bundled})"),
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_world_is_found_by_name_whatever_its_case_and_a_missing_one_lists_the_others() {
        let dir = tempfile::tempdir().unwrap();
        for name in ["forest.exr", "City.HDR", "notes.txt", "sunset.exr"] {
            std::fs::write(dir.path().join(name), b"").unwrap();
        }
        assert_eq!(names(dir.path()), ["City.HDR", "forest.exr", "sunset.exr"]);
        assert_eq!(path(Some(dir.path()), "Forest.EXR").unwrap(), dir.path().join("forest.exr"));
        assert_eq!(path(Some(dir.path()), "city.hdr").unwrap(), dir.path().join("City.HDR"));
        let e = path(Some(dir.path()), "moon.exr").unwrap_err().to_string();
        assert_eq!(
            e,
            "environment.world: Blender has no studio-light world HDRI 'moon.exr' (it has City.HDR, forest.exr, sunset.exr)"
        );
        let e = path(Some(&dir.path().join("nowhere")), "forest.exr").unwrap_err().to_string();
        assert!(e.ends_with("(it has none)"), "{e}");
        let e = path(None, "forest.exr").unwrap_err().to_string();
        assert!(e.starts_with("environment.world: \"forest.exr\" names one of Blender's bundled world HDRIs"), "{e}");
    }
}
