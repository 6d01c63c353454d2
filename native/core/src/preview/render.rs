//! The preview renderer: meshes drawn with a matcap as Blender's Workbench draws them
//! (docs/preview.md#what-it-draws), on the CPU, with no GL context. Stages, each its own module: vertices
//! to clip space, triangles clipped at the near plane and set up in screen space
//! (`set_up`), binned by bands of rows and rasterised into a depth and triangle buffer per
//! band (`raster`), shaded once per visible pixel and averaged down from the supersampled
//! grid (`shade`). Bands are worked in parallel, each triangle list in its
//! order, so the image does not depend on the thread count.

mod raster;
mod set_up;
mod shade;
#[cfg(test)]
mod tests;

use glam::{DMat4, Mat4};
use rayon::prelude::*;

use super::camera::Camera;
use super::matcap::MatcapImage;
use super::mesh::Mesh;
use crate::error::{Error, Result};
use crate::job::Job;
use raster::{rasterise, Bins, Hits};
use set_up::set_up;
pub(crate) use set_up::transforms;
pub(crate) use shade::resolve;
use shade::{shade, Scene};

/// Largest image side, before supersampling.
pub const MAX_SIDE: usize = 16384;
/// Most supersampling sub-samples per axis.
pub const MAX_SAMPLES: usize = 8;
/// Output rows per band: the unit of parallel work and of the buffers' memory.
const BAND_ROWS: usize = 8;

/// A mesh placed in the scene.
#[derive(Clone, Copy, Debug)]
pub struct Object<'a> {
    pub mesh: &'a Mesh,
    /// Object → world.
    pub matrix: Mat4,
    /// Linear RGB, what the diffuse pass is multiplied by.
    pub base_color: [f32; 3],
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    pub width: usize,
    pub height: usize,
    /// Linear RGB and straight alpha where no mesh is.
    pub background: [f32; 4],
    /// Mirror the lookup as Blender's Flip does (m.x → −m.x).
    pub flip: bool,
    /// Sub-samples per axis (supersampled anti-aliasing); 1 draws one sample per pixel
    /// centre, as Workbench with anti-aliasing off.
    pub samples: usize,
}

/// A rendered image: linear RGBA (straight alpha), rows from the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub rgba: Vec<f32>,
}

/// Render `objects` with `matcap` from `camera`.
pub fn render(objects: &[Object], matcap: &MatcapImage, camera: &Camera, settings: &Settings) -> Result<Image> {
    render_cancellable(objects, matcap, camera, settings, &Job::default())
}

/// `render` as `job`'s work: a unit of progress a band of rows, `Error::Cancelled` once it is
/// cancelled (within a few milliseconds of rasterising, or a band's shading, on each thread).
/// A scene whose triangles would cost more than the drawing bounds allow (`Cost::check`) is
/// refused before anything is drawn.
pub fn render_cancellable(
    objects: &[Object],
    matcap: &MatcapImage,
    camera: &Camera,
    settings: &Settings,
    job: &Job,
) -> Result<Image> {
    job.expect(band_count(settings));
    draw(objects, matcap, camera, settings, job)
}

/// The units of progress a render of `settings` has: its bands of `BAND_ROWS` rows.
pub(super) fn band_count(settings: &Settings) -> u64 {
    settings.height.div_ceil(BAND_ROWS) as u64
}

/// `render_cancellable` with its bands already announced to `job` (`band_count`): a contact
/// sheet announces every cell's at once, so that its progress only grows.
pub(super) fn draw(
    objects: &[Object],
    matcap: &MatcapImage,
    camera: &Camera,
    settings: &Settings,
    job: &Job,
) -> Result<Image> {
    check(objects, camera, settings)?;
    let s = settings.samples;
    let (width, height) = (settings.width * s, settings.height * s);
    let (vertices, triangles) = set_up(objects, camera, width, height)?;
    let band_rows = BAND_ROWS * s;
    let bins = Bins::new(&vertices, &triangles, width, height, band_rows)?;
    let (perspective, incident_depth_scale) = (camera.is_perspective(), camera.incident_depth_scale());
    let len = settings.width * settings.height * 4;
    // Allocated, not zeroed: every band writes each of its values once (a memset would
    // otherwise come first, on one thread).
    let mut rgba = Vec::with_capacity(len);
    debug_assert_eq!(bins.count() as u64, band_count(settings));
    let out = &mut rgba.spare_capacity_mut()[..len];
    let lists = (0..bins.count()).into_par_iter().map(|band| bins.list(band));
    // Each of rayon's jobs keeps its band buffers from one band to the next. (`zip_eq`: a band
    // list for every band of the image, which `set_len` below relies on.)
    out.par_chunks_mut(settings.width * BAND_ROWS * 4).zip_eq(lists).enumerate().for_each_init(
        || (Hits::default(), Vec::new()),
        |(hits, samples), (band, (out, list))| {
            if job.is_cancelled() {
                return;
            }
            let rows = band * band_rows..((band + 1) * band_rows).min(height);
            if !rasterise(&vertices, &triangles, list, width, rows, hits, job) {
                return;
            }
            let scene = Scene {
                vertices: &vertices,
                triangles: &triangles,
                objects,
                matcap,
                settings,
                perspective,
                incident_depth_scale,
            };
            if s == 1 {
                // One sample a pixel: shaded straight into the image.
                shade(hits, &scene, out);
            } else {
                // (Every value shaded: what the last band left needs no clearing.)
                samples.resize(hits.triangle.len() * 4, 0.0);
                shade(hits, &scene, samples);
                resolve(samples.as_chunks::<4>().0, width, s, out);
            }
            job.advance(1);
        },
    );
    // A cancelled render skipped bands: the image is dropped unset.
    job.check()?;
    // SAFETY: the bands tile the first `len` values, each had its list (`zip_eq`), and `shade`
    // or `resolve` wrote every value of its band (none was skipped: the job was not cancelled).
    unsafe { rgba.set_len(len) };
    Ok(Image { width: settings.width, height: settings.height, rgba })
}

/// The drawing bound alone (`Cost::check`'s samples), for the GPU's twin: its rasteriser does
/// the work the bound counts, though it keeps no band lists.
#[cfg(any(test, feature = "gpu"))]
pub(crate) fn check_drawing(objects: &[Object], camera: &Camera, settings: &Settings) -> Result<()> {
    let s = settings.samples;
    let (width, height) = (settings.width * s, settings.height * s);
    let (vertices, triangles) = set_up(objects, camera, width, height)?;
    raster::Cost::of(&vertices, &triangles, width, height, BAND_ROWS * s).check_samples(width, height)
}

/// Everything `render` checks before drawing (the GPU's twin checks the same).
pub(crate) fn check(objects: &[Object], camera: &Camera, settings: &Settings) -> Result<()> {
    check_settings(settings)?;
    for (i, o) in objects.iter().enumerate() {
        check_colour(&format!("meshes[{i}].base_color"), &o.base_color)?;
        if !o.matrix.is_finite() || o.matrix.determinant() == 0.0 {
            return Err(Error::invalid(format!("meshes[{i}].matrix"), "must be finite and invertible"));
        }
        transforms(o, camera, i)?;
    }
    Ok(())
}

fn check_settings(settings: &Settings) -> Result<()> {
    for (name, side) in [("size[0]", settings.width), ("size[1]", settings.height)] {
        if !(1..=MAX_SIDE).contains(&side) {
            return Err(Error::invalid(name, format!("must be 1 to {MAX_SIDE} pixels (got {side})")));
        }
    }
    if !(1..=MAX_SAMPLES).contains(&settings.samples) {
        return Err(Error::invalid("samples", format!("must be 1 to {MAX_SAMPLES} (got {})", settings.samples)));
    }
    let [r, g, b, a] = settings.background;
    check_colour("background", &[r, g, b])?;
    if !(0.0..=1.0).contains(&a) {
        return Err(Error::invalid("background", format!("alpha must be in [0, 1] (got {a})")));
    }
    Ok(())
}

/// A colour's check: finite and non-negative (linear light may exceed 1).
pub fn check_colour(field: &str, c: &[f32; 3]) -> Result<()> {
    if !c.iter().all(|v| v.is_finite() && *v >= 0.0) {
        return Err(Error::invalid(field, format!("must be finite and non-negative (got {c:?})")));
    }
    Ok(())
}

/// `Mat4` from the rows of a row-major 4×4 (as Blender's `Matrix` and numpy give them).
pub fn mat4_of_rows(rows: [[f64; 4]; 4]) -> Mat4 {
    DMat4::from_cols_array_2d(&rows).transpose().as_mat4()
}
