//! Set-up: every object's vertices to the supersampled screen, and its triangles, clipped
//! at the near plane and faced by their winding, ready to bin.

use glam::{Mat3, Mat4, Vec3};
use rayon::prelude::*;

use super::Object;
use crate::error::{Error, Result};
use crate::preview::camera::Camera;

/// A vertex as the rasteriser and the shading read it: in the supersampled screen (pixels
/// from the top-left corner, NDC depth, 1/w), its view-space position and unit normal, and
/// its signed distance inside the near plane (negative: the triangle must be clipped).
#[derive(Clone, Copy, Debug)]
pub(super) struct ScreenVertex {
    pub(super) x: f32,
    pub(super) y: f32,
    pub(super) z: f32,
    pub(super) inv_w: f32,
    pub(super) view: Vec3,
    pub(super) normal: Vec3,
    pub(super) inside: f32,
}

/// A triangle ready to rasterise: its vertices, its object, and whether it faces away (its
/// winding on screen).
#[derive(Clone, Copy, Debug)]
pub(super) struct Triangle {
    pub(super) vertices: [u32; 3],
    pub(super) object: u32,
    pub(super) back_facing: bool,
}

/// Every object's vertices through model-view and projection to the `width`×`height` screen,
/// and its triangles, those through the near plane clipped (new vertices appended).
pub(super) fn set_up(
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
