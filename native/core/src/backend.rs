//! Which processor bakes (docs/gpu.md): the caller's choice, what is available, and the bake
//! that honours the choice and says who made the result.

use std::fmt;
use std::path::Path;
use std::str::FromStr;

use crate::adapter::{Adapter, AdapterChoice};
use crate::bake::{bake_cancellable, chosen_texture, Matcap};
use crate::error::{Error, Result};
use crate::export;
use crate::files::{self, Format};
use crate::job::Job;
use crate::preview::{self, Camera, Image, MatcapImage, Object, Settings};
use crate::recipe::{Recipe, Samples, ValidRecipe};
use crate::texture::Texture;

#[cfg(feature = "gpu")]
use crate::gpu;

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
            _ => Err(Error::invalid(
                "backend",
                crate::validate::must_be("\"auto\", \"gpu\" or \"cpu\"", format!("{s:?}")),
            )),
        }
    }
}

/// Below this many sub-samples (of a bake, or samples of a preview) `Auto` takes the CPU,
/// which answers small jobs (the live preview's 256² at 2×2) before a GPU's upload and
/// read-back would (docs/gpu.md; scripts/gpu_check.sh measures where a GPU starts to gain).
pub const AUTO_MIN_SUB_SAMPLES: u64 = 1 << 20;

/// Sub-samples per axis the GPU gives an adaptive recipe: the adaptive bake's own cap, where
/// fixed sampling meets adaptive's accuracy bound at every size (a GPU has the throughput
/// for it, and no per-pixel decisions to diverge on).
const ADAPTIVE_ON_GPU: u32 = 16;

/// Sub-samples per axis the GPU bakes a pixel with (`AUTO_MIN_SUB_SAMPLES` counts these).
pub fn gpu_samples_per_axis(samples: Samples) -> u32 {
    match samples {
        Samples::Fixed(k) => k,
        Samples::Adaptive => ADAPTIVE_ON_GPU,
    }
}

impl Backend {
    /// The adapters this choice lets take a GPU job; None for the CPU.
    fn adapter_choice(self) -> Option<AdapterChoice> {
        match self {
            Backend::Auto => Some(AdapterChoice::Hardware),
            Backend::Gpu => Some(AdapterChoice::Any),
            Backend::Cpu => None,
        }
    }

    /// The adapters that may take a job of `sub_samples`; None where the CPU takes it: the CPU
    /// chosen, or `Auto` and a job too small to gain from a GPU.
    fn gpu_for(self, sub_samples: u64) -> Option<AdapterChoice> {
        self.adapter_choice().filter(|_| self != Backend::Auto || sub_samples >= AUTO_MIN_SUB_SAMPLES)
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

/// What a GPU job gave: its result and the adapter, None where `Auto` leaves the job to the
/// CPU, or why it failed.
type GpuOutcome<T> = std::result::Result<Option<(T, Adapter)>, String>;

/// A job on `backend`: `on_gpu`'s outcome for `Auto` and `Gpu`, `on_cpu` for the CPU. `Auto` falls back to
/// the CPU and says why where the GPU failed; `Gpu` reports that as an error instead. Both
/// check `job` as they go (the GPU between its submissions) and stop once it is cancelled.
fn on_backend<T>(
    backend: Backend,
    job: &Job,
    on_gpu: impl FnOnce() -> GpuOutcome<T>,
    on_cpu: impl FnOnce() -> Result<T>,
) -> Result<(T, MadeBy)> {
    job.check()?;
    let cpu = |reason: Option<String>| Ok((on_cpu()?, MadeBy::Cpu { reason }));
    if backend == Backend::Cpu {
        return cpu(None);
    }
    match on_gpu() {
        Ok(Some((done, adapter))) => job.check().map(|()| (done, MadeBy::Gpu(adapter))),
        Ok(None) => cpu(None),
        // (A GPU job stops with a message once cancelled: no failure to fall back from.)
        Err(_) if job.is_cancelled() => Err(Error::Cancelled),
        Err(reason) if backend == Backend::Auto => cpu(Some(reason)),
        Err(reason) => Err(Error::unavailable("backend", reason)),
    }
}

/// Every processor available to bake: the CPU, then each GPU adapter found (empty in a build
/// without the GPU path).
pub fn adapters() -> Vec<Adapter> {
    gpu::adapters()
}

/// Start creating the device `backend` would use on a thread of its own, so that the first
/// bake does not wait for it; returns at once.
pub fn warm_up(backend: Backend) {
    if let Some(choice) = backend.adapter_choice() {
        gpu::warm_up(choice)
    }
}

/// Bake a validated recipe on the GPU that `backend` (`Auto` or `Gpu`) picks, at the GPU's
/// sampling (`gpu_samples_per_axis`): the result and the adapter; None where `Auto` leaves the
/// job to the CPU (no hardware GPU, or a job too small to gain); an error message where the
/// GPU failed or cannot take the job, or `job` was cancelled.
fn bake_on_gpu(recipe: &Recipe, texture: Option<&Texture>, backend: Backend, job: &Job) -> GpuOutcome<Matcap> {
    let k = gpu_samples_per_axis(recipe.samples);
    let sub_samples = (recipe.size as u64).pow(2) * (k as u64).pow(2);
    backend.gpu_for(sub_samples).map_or(Ok(None), |choice| gpu::bake(recipe, texture, k, choice, job))
}

/// Bake a valid recipe with `texture`, else its own (`chosen_texture`), on `backend`, and
/// say who made it. `Auto` falls back to the CPU where the GPU fails or cannot take the job,
/// and says why; `Gpu` reports that as an error instead. As `job`'s work
/// (`bake_cancellable`).
pub fn bake_on(
    recipe: &ValidRecipe,
    texture: Option<&Texture>,
    backend: Backend,
    job: &Job,
) -> Result<(Matcap, MadeBy)> {
    let mut own = None;
    let texture = chosen_texture(recipe, texture, &mut own, job)?;
    on_backend(backend, job, || bake_on_gpu(recipe, texture, backend, job), || bake_cancellable(recipe, texture, job))
}

/// The largest export baked whole on the GPU: a larger one streams bands of rows from the CPU,
/// since three 8192² float images would hold 2.4 GB where the streamed export holds tens of MB.
pub const GPU_EXPORT_MAX_SIZE: u32 = 4096;

/// `export::bake_to_file` on `backend`, saying who made the file: where the GPU takes the job
/// (up to `GPU_EXPORT_MAX_SIZE`), baked whole there and written; else streamed from the CPU
/// (with the reason where the GPU was asked for or found). An existing file is refused before
/// anything is baked. `Gpu` fails as for `bake_on` when the GPU fails. As `job`'s work: a
/// cancelled export leaves no file.
pub fn bake_to_file_on(
    recipe: &ValidRecipe,
    texture: Option<&Texture>,
    path: &Path,
    format: Format,
    overwrite: bool,
    backend: Backend,
    job: &Job,
) -> Result<MadeBy> {
    let stream = |texture: Option<&Texture>| export::bake_to_file(recipe, texture, path, format, overwrite, job);
    if backend == Backend::Cpu {
        stream(texture)?;
        return Ok(MadeBy::Cpu { reason: None });
    }
    if recipe.size > GPU_EXPORT_MAX_SIZE {
        stream(texture)?;
        return Ok(MadeBy::Cpu { reason: Some(format!("exports over {GPU_EXPORT_MAX_SIZE}² stream from the CPU")) });
    }
    // The GPU bakes the whole file before it is written: an existing file is refused, and the
    // recipe's own texture loaded, first.
    files::check_target(path, overwrite)?;
    let mut own = None;
    let texture = chosen_texture(recipe, texture, &mut own, job)?;
    let whole_on_gpu =
        || bake_on_gpu(recipe, texture, backend, job).map(|done| done.map(|(matcap, adapter)| (Some(matcap), adapter)));
    let (baked, made_by) = on_backend(backend, job, whole_on_gpu, || stream(texture).map(|()| None))?;
    if let Some(matcap) = baked {
        files::save(matcap.passes(), path, format, overwrite)?;
    }
    Ok(made_by)
}

/// Render a mesh preview on `backend`, and say who made it; checked first as the CPU renderer
/// checks, whichever renders. `Auto` and `Gpu` as for `bake_on`; as `job`'s work.
pub fn render_on(
    objects: &[Object],
    matcap: &MatcapImage,
    camera: &Camera,
    settings: &Settings,
    backend: Backend,
    job: &Job,
) -> Result<(Image, MadeBy)> {
    preview::render::check(objects, camera, settings)?;
    let samples = (settings.width * settings.height * settings.samples * settings.samples) as u64;
    let on_gpu = || {
        backend.gpu_for(samples).map_or(Ok(None), |choice| gpu::render(objects, matcap, camera, settings, choice, job))
    };
    on_backend(backend, job, on_gpu, || preview::render_cancellable(objects, matcap, camera, settings, job))
}

/// Without the GPU path (the macOS wheels): no adapters, nothing to open, `Auto` on the CPU
/// and `Gpu` refused.
#[cfg(not(feature = "gpu"))]
mod gpu {
    use super::*;

    pub(super) fn adapters() -> Vec<Adapter> {
        Vec::new()
    }

    pub(super) fn warm_up(_: AdapterChoice) {}

    pub(super) fn bake(_: &Recipe, _: Option<&Texture>, _: u32, choice: AdapterChoice, _: &Job) -> GpuOutcome<Matcap> {
        none(choice)
    }

    pub(super) fn render(
        _: &[Object],
        _: &MatcapImage,
        _: &Camera,
        _: &Settings,
        choice: AdapterChoice,
        _: &Job,
    ) -> GpuOutcome<Image> {
        none(choice)
    }

    fn none<T>(choice: AdapterChoice) -> GpuOutcome<T> {
        match choice {
            AdapterChoice::Any => Err("this build has no GPU path (the macOS wheels bake on the CPU)".to_owned()),
            AdapterChoice::Hardware => Ok(None),
        }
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
        let recipe = ValidRecipe::new(Recipe { size: 16, ..Recipe::default() }).unwrap();
        let (matcap, made_by) = bake_on(&recipe, None, Backend::Cpu, &Job::default()).unwrap();
        assert_eq!(made_by, MadeBy::Cpu { reason: None });
        assert_eq!(made_by.to_string(), "cpu");
        assert_eq!(matcap, crate::bake_with_texture(&recipe, None));
    }

    /// A recipe is validated where it enters, when it is read (or by `bake`), and never again
    /// on its way down: the bakes and exports take it as a `ValidRecipe`.
    #[test]
    fn a_recipe_is_validated_once_per_call() {
        use crate::recipe::validations;
        let dir = tempfile::tempdir().unwrap();
        let before = validations();
        let recipe = Recipe::from_json(r#"{"size": 8, "samples": 1}"#).unwrap();
        assert_eq!(validations() - before, 1, "reading the recipe validates it");
        let job = Job::default();
        bake_on(&recipe, None, Backend::Cpu, &job).unwrap();
        for (name, backend) in [("cpu.png", Backend::Cpu), ("auto.png", Backend::Auto)] {
            bake_to_file_on(&recipe, None, &dir.path().join(name), Format::Png8, false, backend, &job).unwrap();
        }
        export::bake_to_file(&recipe, None, &dir.path().join("streamed.exr"), Format::Exr, false, &job).unwrap();
        assert_eq!(validations() - before, 1, "baking and exporting it do not validate it again");
        let before = validations();
        crate::bake(&Recipe { size: 8, ..Recipe::default() }).unwrap();
        assert_eq!(validations() - before, 1, "bake validates the recipe it is given, once");
    }
}
