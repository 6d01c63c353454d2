//! Which processor bakes (docs/gpu.md): the caller's choice, what is available, and the bake
//! that honours the choice and says who made the result.

use std::fmt;
use std::path::Path;
use std::str::FromStr;

use crate::bake::{bake_with_texture, Matcap};
use crate::error::{Error, Result};
use crate::files::{self, Format};
use crate::preview::{self, Camera, Image, MatcapImage, Object, Settings};
use crate::recipe::Recipe;
use crate::texture::Texture;

/// A caller's choice of processor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Backend {
    /// A hardware GPU where one is found and the job is worth it, else the CPU; never a
    /// software adapter.
    #[default]
    Auto,
    /// Any GPU adapter, software ones (lavapipe) included; an error where there is none.
    Gpu,
    Cpu,
}

impl FromStr for Backend {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        match s {
            "auto" => Ok(Backend::Auto),
            "gpu" => Ok(Backend::Gpu),
            "cpu" => Ok(Backend::Cpu),
            _ => Err(Error::invalid("backend", format!("must be \"auto\", \"gpu\" or \"cpu\", not {s:?}"))),
        }
    }
}

/// A GPU adapter as the user sees it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Adapter {
    pub name: String,
    /// "discrete", "integrated", "virtual", "cpu" (a software rasteriser) or "other".
    pub kind: &'static str,
    pub driver: String,
    /// The graphics API: "vulkan", "dx12", "metal".
    pub api: String,
}

impl Adapter {
    /// A real GPU, not a software one: what `Backend::Auto` may pick.
    pub fn is_hardware(&self) -> bool {
        matches!(self.kind, "discrete" | "integrated" | "virtual")
    }
}

/// Who made a result.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum MadeBy {
    /// The CPU; with `Backend::Auto`, why not the GPU, where one was asked for or found.
    Cpu {
        reason: Option<String>,
    },
    Gpu(Adapter),
}

impl fmt::Display for MadeBy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MadeBy::Cpu { reason: None } => write!(f, "cpu"),
            MadeBy::Cpu { reason: Some(reason) } => write!(f, "cpu ({reason})"),
            MadeBy::Gpu(adapter) => write!(f, "gpu: {} ({}, {})", adapter.name, adapter.kind, adapter.api),
        }
    }
}

/// Why `Backend::Gpu` fails in a build without the GPU path.
#[cfg(not(feature = "gpu"))]
const NO_GPU_PATH: &str = "this build has no GPU path (the macOS wheels bake on the CPU)";

/// Every processor available to bake: the CPU, then each GPU adapter found (empty in a build
/// without the GPU path).
pub fn adapters() -> Vec<Adapter> {
    #[cfg(feature = "gpu")]
    return crate::gpu::adapters();
    #[cfg(not(feature = "gpu"))]
    Vec::new()
}

/// Start creating the device `backend` would use on a thread of its own, so that the first
/// bake does not wait for it; returns at once.
pub fn warm_up(backend: Backend) {
    #[cfg(feature = "gpu")]
    crate::gpu::warm_up(backend);
    #[cfg(not(feature = "gpu"))]
    let _ = backend;
}

/// Bake a validated recipe (with `texture` in place of its own, where given) on `backend`,
/// and say who made it. `Auto` falls back to the CPU where the GPU fails or cannot take the
/// job, and says why; `Gpu` reports that as an error instead.
pub fn bake_on(recipe: &Recipe, texture: Option<&Texture>, backend: Backend) -> Result<(Matcap, MadeBy)> {
    let on_cpu = |reason: Option<String>| (bake_with_texture(recipe, texture), MadeBy::Cpu { reason });
    match backend {
        Backend::Cpu => Ok(on_cpu(None)),
        #[cfg(feature = "gpu")]
        Backend::Auto | Backend::Gpu => match crate::gpu::bake(recipe, texture, backend) {
            Ok(Some((matcap, adapter))) => Ok((matcap, MadeBy::Gpu(adapter))),
            // Auto found no hardware GPU: the CPU, as asked.
            Ok(None) => Ok(on_cpu(None)),
            Err(reason) if backend == Backend::Auto => Ok(on_cpu(Some(reason))),
            Err(reason) => Err(Error::unavailable("backend", reason)),
        },
        #[cfg(not(feature = "gpu"))]
        Backend::Auto => Ok(on_cpu(None)),
        #[cfg(not(feature = "gpu"))]
        Backend::Gpu => Err(Error::unavailable("backend", NO_GPU_PATH)),
    }
}

/// The largest export baked whole on the GPU: a larger one streams bands of rows from the CPU,
/// since three 8192² float images would hold 2.4 GB where the streamed export holds tens of MB.
pub const GPU_EXPORT_MAX_SIZE: u32 = 4096;

/// `files::bake_to_file` on `backend`, saying who made the file: where the GPU takes the job
/// (up to `GPU_EXPORT_MAX_SIZE`), baked whole there and written; else streamed from the CPU
/// (with the reason where the GPU was asked for or found). An existing file is refused before
/// anything is baked. `Gpu` fails as for `bake_on` when the GPU fails.
pub fn bake_to_file_on(
    recipe: &Recipe,
    texture: Option<&Texture>,
    path: &Path,
    format: Format,
    overwrite: bool,
    backend: Backend,
) -> Result<MadeBy> {
    recipe.validate()?;
    let stream = |texture: Option<&Texture>, reason: Option<String>| -> Result<MadeBy> {
        files::bake_to_file(recipe, texture, path, format, overwrite)?;
        Ok(MadeBy::Cpu { reason })
    };
    if backend == Backend::Cpu {
        return stream(texture, None);
    }
    if recipe.size > GPU_EXPORT_MAX_SIZE {
        return stream(texture, Some(format!("exports over {GPU_EXPORT_MAX_SIZE}² stream from the CPU")));
    }
    #[cfg(feature = "gpu")]
    {
        files::check_target(path, overwrite)?;
        let own = if texture.is_none() { crate::bake::load_texture(recipe)? } else { None };
        let texture = texture.or(own.as_deref());
        match crate::gpu::bake(recipe, texture, backend) {
            Ok(Some((matcap, adapter))) => {
                files::save(matcap.passes(), path, format, overwrite)?;
                Ok(MadeBy::Gpu(adapter))
            }
            Ok(None) => stream(texture, None),
            Err(reason) if backend == Backend::Auto => stream(texture, Some(reason)),
            Err(reason) => Err(Error::unavailable("backend", reason)),
        }
    }
    #[cfg(not(feature = "gpu"))]
    match backend {
        Backend::Gpu => Err(Error::unavailable("backend", NO_GPU_PATH)),
        _ => stream(texture, None),
    }
}

/// Render a mesh preview on `backend`, and say who made it; checked first as the CPU renderer
/// checks, whichever renders. `Auto` and `Gpu` as for `bake_on`.
pub fn render_on(
    objects: &[Object],
    matcap: &MatcapImage,
    camera: &Camera,
    settings: &Settings,
    backend: Backend,
) -> Result<(Image, MadeBy)> {
    preview::render::check(objects, camera, settings)?;
    let on_cpu = |reason: Option<String>| -> Result<(Image, MadeBy)> {
        Ok((preview::render(objects, matcap, camera, settings)?, MadeBy::Cpu { reason }))
    };
    match backend {
        Backend::Cpu => on_cpu(None),
        #[cfg(feature = "gpu")]
        Backend::Auto | Backend::Gpu => match crate::gpu::render(objects, matcap, camera, settings, backend) {
            Ok(Some((image, adapter))) => Ok((image, MadeBy::Gpu(adapter))),
            Ok(None) => on_cpu(None),
            Err(reason) if backend == Backend::Auto => on_cpu(Some(reason)),
            Err(reason) => Err(Error::unavailable("backend", reason)),
        },
        #[cfg(not(feature = "gpu"))]
        Backend::Auto => on_cpu(None),
        #[cfg(not(feature = "gpu"))]
        Backend::Gpu => Err(Error::unavailable("backend", NO_GPU_PATH)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backend_names_parse_and_a_bad_one_names_the_field() {
        assert_eq!("auto".parse::<Backend>().unwrap(), Backend::Auto);
        assert_eq!("gpu".parse::<Backend>().unwrap(), Backend::Gpu);
        assert_eq!("cpu".parse::<Backend>().unwrap(), Backend::Cpu);
        let e = "GPU".parse::<Backend>().unwrap_err().to_string();
        assert!(e.starts_with("backend:") && e.contains("\"GPU\""), "{e}");
    }

    #[test]
    fn the_cpu_backend_is_the_cpu_bake() {
        let recipe = Recipe { size: 16, ..Recipe::default() };
        let (matcap, made_by) = bake_on(&recipe, None, Backend::Cpu).unwrap();
        assert_eq!(made_by, MadeBy::Cpu { reason: None });
        assert_eq!(made_by.to_string(), "cpu");
        assert_eq!(matcap, bake_with_texture(&recipe, None));
    }
}
