//! Shade: each visible sample the matcap at its interpolated normal, as Workbench looks it
//! up, and supersampled samples averaged down to pixels.

use std::mem::MaybeUninit;

use glam::Vec3;
use multiversion::multiversion;

use super::raster::{Hits, NO_TRIANGLE};
use super::set_up::{ScreenVertex, Triangle};
use super::{Object, Settings};
use crate::geometry::BLENDER_MATCAP_SCALE;
use crate::lanes::LANES;
use crate::preview::matcap::MatcapImage;

/// What the shading reads besides a band's hits.
pub(super) struct Scene<'a> {
    pub(super) vertices: &'a [ScreenVertex],
    pub(super) triangles: &'a [Triangle],
    pub(super) objects: &'a [Object<'a>],
    pub(super) matcap: &'a MatcapImage,
    pub(super) settings: &'a Settings,
    pub(super) perspective: bool,
    /// `Camera::incident_depth_scale`.
    pub(super) incident_depth_scale: f32,
}

/// Each sample of a band shaded into `out` (linear RGBA, straight alpha), a chunk of `LANES`
/// samples at a time (the last one padded with background) so that the per-sample arithmetic
/// runs as vector code.
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma", "aarch64+neon"))]
pub(super) fn shade<O: Slot>(hits: &Hits, scene: &Scene, out: &mut [O]) {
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
pub(super) fn through_normal_buffer(n: Vec3, back_facing: bool) -> Vec3 {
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
fn matcap_uv(i: Vec3, n: Vec3, flip: bool) -> (f32, f32) {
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
