//! The preview renderer: meshes drawn with a matcap as Blender's Workbench draws them
//! (docs/preview.md#what-it-draws), on the CPU, with no GL context. Stages, each its own function: vertices
//! to clip space (`transform`), triangles clipped at the near plane and set up in screen space
//! (`set_up`), binned by bands of rows, rasterised into a depth and triangle buffer per band
//! (`rasterise`), shaded once per visible pixel (`shade`) and averaged down from the
//! supersampled grid (`resolve`). Bands are worked in parallel, each triangle list in its
//! order, so the image does not depend on the thread count.

use std::mem::MaybeUninit;

use glam::{DMat4, Mat3, Mat4, Vec3};
use multiversion::multiversion;
use rayon::prelude::*;

use super::camera::Camera;
use super::matcap::MatcapImage;
use super::mesh::Mesh;
use crate::error::{Error, Result};
use crate::geometry::BLENDER_MATCAP_SCALE;
use crate::job::Job;
use crate::lanes::LANES;
use crate::limits::{MAX_BINNED_TRIANGLES, MAX_DRAWN_SAMPLES};
use crate::real::{greater, lesser};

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

/// A vertex as the rasteriser and the shading read it: in the supersampled screen (pixels
/// from the top-left corner, NDC depth, 1/w), its view-space position and unit normal, and
/// its signed distance inside the near plane (negative: the triangle must be clipped).
#[derive(Clone, Copy, Debug)]
struct ScreenVertex {
    x: f32,
    y: f32,
    z: f32,
    inv_w: f32,
    view: Vec3,
    normal: Vec3,
    inside: f32,
}

/// A triangle ready to rasterise: its vertices, its object, and whether it faces away (its
/// winding on screen).
#[derive(Clone, Copy, Debug)]
struct Triangle {
    vertices: [u32; 3],
    object: u32,
    back_facing: bool,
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
    Cost::of(&vertices, &triangles, width, height, BAND_ROWS * s).check_samples(width, height)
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

/// Every object's vertices through model-view and projection to the `width`×`height` screen,
/// and its triangles, those through the near plane clipped (new vertices appended).
fn set_up(
    objects: &[Object],
    camera: &Camera,
    width: usize,
    height: usize,
) -> Result<(Vec<ScreenVertex>, Vec<Triangle>)> {
    let screen = Screen { projection: camera.projection, width: width as f32, height: height as f32 };
    let mut vertices: Vec<ScreenVertex> = Vec::new();
    let mut triangles = Vec::new();
    for (o, object) in objects.iter().enumerate() {
        let first = vertices.len() as u32;
        transform(object, camera, o, &screen, &mut vertices)?;
        let corners = |t: &[u32; 3]| t.map(|i| first + i);
        // Whole triangles in parallel; those reaching behind the near plane (rare) after.
        let inside = |t: &[u32; 3]| t.iter().all(|&i| vertices[i as usize].inside >= 0.0);
        triangles.par_extend(
            object
                .mesh
                .indices
                .par_iter()
                .map(corners)
                .filter(inside)
                .filter_map(|t| Triangle::new(t, o as u32, &vertices)),
        );
        // (Looked for only where some vertex is behind the near plane.)
        if vertices[first as usize..].par_iter().any(|v| v.inside < 0.0) {
            let outside: Vec<[u32; 3]> = object.mesh.indices.iter().map(corners).filter(|t| !inside(t)).collect();
            for t in outside {
                for clipped in clip_near(&mut vertices, t, &screen) {
                    triangles.extend(Triangle::new(clipped, o as u32, &vertices));
                }
            }
        }
    }
    Ok((vertices, triangles))
}

impl Triangle {
    /// Facing from the winding on screen (counter-clockwise with y up faces the viewer, as GL
    /// has it); None for a triangle of no area, which draws nothing.
    fn new(vertices: [u32; 3], object: u32, all: &[ScreenVertex]) -> Option<Triangle> {
        let [a, b, c] = vertices.map(|i| all[i as usize]);
        let area = (b.x as f64 - a.x as f64) * (c.y as f64 - a.y as f64)
            - (b.y as f64 - a.y as f64) * (c.x as f64 - a.x as f64);
        (area != 0.0 && area.is_finite()).then_some(Triangle { vertices, object, back_facing: area > 0.0 })
    }
}

/// The projection and the screen it maps to.
struct Screen {
    projection: Mat4,
    width: f32,
    height: f32,
}

/// The smallest clip w kept: the near plane of any camera lies beyond it.
const MIN_W: f32 = 1e-6;

impl Screen {
    /// A view-space vertex on screen.
    #[inline(always)]
    fn vertex(&self, view: Vec3, normal: Vec3) -> ScreenVertex {
        let clip = self.projection * view.extend(1.0);
        let inv_w = 1.0 / clip.w;
        ScreenVertex {
            x: (clip.x * inv_w + 1.0) * 0.5 * self.width,
            y: (1.0 - clip.y * inv_w) * 0.5 * self.height,
            z: clip.z * inv_w,
            inv_w,
            view,
            normal,
            // Inside both z ≥ −w (GL's near plane) and w ≥ MIN_W.
            inside: (clip.z + clip.w).min(clip.w - MIN_W),
        }
    }
}

/// One object's vertices onto the screen, appended to `out`.
fn transform(
    object: &Object,
    camera: &Camera,
    index: usize,
    screen: &Screen,
    out: &mut Vec<ScreenVertex>,
) -> Result<()> {
    let (model_view, normal_matrix) = transforms(object, camera, index)?;
    let mesh = object.mesh;
    // Blender hands the GPU each corner normal packed to 10 bits a component (GPU_COMP_I10,
    // the fraction truncated); drawn the same, a detailed matcap matches Workbench on a
    // visibly larger share of pixels (on a subdivided Suzanne with metal_carpaint.exr, 98.9
    // → 99.4 % within 2/255 in perspective).
    // (`as i32` truncates as `trunc` does, |c·511| ≤ 511, without libm's call.)
    let packed = |n: &[f32; 3]| Vec3::from(n.map(|c| (c * 511.0) as i32 as f32 / 511.0));
    out.par_extend(mesh.positions.par_iter().zip(mesh.normals.par_iter()).map(|(p, n)| {
        let view = model_view.transform_point3(Vec3::from(*p));
        screen.vertex(view, (normal_matrix * packed(n)).normalize_or_zero())
    }));
    Ok(())
}

/// Object `index`'s model-view matrix and the normal matrix: the inverse transpose of its
/// upper 3×3, so that non-uniform scale keeps normals normal.
pub(crate) fn transforms(object: &Object, camera: &Camera, index: usize) -> Result<(Mat4, Mat3)> {
    let model_view = camera.view * object.matrix;
    let linear = Mat3::from_mat4(model_view);
    if linear.determinant() == 0.0 || !linear.determinant().is_finite() {
        return Err(Error::invalid(format!("meshes[{index}].matrix"), "with the view, maps the mesh flat"));
    }
    Ok((model_view, linear.inverse().transpose()))
}

/// Triangle `corners`, some corner outside the near plane (z ≥ −w) or w ≥ `MIN_W`, clipped as
/// GL clips it: dropped, or cut into one or two triangles whose new vertices interpolate view
/// position and normal linearly (as clip position is linear in view position), appended to
/// `vertices`.
fn clip_near(vertices: &mut Vec<ScreenVertex>, corners: [u32; 3], screen: &Screen) -> Vec<[u32; 3]> {
    let d = corners.map(|i| vertices[i as usize].inside);
    if d.iter().all(|d| *d < 0.0) || d.iter().any(|d| d.is_nan()) {
        return Vec::new();
    }
    // Sutherland–Hodgman against the one plane: at most four corners.
    let mut polygon: Vec<u32> = Vec::with_capacity(4);
    for k in 0..3 {
        let (i, j) = (corners[k], corners[(k + 1) % 3]);
        let (di, dj) = (d[k], d[(k + 1) % 3]);
        if di >= 0.0 {
            polygon.push(i);
        }
        if (di >= 0.0) != (dj >= 0.0) {
            let t = di / (di - dj);
            let (a, b) = (vertices[i as usize], vertices[j as usize]);
            let mut v = screen.vertex(a.view.lerp(b.view, t), a.normal.lerp(b.normal, t).normalize_or_zero());
            // On the plane by construction (rounding may leave it a hair outside).
            v.inside = v.inside.max(0.0);
            vertices.push(v);
            polygon.push(vertices.len() as u32 - 1);
        }
    }
    (1..polygon.len() - 1).map(|k| [polygon[0], polygon[k], polygon[k + 1]]).collect()
}

/// The samples of a `width`×`height` screen that triangle `t`'s box reaches: its first and
/// last column, then row; None where it reaches none (it draws nothing).
#[inline(always)]
fn screen_box(vertices: &[ScreenVertex], t: &Triangle, width: usize, height: usize) -> Option<[usize; 4]> {
    let [a, b, c] = t.vertices.map(|i| &vertices[i as usize]);
    let span = |p: f32, q: f32, r: f32, count| {
        let (p, q, r) = (p as f64, q as f64, r as f64);
        samples_within(lesser(lesser(p, q), r), greater(greater(p, q), r), count)
    };
    let (x_lo, x_hi) = span(a.x, b.x, c.x, width)?;
    let (y_lo, y_hi) = span(a.y, b.y, c.y, height)?;
    Some([x_lo, x_hi, y_lo, y_hi])
}

/// Runs of triangles worked in parallel by `Cost::of` and `Bins::new`, each in its order: the
/// same lists however many runs there are.
fn run_length(triangles: usize) -> usize {
    triangles.div_ceil(4 * rayon::current_num_threads()).max(1)
}

/// What drawing a scene's triangles costs, counted before anything is drawn.
struct Cost {
    /// The samples their boxes cover on the screen (each box clipped to it), summed: what
    /// the rasteriser steps through.
    samples: u64,
    /// The entries of the bands' lists: each triangle once for each band its box meets.
    entries: u64,
    /// Per run of triangles (`run_length`), how many of them each band lists.
    per_run: Vec<Vec<usize>>,
}

impl Cost {
    /// The cost of `triangles` on a `width`×`height`-sample screen, in bands of `band_rows`
    /// rows.
    fn of(vertices: &[ScreenVertex], triangles: &[Triangle], width: usize, height: usize, band_rows: usize) -> Cost {
        let count = height.div_ceil(band_rows);
        let counted: Vec<(Vec<usize>, u64)> = triangles
            .par_chunks(run_length(triangles.len()))
            .map(|run| {
                // Each box adds one at its first band and takes it off after its last: a
                // triangle's cost does not grow with the bands it meets.
                let mut changes = vec![0isize; count + 1];
                let mut samples = 0u64;
                for [x_lo, x_hi, y_lo, y_hi] in run.iter().filter_map(|t| screen_box(vertices, t, width, height)) {
                    samples = samples.saturating_add((x_hi - x_lo + 1) as u64 * (y_hi - y_lo + 1) as u64);
                    changes[y_lo / band_rows] += 1;
                    changes[y_hi / band_rows + 1] -= 1;
                }
                let mut listed = 0;
                let per_band = changes[..count]
                    .iter()
                    .map(|change| {
                        listed += change;
                        listed as usize
                    })
                    .collect();
                (per_band, samples)
            })
            .collect();
        let samples = counted.iter().fold(0u64, |sum, (_, samples)| sum.saturating_add(*samples));
        let entries = counted.iter().flat_map(|(per_band, _)| per_band).map(|&n| n as u64).sum();
        Cost { samples, entries, per_run: counted.into_iter().map(|(per_band, _)| per_band).collect() }
    }

    /// The rasteriser's bound: `MAX_DRAWN_SAMPLES` (a `width`×`height`-sample screen).
    fn check_samples(&self, width: usize, height: usize) -> Result<()> {
        if self.samples <= MAX_DRAWN_SAMPLES {
            return Ok(());
        }
        Err(Error::invalid(
            "meshes",
            format!(
                "cover {:.1} billion samples in all (each triangle's box on the {width}×{height}-sample screen, \
                 summed); at most {:.1} billion can be drawn: use fewer or smaller triangles, a smaller size or \
                 fewer samples",
                self.samples as f64 / 1e9,
                MAX_DRAWN_SAMPLES as f64 / 1e9
            ),
        ))
    }

    /// Both bounds: the samples, and the band lists' memory (`MAX_BINNED_TRIANGLES`, bands of
    /// `band_rows` sample rows).
    fn check(&self, width: usize, height: usize, band_rows: usize) -> Result<()> {
        self.check_samples(width, height)?;
        if self.entries <= MAX_BINNED_TRIANGLES {
            return Ok(());
        }
        Err(Error::invalid(
            "meshes",
            format!(
                "reach {:.1} million bands of rows in all (each triangle's box counted once for each band of \
                 {band_rows} sample rows it meets); at most {:.1} million can be drawn: use fewer or shorter \
                 triangles, a smaller size or fewer samples",
                self.entries as f64 / 1e6,
                MAX_BINNED_TRIANGLES as f64 / 1e6
            ),
        ))
    }
}

/// Per band of rows, the triangles whose box meets it, in order: one list after another.
struct Bins {
    triangles: Vec<u32>,
    /// Where each band's list starts in `triangles`, and where the last ends.
    starts: Vec<usize>,
}

impl Bins {
    /// The lists for bands of `band_rows` rows of a `width`×`height`-sample screen, once the
    /// scene's `Cost` is within both bounds (else its error, with nothing allocated).
    fn new(
        vertices: &[ScreenVertex],
        triangles: &[Triangle],
        width: usize,
        height: usize,
        band_rows: usize,
    ) -> Result<Bins> {
        let cost = Cost::of(vertices, triangles, width, height, band_rows);
        cost.check(width, height, band_rows)?;
        let count = height.div_ceil(band_rows);
        let mut listed = vec![0u32; cost.entries as usize];
        let mut starts = Vec::with_capacity(count + 1);
        // Each run's share of each band's list: a band's list holds the runs' triangles one
        // run after another, each run's in its order.
        let mut shares: Vec<Vec<std::slice::IterMut<u32>>> =
            cost.per_run.iter().map(|_| Vec::with_capacity(count)).collect();
        let mut rest = listed.as_mut_slice();
        for band in 0..count {
            starts.push(cost.entries as usize - rest.len());
            for (share, per_band) in shares.iter_mut().zip(&cost.per_run) {
                let (head, tail) = std::mem::take(&mut rest).split_at_mut(per_band[band]);
                share.push(head.iter_mut());
                rest = tail;
            }
        }
        starts.push(cost.entries as usize);
        let run = run_length(triangles.len());
        triangles.par_chunks(run).zip_eq(shares.into_par_iter()).enumerate().for_each(|(r, (triangles, mut share))| {
            for (i, t) in triangles.iter().enumerate() {
                if let Some([_, _, y_lo, y_hi]) = screen_box(vertices, t, width, height) {
                    for band in &mut share[y_lo / band_rows..=y_hi / band_rows] {
                        // (Counted by `Cost::of` from the same boxes.)
                        if let Some(slot) = band.next() {
                            *slot = (r * run + i) as u32;
                        }
                    }
                }
            }
        });
        Ok(Bins { triangles: listed, starts })
    }

    fn count(&self) -> usize {
        self.starts.len() - 1
    }

    fn list(&self, band: usize) -> &[u32] {
        &self.triangles[self.starts[band]..self.starts[band + 1]]
    }
}

/// What the nearest triangle at each sample of a band is: its index and the perspective-
/// correct barycentric weights of its second and third vertices (set only where a triangle
/// is); and the depth the rasteriser tests against.
#[derive(Default)]
struct Hits {
    triangle: Vec<u32>,
    weights: Vec<[f32; 2]>,
    depth: Vec<f32>,
}

impl Hits {
    /// `n` samples, none of them drawn yet. The weights are left as the last band left them:
    /// they are read only where a triangle is.
    fn clear(&mut self, n: usize) {
        self.triangle.clear();
        self.triangle.resize(n, NO_TRIANGLE);
        self.depth.clear();
        self.depth.resize(n, f32::INFINITY);
        self.weights.resize(n, [0.0; 2]);
    }
}

const NO_TRIANGLE: u32 = u32::MAX;

/// Samples a band's rasteriser steps through (each triangle's set-up counted as
/// `SET_UP_SAMPLES`) between looks at the job's cancel switch: a few milliseconds, however
/// many triangles overlap there.
const SAMPLES_PER_CHECK: usize = 1 << 22;
const SET_UP_SAMPLES: usize = 64;

/// Rasterise the band's triangles (`list`) into `hits` for rows `rows` of a `width`-sample
/// screen: samples at pixel centres, GL's depth range (−1 ≤ z ≤ 1) and test (nearer wins, the
/// first drawn on a tie), and a top-left rule so that a shared edge's samples are drawn once.
/// False where `job` was cancelled on the way (`hits` left part drawn).
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma", "aarch64+neon"))]
fn rasterise(
    vertices: &[ScreenVertex],
    triangles: &[Triangle],
    list: &[u32],
    width: usize,
    rows: std::ops::Range<usize>,
    hits: &mut Hits,
    job: &Job,
) -> bool {
    hits.clear(width * rows.len());
    let depth = &mut hits.depth;
    let mut since_check = 0;
    for &t in list {
        since_check += SET_UP_SAMPLES;
        if since_check >= SAMPLES_PER_CHECK {
            since_check = 0;
            if job.is_cancelled() {
                return false;
            }
        }
        let triangle = &triangles[t as usize];
        let [a, b, c] = triangle.vertices.map(|i| &vertices[i as usize]);
        // Wound so that the edge functions are positive inside.
        let (b, c) = if triangle.back_facing { (b, c) } else { (c, b) };
        let [(ax, ay), (bx, by), (cx, cy)] = [a, b, c].map(|v| (v.x as f64, v.y as f64));
        let area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
        let edges = [(b, c), (c, a), (a, b)].map(|(p, q)| Edge::new(p, q));
        let Some((x_lo, x_hi)) = samples_within(lesser(lesser(ax, bx), cx), greater(greater(ax, bx), cx), width) else {
            continue;
        };
        let Some((y_lo, y_hi)) = samples_within(lesser(lesser(ay, by), cy), greater(greater(ay, by), cy), rows.end)
        else {
            continue;
        };
        let y_lo = y_lo.max(rows.start);
        if y_lo > y_hi {
            continue;
        }
        since_check += (x_hi - x_lo + 1) * (y_hi - y_lo + 1);
        let inv_area = 1.0 / area;
        // The edge functions at the box's first sample, stepped along rows and columns (each
        // is linear in the sample's position).
        let mut row_start = edges.map(|edge| edge.at(x_lo as f64 + 0.5, y_lo as f64 + 0.5));
        let (step_x, step_y) = (edges.map(|edge| -edge.d.1), edges.map(|edge| edge.d.0));
        for y in y_lo..=y_hi {
            let mut e = row_start;
            row_start = std::array::from_fn(|k| row_start[k] + step_y[k]);
            for x in x_lo..=x_hi {
                let here = e;
                e = std::array::from_fn(|k| e[k] + step_x[k]);
                let e = here;
                // Inside all three edges or on one; only a sample on an edge (rare) is given to
                // the tie rule.
                let nearest = lesser(lesser(e[0], e[1]), e[2]);
                if nearest < 0.0
                    || (nearest == 0.0 && !(edges[0].covers(e[0]) & edges[1].covers(e[1]) & edges[2].covers(e[2])))
                {
                    continue;
                }
                let l = e.map(|e| (e * inv_area) as f32);
                let z = l[0] * a.z + l[1] * b.z + l[2] * c.z;
                let at = (y - rows.start) * width + x;
                if !(-1.0..=1.0).contains(&z) || z >= depth[at] {
                    continue;
                }
                depth[at] = z;
                // Perspective-correct weights: screen weights over w, normalised.
                let p = [l[0] * a.inv_w, l[1] * b.inv_w, l[2] * c.inv_w];
                let sum = p[0] + p[1] + p[2];
                let (wb, wc) = (p[1] / sum, p[2] / sum);
                // Stored against the triangle's own vertex order.
                hits.weights[at] = if triangle.back_facing { [wb, wc] } else { [wc, wb] };
                hits.triangle[at] = t;
            }
        }
    }
    true
}

/// The samples `k` of `0..count` (centres at k + ½) that the finite span [`lo`, `hi`]
/// reaches, first and last; None if it reaches none.
#[inline(always)]
fn samples_within(lo: f64, hi: f64, count: usize) -> Option<(usize, usize)> {
    let n = count as f64;
    // The first is ⌈lo − ½⌉, the last ⌊hi − ½⌋, each clamped first (into [0, count] and
    // [−1, count − 1]), where `floor_to_i32` holds.
    let first = -floor_to_i32(-lesser(greater(lo - 0.5, 0.0), n));
    let last = floor_to_i32(greater(lesser(hi - 0.5, n - 1.0), -1.0));
    (first <= last).then_some((first as usize, last as usize))
}

/// ⌊x⌋ for |x| < 2³⁰ (a side is at most MAX_SIDE · MAX_SAMPLES samples): 1.5·2⁵² added leaves
/// the nearest integer in the mantissa's low bits, adjusted. (`as i32` adds saturation
/// checks and `f64::floor` is a call on the baseline target, on every triangle.)
#[inline(always)]
fn floor_to_i32(x: f64) -> i32 {
    const MAGIC: f64 = 6_755_399_441_055_744.0;
    let t = x + MAGIC;
    t.to_bits() as i32 - ((t - MAGIC) > x) as i32
}

/// An edge function: positive on the triangle's side, with GL's top-left tie rule.
#[derive(Clone, Copy)]
struct Edge {
    from: (f64, f64),
    d: (f64, f64),
    /// Samples exactly on the edge are drawn only for a top or left edge.
    inclusive: bool,
}

impl Edge {
    fn new(p: &ScreenVertex, q: &ScreenVertex) -> Edge {
        let d = (q.x as f64 - p.x as f64, q.y as f64 - p.y as f64);
        // With y down and the inside on the positive side: a top edge runs along +x, a left
        // edge upwards (−y).
        let inclusive = (d.1 == 0.0 && d.0 > 0.0) || d.1 < 0.0;
        Edge { from: (p.x as f64, p.y as f64), d, inclusive }
    }

    #[inline(always)]
    fn at(&self, x: f64, y: f64) -> f64 {
        self.d.0 * (y - self.from.1) - self.d.1 * (x - self.from.0)
    }

    #[inline(always)]
    fn covers(&self, e: f64) -> bool {
        (e > 0.0) | ((e == 0.0) & self.inclusive)
    }
}

/// What the shading reads besides a band's hits.
struct Scene<'a> {
    vertices: &'a [ScreenVertex],
    triangles: &'a [Triangle],
    objects: &'a [Object<'a>],
    matcap: &'a MatcapImage,
    settings: &'a Settings,
    perspective: bool,
    /// `Camera::incident_depth_scale`.
    incident_depth_scale: f32,
}

/// Each sample of a band shaded into `out` (linear RGBA, straight alpha), a chunk of `LANES`
/// samples at a time (the last one padded with background) so that the per-sample arithmetic
/// runs as vector code.
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma", "aarch64+neon"))]
fn shade<O: Slot>(hits: &Hits, scene: &Scene, out: &mut [O]) {
    let background = scene.settings.background;
    for (chunk, out) in out.chunks_mut(4 * LANES).enumerate() {
        let at = chunk * LANES;
        let count = out.len() / 4;
        let mut triangle = [NO_TRIANGLE; LANES];
        let mut weights = [[0.0f32; 2]; LANES];
        triangle[..count].copy_from_slice(&hits.triangle[at..at + count]);
        weights[..count].copy_from_slice(&hits.weights[at..at + count]);
        if triangle.iter().all(|&t| t == NO_TRIANGLE) {
            // (Most of a preview is background.)
            for pixel in out.chunks_exact_mut(4) {
                put(pixel, &background);
            }
            continue;
        }
        let shaded = scene.chunk(&triangle, &weights);
        put(out, shaded[..count].as_flattened());
    }
}

/// A value of what shading and `resolve` write into: `f32`, or `MaybeUninit<f32>` in an
/// image allocated but not yet written.
pub(crate) trait Slot: Copy {
    fn of(value: f32) -> Self;
}

impl Slot for f32 {
    #[inline(always)]
    fn of(value: f32) -> f32 {
        value
    }
}

impl Slot for MaybeUninit<f32> {
    #[inline(always)]
    fn of(value: f32) -> MaybeUninit<f32> {
        MaybeUninit::new(value)
    }
}

/// `values` written into `out`, of the same length (checked: the image's `set_len` relies on
/// every value being written).
#[inline(always)]
fn put<O: Slot>(out: &mut [O], values: &[f32]) {
    assert_eq!(out.len(), values.len());
    for (slot, value) in out.iter_mut().zip(values) {
        *slot = O::of(*value);
    }
}

impl Scene<'_> {
    /// A chunk of samples: each the matcap at triangle `t`'s interpolated normal (weights: of
    /// its second and third vertices), or the background where no triangle is.
    #[inline(always)]
    fn chunk(&self, triangle: &[u32; LANES], weights: &[[f32; 2]; LANES]) -> [[f32; 4]; LANES] {
        // Interpolated per sample (reading each triangle's vertices): the normal, the direction
        // to the eye, and the triangle's facing and base colour. Where no triangle is they stay
        // zero (which the arithmetic below keeps finite) and the background is written.
        let (mut normal, mut to_eye) = ([[0.0f32; LANES]; 3], [[0.0f32; LANES]; 3]);
        let (mut back_facing, mut base) = ([false; LANES], [[0.0f32; 3]; LANES]);
        for i in 0..LANES {
            if triangle[i] == NO_TRIANGLE {
                continue;
            }
            let t = &self.triangles[triangle[i] as usize];
            let [a, b, c] = t.vertices.map(|k| &self.vertices[k as usize]);
            let [wb, wc] = weights[i];
            let wa = 1.0 - wb - wc;
            let n = a.normal * wa + b.normal * wb + c.normal * wc;
            let e = -(a.view * wa + b.view * wb + c.view * wc);
            (normal[0][i], normal[1][i], normal[2][i]) = (n.x, n.y, n.z);
            (to_eye[0][i], to_eye[1][i], to_eye[2][i]) = (e.x, e.y, e.z);
            back_facing[i] = t.back_facing;
            base[i] = self.objects[t.object as usize].base_color;
        }
        // The lookups' coordinates, as vector code.
        let (mut u, mut v) = ([0.0f32; LANES], [0.0f32; LANES]);
        for i in 0..LANES {
            let n = Vec3::new(normal[0][i], normal[1][i], normal[2][i]).normalize_or_zero();
            let n = through_normal_buffer(n, back_facing[i]);
            let incident = if self.perspective {
                Vec3::new(to_eye[0][i], to_eye[1][i], to_eye[2][i] * self.incident_depth_scale).normalize_or_zero()
            } else {
                Vec3::Z
            };
            (u[i], v[i]) = matcap_uv(incident, n, self.settings.flip);
        }
        let diffuse = self.matcap.diffuse.sample_lanes(&u, &v);
        // (Not `map_or`: its closure would be compiled outside this function's target features.)
        let specular = match &self.matcap.specular {
            Some(pass) => pass.sample_lanes(&u, &v),
            None => [[0.0; LANES]; 3],
        };
        std::array::from_fn(|i| {
            if triangle[i] == NO_TRIANGLE {
                return self.settings.background;
            }
            std::array::from_fn(|k| if k == 3 { 1.0 } else { diffuse[k][i] * base[i][k] + specular[k][i] })
        })
    }
}

/// The normal `n` as Workbench's composite reads it back from its normal buffer. A back face
/// keeps its normal, pointing away: Workbench turns it to the viewer to encode it and back
/// again when it decodes it. The encoding is a sphere map (`workbench_normal_encode`) in an
/// RG16F target, which Mesa's llvmpipe (headless Blender's GL) fills by truncating each value
/// to a half float: the lookups land up to half a texel of a 512² matcap towards −u and −v,
/// none where n faces the viewer (measured against Workbench: docs/preview.md).
#[inline(always)]
pub(crate) fn through_normal_buffer(n: Vec3, back_facing: bool) -> Vec3 {
    let n = if back_facing { -n } else { n };
    // (p is 0 only for a normal facing straight away, which no front face has.)
    let p = (n.z * 8.0 + 8.0).sqrt().max(1e-6);
    let stored = |c: f32| half_toward_zero((c / p + 0.5).clamp(0.0, 1.0)) * 4.0 - 2.0;
    let (x, y) = (stored(n.x), stored(n.y));
    let f = x * x + y * y;
    let g = (1.0 - f / 4.0).max(0.0).sqrt();
    let decoded = Vec3::new(x * g, y * g, 1.0 - f / 2.0);
    if back_facing {
        -decoded
    } else {
        decoded
    }
}

/// `v` in [0, 1] as a half float truncated toward zero keeps it: 10 mantissa bits, subnormal
/// (steps of 2⁻²⁴) below 2⁻¹⁴.
#[inline(always)]
fn half_toward_zero(v: f32) -> f32 {
    const SMALLEST_NORMAL: f32 = 1.0 / 16384.0;
    const SUBNORMAL_STEPS: f32 = 16_777_216.0;
    if v < SMALLEST_NORMAL {
        (v * SUBNORMAL_STEPS).floor() / SUBNORMAL_STEPS
    } else {
        f32::from_bits(v.to_bits() & !0x1fff)
    }
}

/// Workbench's `matcap_uv_compute` (docs/preview.md#what-it-draws): the normal in a basis turned towards the
/// incident vector `i`, scaled to the disk, v up.
#[inline(always)]
pub(crate) fn matcap_uv(i: Vec3, n: Vec3, flip: bool) -> (f32, f32) {
    // (I.z > −1 for every sample in front of the camera; the guard keeps a grazing one finite.)
    let a = 1.0 / (1.0 + i.z).max(1e-6);
    let b = -i.x * i.y * a;
    let b1 = Vec3::new(1.0 - i.x * i.x * a, b, -i.x);
    let b2 = Vec3::new(b, 1.0 - i.y * i.y * a, -i.y);
    let (mut mx, my) = (b1.dot(n), b2.dot(n));
    if flip {
        mx = -mx;
    }
    let scale = BLENDER_MATCAP_SCALE as f32;
    (scale * mx + 0.5, scale * my + 0.5)
}

/// Average each `s`×`s` block of a band's samples (premultiplied, so that a pixel half over a
/// transparent background is half as opaque) into its output rows `out`.
pub(crate) fn resolve<O: Slot>(samples: &[[f32; 4]], width: usize, s: usize, out: &mut [O]) {
    let out_width = width / s;
    let weight = 1.0 / (s * s) as f32;
    for (p, pixel) in out.chunks_exact_mut(4).enumerate() {
        let (x, y) = (p % out_width, p / out_width);
        let mut sum = [0.0f32; 4];
        for sy in 0..s {
            for sx in 0..s {
                let [r, g, b, alpha] = samples[(y * s + sy) * width + x * s + sx];
                sum = [sum[0] + r * alpha, sum[1] + g * alpha, sum[2] + b * alpha, sum[3] + alpha];
            }
        }
        if sum[3] == 0.0 {
            // Only a fully transparent background: its colour, for straight alpha.
            put(pixel, &samples[y * s * width + x * s]);
            continue;
        }
        let unpremultiply = 1.0 / sum[3];
        put(pixel, &[sum[0] * unpremultiply, sum[1] * unpremultiply, sum[2] * unpremultiply, sum[3] * weight]);
    }
}

/// `Mat4` from the rows of a row-major 4×4 (as Blender's `Matrix` and numpy give them).
pub fn mat4_of_rows(rows: [[f64; 4]; 4]) -> Mat4 {
    DMat4::from_cols_array_2d(&rows).transpose().as_mat4()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::preview::matcap::Pass;
    use crate::preview::Workbench;
    use glam::Vec2;

    /// A matcap whose diffuse is its own texture coordinate (R = u, G = v at texel centres), so
    /// a render shows which uv each pixel looked up; no specular pass.
    fn uv_matcap(size: usize) -> MatcapImage {
        let texels = (0..size * size)
            .map(|i| {
                let (x, y) = (i % size, i / size);
                [(x as f32 + 0.5) / size as f32, 1.0 - (y as f32 + 0.5) / size as f32, 0.0]
            })
            .collect();
        MatcapImage { diffuse: Pass { width: size, height: size, texels }, specular: None }
    }

    /// A square in the plane z = `z`, facing +z, ±`half` wide.
    fn square(half: f32, z: f32) -> Mesh {
        let p = vec![[-half, -half, z], [half, -half, z], [half, half, z], [-half, half, z]];
        Mesh::new("square", p, None, vec![[0, 1, 2], [0, 2, 3]]).unwrap()
    }

    fn orthographic(half: f32) -> Camera {
        // Looking down −z from z = 10 at the origin, ±half visible.
        let view = Mat4::from_translation(Vec3::new(0.0, 0.0, -10.0));
        let projection = glam::camera::rh::proj::opengl::orthographic(-half, half, -half, half, 0.1, 100.0);
        Camera::new(view, projection).unwrap()
    }

    fn settings(size: usize) -> Settings {
        Settings { width: size, height: size, background: [0.1, 0.2, 0.3, 1.0], flip: false, samples: 1 }
    }

    fn object(mesh: &Mesh) -> Object<'_> {
        Object { mesh, matrix: Mat4::IDENTITY, base_color: [1.0; 3] }
    }

    fn pixel(image: &Image, x: usize, y: usize) -> [f32; 4] {
        let at = (y * image.width + x) * 4;
        image.rgba[at..at + 4].try_into().unwrap()
    }

    #[test]
    fn an_orthographic_sphere_looks_up_its_normal() {
        // The sphere fills the image's inscribed disk; each pixel's uv is 0.496·N.xy + 0.5
        // for the sphere's normal at that pixel (a fine mesh: within its facets' error).
        let mesh = Mesh::uv_sphere(96, 192);
        let size = 64;
        let image = render(&[object(&mesh)], &uv_matcap(512), &orthographic(1.0), &settings(size)).unwrap();
        let mut covered = 0;
        for y in 0..size {
            for x in 0..size {
                let m =
                    Vec2::new((x as f32 + 0.5) / size as f32 * 2.0 - 1.0, 1.0 - (y as f32 + 0.5) / size as f32 * 2.0);
                let p = pixel(&image, x, y);
                if m.length() > 0.98 {
                    continue;
                }
                covered += 1;
                assert_eq!(p[3], 1.0);
                let expected = m * BLENDER_MATCAP_SCALE as f32 + Vec2::splat(0.5);
                assert!((Vec2::new(p[0], p[1]) - expected).length() < 2e-3, "({x}, {y}): {p:?} vs {expected}");
            }
        }
        assert!(covered > 3000);
        assert_eq!(pixel(&image, 0, 0), [0.1, 0.2, 0.3, 1.0], "the corner is background");
    }

    #[test]
    fn perspective_looks_up_through_the_incident_vector() {
        // A square facing the camera: N = +z everywhere, so m = (−I.x, −I.y) (docs/preview.md#what-it-draws).
        let mesh = square(1.0, 0.0);
        let view = Mat4::from_translation(Vec3::new(0.0, 0.0, -2.0));
        let projection = glam::camera::rh::proj::opengl::perspective(1.2, 1.0, 0.1, 10.0);
        let size = 32;
        let inverse = (projection * view).inverse();
        // Blender 4.2 takes the ray's depth as −(P₂₂ + P₂₃) = (f + n + 2fn)/(f − n) where 1 is right.
        let (n, f) = (0.1, 10.0);
        for (workbench, depth) in [(Workbench::Blender5, 1.0), (Workbench::Blender4_2, (f + n + 2.0 * f * n) / (f - n))]
        {
            let camera = Camera::new(view, projection).unwrap().for_workbench(workbench);
            let image = render(&[object(&mesh)], &uv_matcap(1024), &camera, &settings(size)).unwrap();
            for (x, y) in [(16, 16), (6, 8), (25, 20), (10, 24)] {
                // The pixel centre's ray to the plane z = 0, and I from there back to the eye.
                let ndc = Vec2::new((x as f32 + 0.5) / 16.0 - 1.0, 1.0 - (y as f32 + 0.5) / 16.0);
                let near = inverse.project_point3(ndc.extend(-1.0));
                let far = inverse.project_point3(ndc.extend(1.0));
                let hit = near + (far - near) * (-near.z / (far.z - near.z));
                let to_eye = Vec3::new(0.0, 0.0, 2.0) - hit;
                let i = (to_eye * Vec3::new(1.0, 1.0, depth)).normalize();
                let expected = Vec2::new(-i.x, -i.y) * BLENDER_MATCAP_SCALE as f32 + Vec2::splat(0.5);
                let p = pixel(&image, x, y);
                assert!(
                    (Vec2::new(p[0], p[1]) - expected).length() < 1e-3,
                    "{workbench:?} ({x}, {y}): {p:?} vs {expected}"
                );
            }
        }
    }

    #[test]
    fn the_normal_buffer_moves_lookups_by_under_half_a_texel_and_keeps_a_facing_normal() {
        assert_eq!(through_normal_buffer(Vec3::Z, false), Vec3::Z, "faces the viewer: stored exactly");
        // Truncating the sphere map's half floats moves a normal by under a half-float step of
        // the map (4·2⁻¹¹: half a texel of a 512² matcap at most), on the whole lowering both
        // components of a front face's (its lookup moves towards −u and −v), a back face's the
        // other way.
        let step = 4.0 / 2048.0;
        let (mut front, mut back, mut count) = (Vec3::ZERO, Vec3::ZERO, 0.0);
        for i in 0..=40 {
            for j in 0..=40 {
                let (x, y) = (i as f32 / 20.0 - 1.0, j as f32 / 20.0 - 1.0);
                if x * x + y * y >= 0.999 {
                    continue;
                }
                let n = Vec3::new(x, y, (1.0 - x * x - y * y).sqrt());
                for (normal, back_facing, sum) in [(n, false, &mut front), (-n, true, &mut back)] {
                    let stored = through_normal_buffer(normal, back_facing);
                    let moved = stored - normal;
                    assert!(moved.x.abs().max(moved.y.abs()) < step, "{normal} (back: {back_facing}) moved {moved}");
                    assert!((stored.length() - 1.0).abs() < 1e-5, "the sphere map decodes unit normals: {stored}");
                    *sum += moved;
                }
                count += 1.0;
            }
        }
        let (front, back) = (front / count, back / count);
        assert!(front.x < -step / 8.0 && front.y < -step / 8.0, "{front}");
        assert!(back.x > step / 8.0 && back.y > step / 8.0, "{back}");
        // A zero normal (a degenerate corner) and one facing straight away stay finite.
        for (normal, back) in [(Vec3::ZERO, false), (Vec3::NEG_Z, false), (Vec3::Z, true)] {
            assert!(through_normal_buffer(normal, back).is_finite(), "{normal}");
        }
    }

    #[test]
    fn the_nearer_surface_wins_whatever_the_order() {
        let (near, far) = (square(1.0, 1.0), square(1.0, -1.0));
        let red = Object { base_color: [1.0, 0.0, 0.0], ..object(&near) };
        let green = Object { base_color: [0.0, 1.0, 0.0], ..object(&far) };
        let white = MatcapImage { diffuse: Pass { width: 1, height: 1, texels: vec![[1.0; 3]] }, specular: None };
        for objects in [[red, green], [green, red]] {
            let image = render(&objects, &white, &orthographic(2.0), &settings(8)).unwrap();
            assert_eq!(pixel(&image, 4, 4), [1.0, 0.0, 0.0, 1.0]);
        }
    }

    #[test]
    fn a_back_face_is_shaded_with_its_own_normal() {
        // A square tilted to face up and towards us, N = (0, sin 30°, cos 30°): m = (0, ½). Turned
        // half a turn about y it tilts down and away, its winding now clockwise on screen:
        // N = (0, −½, −cos 30°), m = (0, −½), as Workbench shows it.
        let mesh = square(1.0, 0.0);
        let front = Object { matrix: Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_6), ..object(&mesh) };
        let back = Object {
            matrix: Mat4::from_rotation_y(std::f32::consts::PI) * Mat4::from_rotation_x(std::f32::consts::FRAC_PI_6),
            ..object(&mesh)
        };
        let half = 0.5 * BLENDER_MATCAP_SCALE as f32;
        for (o, v) in [(front, 0.5 + half), (back, 0.5 - half)] {
            let p = pixel(&render(&[o], &uv_matcap(1024), &orthographic(2.0), &settings(8)).unwrap(), 4, 4);
            assert!((p[0] - 0.5).abs() < 1e-3 && (p[1] - v).abs() < 1e-3, "{p:?}");
        }
    }

    #[test]
    fn specular_is_added_untinted_and_diffuse_takes_the_base_colour_and_flip_mirrors() {
        let mesh = Mesh::uv_sphere(32, 64);
        let mut matcap = uv_matcap(64);
        matcap.specular = Some(Pass { width: 1, height: 1, texels: vec![[0.0, 0.0, 0.25]] });
        let tinted = Object { base_color: [0.5, 2.0, 1.0], ..object(&mesh) };
        let plain = render(&[object(&mesh)], &matcap, &orthographic(1.0), &settings(32)).unwrap();
        let lit = render(&[tinted], &matcap, &orthographic(1.0), &settings(32)).unwrap();
        let flipped =
            render(&[object(&mesh)], &matcap, &orthographic(1.0), &Settings { flip: true, ..settings(32) }).unwrap();
        let (a, b) = (pixel(&plain, 8, 12), pixel(&lit, 8, 12));
        assert_eq!([b[0], b[1], b[2]], [a[0] * 0.5, a[1] * 2.0, 0.25]);
        // Flip mirrors the lookup: the left pixel's u is the right one's 1 − u.
        let (left, right) = (pixel(&flipped, 8, 12), pixel(&plain, 23, 12));
        assert!((left[0] - right[0]).abs() < 2e-3 && (left[1] - right[1]).abs() < 2e-3, "{left:?} {right:?}");
    }

    #[test]
    fn supersampling_averages_coverage_and_a_transparent_background_keeps_its_colour() {
        // The square's edge on the middle of pixel column 4 of 8: half covered.
        let mesh = Mesh::new(
            "half",
            vec![[0.0, -2.0, 0.0], [2.0, -2.0, 0.0], [2.0, 2.0, 0.0], [0.0, 2.0, 0.0]],
            None,
            vec![[0, 1, 2], [0, 2, 3]],
        )
        .unwrap();
        let s = Settings { background: [0.2, 0.2, 0.2, 0.0], samples: 4, ..settings(8) };
        let white = MatcapImage { diffuse: Pass { width: 1, height: 1, texels: vec![[1.0; 3]] }, specular: None };
        let camera = orthographic(2.0);
        let image = render(&[object(&mesh)], &white, &camera, &s).unwrap();
        assert_eq!(pixel(&image, 1, 4), [0.2, 0.2, 0.2, 0.0], "background");
        assert_eq!(pixel(&image, 6, 4), [1.0, 1.0, 1.0, 1.0], "inside");
        let shifted = Object { matrix: Mat4::from_translation(Vec3::new(-0.25, 0.0, 0.0)), ..object(&mesh) };
        let image = render(&[shifted], &white, &camera, &s).unwrap();
        // Pixel 3 spans x in [−0.5, 0]; the edge at −0.25 covers half of it.
        assert_eq!(pixel(&image, 3, 4), [1.0, 1.0, 1.0, 0.5]);
    }

    #[test]
    fn shared_edges_draw_each_sample_once_and_the_image_is_the_same_on_any_thread_count() {
        // A fine sphere: every sample inside its silhouette lies in some triangle, so none is
        // left as background (opaque, and blue 0 where the background has 0.3).
        let mesh = Mesh::uv_sphere(40, 80);
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let render_it = || render(&[object(&mesh)], &uv_matcap(128), &orthographic(1.1), &settings(97)).unwrap();
        let single = one.install(render_it);
        assert_eq!(single, render_it());
        // No holes inside the silhouette.
        let inside = (0..97 * 97).filter(|p| {
            let (x, y) = (p % 97, p / 97);
            let m = Vec2::new((x as f32 + 0.5) / 97.0 * 2.2 - 1.1, 1.1 - (y as f32 + 0.5) / 97.0 * 2.2);
            m.length() < 0.95
        });
        assert!(inside.clone().count() > 5000);
        assert!(inside.clone().all(|p| single.rgba[p * 4 + 3] == 1.0 && single.rgba[p * 4 + 2] == 0.0));
    }

    #[test]
    fn a_triangle_through_the_near_plane_is_clipped_not_lost() {
        // A long strip from behind the camera to far in front, seen in perspective.
        let mesh = Mesh::new(
            "strip",
            vec![[-0.5, -0.5, 5.0], [0.5, -0.5, 5.0], [0.5, -0.5, -20.0], [-0.5, -0.5, -20.0]],
            None,
            vec![[0, 1, 2], [0, 2, 3]],
        )
        .unwrap();
        let projection = glam::camera::rh::proj::opengl::perspective(1.2, 1.0, 0.1, 100.0);
        let camera = Camera::new(Mat4::IDENTITY, projection).unwrap();
        let image = render(&[object(&mesh)], &uv_matcap(64), &camera, &settings(32)).unwrap();
        assert!(image.rgba.iter().all(|v| v.is_finite()));
        // The floor strip covers the image's bottom middle.
        assert_eq!(pixel(&image, 16, 30)[3], 1.0);
        assert_eq!(pixel(&image, 16, 2), [0.1, 0.2, 0.3, 1.0]);
    }

    /// `count` copies of one triangle reaching past every side of the `orthographic(1.0)`
    /// screen: each covers the whole screen, at the same depth.
    fn coincident_full_screen_triangles(count: usize) -> Mesh {
        let p = vec![[-3.0, -3.0, 0.0], [6.0, -3.0, 0.0], [-3.0, 6.0, 0.0]];
        Mesh::new("overdraw", p, None, vec![[0, 1, 2]; count]).unwrap()
    }

    #[test]
    fn triangles_covering_more_than_the_drawing_bound_are_refused_before_any_drawing() {
        // 40,000 full-screen faces at 512²: 10.5 billion samples, 10 to 20 s of rasterising
        // here, where counting them takes a millisecond.
        let mesh = coincident_full_screen_triangles(40_000);
        let job = Job::default();
        let e = render_cancellable(&[object(&mesh)], &uv_matcap(4), &orthographic(1.0), &settings(512), &job)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "meshes: cover 10.5 billion samples in all (each triangle's box on the 512×512-sample screen, \
             summed); at most 8.6 billion can be drawn: use fewer or smaller triangles, a smaller size or fewer \
             samples"
        );
        assert_eq!(job.progress(), 0.0, "refused before any band was set out");
        // The supersampled screen counts its samples: 4,000 faces are within the bound at 1
        // sample and over it at 8×8 (4,000 · 4096² samples).
        let fewer = coincident_full_screen_triangles(4_000);
        let supersampled = Settings { samples: 8, ..settings(512) };
        let e = render(&[object(&fewer)], &uv_matcap(4), &orthographic(1.0), &supersampled).unwrap_err();
        assert!(e.to_string().starts_with("meshes: cover 67.1 billion samples in all"), "{e}");
        assert!(check_drawing(&[object(&fewer)], &orthographic(1.0), &supersampled).is_err(), "the GPU's check too");
        assert!(check_drawing(&[object(&fewer)], &orthographic(1.0), &settings(512)).is_ok());
    }

    #[test]
    fn tall_triangles_reaching_more_band_lists_than_the_bound_are_refused_before_any_drawing() {
        // 140,000 slivers, each under a sample wide and the image's full height, on a 1×16384
        // image: each is on all 2,048 bands' lists (1.1 GB of lists) while covering only
        // 16,384 samples (2.3 billion in all, within the drawing bound).
        let p = vec![[-0.1, -3.0, 0.0], [0.1, -3.0, 0.0], [0.0, 3.0, 0.0]];
        let mesh = Mesh::new("slivers", p, None, vec![[0, 1, 2]; 140_000]).unwrap();
        let tall = Settings { width: 1, height: 16384, ..settings(1) };
        let job = Job::default();
        let e = render_cancellable(&[object(&mesh)], &uv_matcap(4), &orthographic(1.0), &tall, &job)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "meshes: reach 286.7 million bands of rows in all (each triangle's box counted once for each band \
             of 8 sample rows it meets); at most 268.4 million can be drawn: use fewer or shorter triangles, a \
             smaller size or fewer samples"
        );
        assert_eq!(job.progress(), 0.0);
        // The lists are for the CPU's bands alone: the GPU's check counts the samples.
        assert!(check_drawing(&[object(&mesh)], &orthographic(1.0), &tall).is_ok());
    }

    #[test]
    fn a_cancel_is_honoured_within_a_band_of_many_overlapping_triangles() {
        // One band of 4096×8 samples under 262,000 full-screen faces: 8.6 billion samples,
        // just within the drawing bound, on one thread (a band is one thread's): seconds of
        // rasterising, which a cancel cuts short within milliseconds.
        let mesh = coincident_full_screen_triangles(262_000);
        let one_band = Settings { width: 4096, height: 8, ..settings(1) };
        let job = Job::default();
        let cancelled_at = std::thread::scope(|scope| {
            let rendering = scope
                .spawn(|| render_cancellable(&[object(&mesh)], &uv_matcap(4), &orthographic(1.0), &one_band, &job));
            std::thread::sleep(std::time::Duration::from_millis(200));
            job.cancel();
            let cancelled_at = std::time::Instant::now();
            assert!(matches!(rendering.join().unwrap(), Err(Error::Cancelled)));
            cancelled_at
        });
        // A generous safety net: the whole band takes seconds longer (14 s here).
        let waited = cancelled_at.elapsed();
        assert!(waited < std::time::Duration::from_secs(2), "the cancel took {waited:?}");
    }

    #[test]
    fn band_lists_hold_each_triangle_in_order_wherever_its_box_meets_a_band() {
        // Triangles of many heights, some off screen, binned in several runs: each band's list
        // is the triangles whose box meets its rows, in the scene's order.
        let mesh = Mesh::uv_sphere(30, 60);
        let camera = orthographic(0.8);
        let (width, height, band_rows) = (90, 77, 8);
        let (vertices, triangles) = set_up(&[object(&mesh)], &camera, width, height).unwrap();
        let bins = Bins::new(&vertices, &triangles, width, height, band_rows).unwrap();
        assert_eq!(bins.count(), 10);
        for band in 0..bins.count() {
            let rows = band * band_rows..((band + 1) * band_rows).min(height);
            let expected: Vec<u32> = (0..triangles.len() as u32)
                .filter(|&t| {
                    screen_box(&vertices, &triangles[t as usize], width, height)
                        .is_some_and(|[_, _, y_lo, y_hi]| y_lo < rows.end && y_hi >= rows.start)
                })
                .collect();
            assert!(!expected.is_empty());
            assert_eq!(bins.list(band), expected, "band {band}");
        }
    }

    /// The largest previews docs/reliability.md's "Scale" measures (a UV sphere framed as
    /// `Camera::frame` frames it, 94 % of the picture) are well within both bounds: at most a
    /// third of each.
    #[test]
    fn the_largest_documented_previews_are_within_the_bounds() {
        let cost = |mesh: &Mesh, side: usize, samples: usize| {
            let camera = Camera::frame(mesh, side, side, Vec3::NEG_Y).unwrap();
            let grid = side * samples;
            let (vertices, triangles) = set_up(&[object(mesh)], &camera, grid, grid).unwrap();
            let cost = Cost::of(&vertices, &triangles, grid, grid, BAND_ROWS * samples);
            cost.check(grid, grid, BAND_ROWS * samples).unwrap();
            (cost.samples, cost.entries)
        };
        let (fine, sphere) = (Mesh::uv_sphere(1024, 2048), Mesh::uv_sphere(181, 362));
        for (name, mesh, side, samples) in [
            ("4,194,304 triangles at 1024²", &fine, 1024, 1),
            ("131,072 triangles at 16384²", &sphere, 16384, 1),
            ("131,072 triangles at 4096², 8×8 samples", &sphere, 4096, 8),
        ] {
            let (samples, entries) = cost(mesh, side, samples);
            eprintln!("{name}: {samples} samples, {entries} band entries");
            assert!(samples * 3 < MAX_DRAWN_SAMPLES && entries * 3 < MAX_BINNED_TRIANGLES, "{name}");
        }
    }

    #[test]
    fn an_empty_scene_is_background_and_bad_settings_are_refused_by_name() {
        let empty = Mesh::default();
        let image = render(&[object(&empty)], &uv_matcap(4), &orthographic(1.0), &settings(5)).unwrap();
        assert!(image.rgba.chunks(4).all(|p| p == [0.1, 0.2, 0.3, 1.0]));
        let image = render(&[], &uv_matcap(4), &orthographic(1.0), &settings(5)).unwrap();
        assert_eq!(image.rgba.len(), 5 * 5 * 4);
        let err = |s: Settings| render(&[], &uv_matcap(4), &orthographic(1.0), &s).unwrap_err().to_string();
        assert!(err(Settings { width: 0, ..settings(4) }).starts_with("size[0]: must be 1 to 16384"));
        assert!(err(Settings { height: 16385, ..settings(4) }).starts_with("size[1]"));
        assert!(err(Settings { samples: 0, ..settings(4) }).starts_with("samples"));
        assert!(err(Settings { background: [f32::NAN, 0.0, 0.0, 1.0], ..settings(4) }).starts_with("background"));
        assert!(err(Settings { background: [0.0, 0.0, 0.0, 2.0], ..settings(4) }).starts_with("background"));
        let mesh = square(1.0, 0.0);
        let flat = Object { matrix: Mat4::from_scale(Vec3::new(1.0, 0.0, 1.0)), ..object(&mesh) };
        let e = render(&[object(&mesh), flat], &uv_matcap(4), &orthographic(1.0), &settings(4)).unwrap_err();
        assert!(e.to_string().starts_with("meshes[1].matrix"), "{e}");
    }
}
