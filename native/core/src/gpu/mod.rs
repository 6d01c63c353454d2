//! The GPU path (wgpu): the bake's and the mesh preview's kernels (shaders/bake.wgsl,
//! shaders/preview.wgsl) on one shared device. Every kernel has a CPU twin that tests hold
//! it to (docs/gpu.md).

mod bake;
mod buffers;
mod device;
mod preview;
mod shared;

pub(crate) use device::adapters;
pub(crate) use shared::warm_up;

use crate::adapter::{Adapter, AdapterChoice};
use crate::bake::Matcap;
use crate::job::Job;
use crate::preview::{Camera, Image, MatcapImage, Object, Settings};
use crate::recipe::Recipe;
use crate::texture::Texture;

/// Bake a validated recipe on an adapter `choice` allows, `samples_per_axis`² sub-samples a
/// pixel, as `job`'s work: the result and the adapter; None where `choice` finds no hardware
/// GPU; an error message where the GPU failed or cannot take the job, or `job` was cancelled.
pub(crate) fn bake(
    recipe: &Recipe,
    texture: Option<&Texture>,
    samples_per_axis: u32,
    choice: AdapterChoice,
    job: &Job,
) -> Result<Option<(Matcap, Adapter)>, String> {
    on_device(choice, |gpu| bake::bake(gpu, &gpu.bake, recipe, texture, samples_per_axis, job).map(Some))
}

/// Render a checked preview (`preview::render::check`) on an adapter `choice` allows, as
/// `bake` does. A scene over the drawing bound is left to the CPU renderer, which refuses it
/// in the user's words before drawing anything.
pub(crate) fn render(
    objects: &[Object],
    matcap: &MatcapImage,
    camera: &Camera,
    settings: &Settings,
    choice: AdapterChoice,
    job: &Job,
) -> Result<Option<(Image, Adapter)>, String> {
    on_device(choice, |gpu| {
        if crate::preview::render::check_drawing(objects, camera, settings).is_err() {
            return Ok(None);
        }
        preview::render(gpu, &gpu.preview, objects, matcap, camera, settings, job).map(Some)
    })
}

/// `work` on the device of `choice` with the adapter that ran it; None where `choice` finds
/// no hardware GPU or `work` leaves the job to the CPU.
fn on_device<T>(
    choice: AdapterChoice,
    work: impl FnOnce(&shared::Gpu) -> Result<Option<T>, String>,
) -> Result<Option<(T, Adapter)>, String> {
    // (A panic inside wgpu or a driver must not cross into Python or take Blender down.)
    let run = || -> Result<Option<(T, Adapter)>, String> {
        let Some(gpu) = shared::device(choice)? else { return Ok(None) };
        let done = work(&gpu).map_err(|e| format!("{}: {e}", gpu.adapter.name))?;
        Ok(done.map(|done| (done, gpu.adapter.clone())))
    };
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(run))
        .unwrap_or_else(|_| Err("the GPU failed unexpectedly".to_owned()))
}

#[cfg(test)]
mod tests;
