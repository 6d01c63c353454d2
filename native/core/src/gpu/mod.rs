//! The GPU path (wgpu): the bake's and the mesh preview's kernels (shaders/bake.wgsl,
//! shaders/preview.wgsl) on one shared device. Every kernel has a CPU twin that tests hold
//! it to (docs/gpu.md).

mod bake;
mod buffers;
mod device;
mod preview;

pub(crate) use device::{adapters, warm_up};

use crate::backend::{gpu_samples_per_axis, Adapter, Backend, AUTO_MIN_SUB_SAMPLES};
use crate::bake::Matcap;
use crate::job::Job;
use crate::preview::{Camera, Image, MatcapImage, Object, Settings};
use crate::recipe::Recipe;
use crate::texture::Texture;

/// Bake a validated recipe on the GPU that `backend` (`Auto` or `Gpu`) picks, as `job`'s work:
/// the result and the adapter; None where `Auto` leaves the job to the CPU (no hardware GPU,
/// or a job too small to gain); an error message where the GPU failed or cannot take the job,
/// or `job` was cancelled.
pub(crate) fn bake(
    recipe: &Recipe,
    texture: Option<&Texture>,
    backend: Backend,
    job: &Job,
) -> Result<Option<(Matcap, Adapter)>, String> {
    let k = gpu_samples_per_axis(recipe.samples);
    let sub_samples = (recipe.size as u64).pow(2) * (k as u64).pow(2);
    on_device(backend, sub_samples, |gpu| bake::bake(gpu, recipe, texture, k, job).map(Some))
}

/// Render a checked preview (`preview::render::check`) on the GPU that `backend` picks, as
/// `bake` does. A scene over the drawing bound is left to the CPU renderer, which refuses it
/// in the user's words before drawing anything.
pub(crate) fn render(
    objects: &[Object],
    matcap: &MatcapImage,
    camera: &Camera,
    settings: &Settings,
    backend: Backend,
    job: &Job,
) -> Result<Option<(Image, Adapter)>, String> {
    let samples = (settings.width * settings.height * settings.samples * settings.samples) as u64;
    on_device(backend, samples, |gpu| {
        if crate::preview::render::check_drawing(objects, camera, settings).is_err() {
            return Ok(None);
        }
        preview::render(gpu, objects, matcap, camera, settings, job).map(Some)
    })
}

/// `work` (of `samples` sub-samples) on `backend`'s device with the adapter that ran it; None
/// where `Auto` leaves it to the CPU (too small to gain, or no hardware GPU) or `work` does.
fn on_device<T>(
    backend: Backend,
    samples: u64,
    work: impl FnOnce(&device::Gpu) -> Result<Option<T>, String>,
) -> Result<Option<(T, Adapter)>, String> {
    if backend == Backend::Auto && samples < AUTO_MIN_SUB_SAMPLES {
        return Ok(None);
    }
    // (A panic inside wgpu or a driver must not cross into Python or take Blender down.)
    let run = || -> Result<Option<(T, Adapter)>, String> {
        let Some(gpu) = device::device(backend)? else { return Ok(None) };
        let done = work(&gpu).map_err(|e| format!("{}: {e}", gpu.adapter.name))?;
        Ok(done.map(|done| (done, gpu.adapter.clone())))
    };
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(run))
        .unwrap_or_else(|_| Err("the GPU failed unexpectedly".to_owned()))
}

#[cfg(test)]
mod tests;
