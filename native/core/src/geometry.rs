//! The geometry conventions (docs/conventions.md#spaces, docs/conventions.md#matcap-pixel-and-normal, docs/conventions.md#texture-on-the-sphere), each held here and nowhere else.

use crate::real::{Real, V3};

/// Blender Workbench's matcap scale: `uv = 0.496·m + 0.5` (docs/conventions.md#matcap-pixel-and-normal).
pub const BLENDER_MATCAP_SCALE: f64 = 0.496;

/// The view-space unit normal that matcap image position (`x`, `y`) shows, for a `size`×`size`
/// image. `x`, `y` are in pixels from the file's top-left corner (a pixel centre is `c + 0.5`).
/// `flip` mirrors the lookup as Blender's flip does (m.x → −m.x). Past the disk the rim normal
/// is returned, so the image is filled there (docs/conventions.md#matcap-pixel-and-normal).
#[inline(always)]
pub fn matcap_normal<T: Real>(x: T, y: T, size: T, flip: bool) -> V3<T> {
    let half = T::of(0.5);
    let inv_scale = T::of(1.0 / BLENDER_MATCAP_SCALE);
    let mut mx = (x / size - half) * inv_scale;
    let my = (half - y / size) * inv_scale;
    if flip {
        mx = -mx;
    }
    let r2 = mx * mx + my * my;
    if r2 <= T::ONE {
        V3::new(mx, my, (T::ONE - r2).sqrt())
    } else {
        let r = r2.sqrt();
        V3::new(mx / r, my / r, T::ZERO)
    }
}

/// Whether the centre of pixel (`c`, `r`) of a `size`² matcap lies inside the disk that
/// Blender samples (|m| ≤ 1): the pixels over which accuracy is measured (docs/conventions.md#accuracy).
pub fn pixel_centre_in_disk(c: usize, r: usize, size: usize) -> bool {
    let s = size as f64;
    let mx = ((c as f64 + 0.5) / s - 0.5) / BLENDER_MATCAP_SCALE;
    let my = (0.5 - (r as f64 + 0.5) / s) / BLENDER_MATCAP_SCALE;
    mx * mx + my * my <= 1.0
}

/// A 3×3 rotation, rows first.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rotation<T> {
    pub rows: [V3<T>; 3],
}

impl<T: Real> Rotation<T> {
    /// R = Rz·Ry·Rx from Euler angles in degrees (Blender's 'XYZ' order), taking sphere space to
    /// view space (docs/conventions.md#spaces).
    pub fn from_euler_xyz_degrees(deg: [f64; 3]) -> Self {
        let [ax, ay, az] = deg.map(f64::to_radians);
        let (sx, cx) = ax.sin_cos();
        let (sy, cy) = ay.sin_cos();
        let (sz, cz) = az.sin_cos();
        let m = [
            [cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx],
            [sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx],
            [-sy, cy * sx, cy * cx],
        ];
        Rotation { rows: m.map(V3::of) }
    }

    /// R·v: sphere space to view space.
    #[inline(always)]
    pub fn apply(&self, v: V3<T>) -> V3<T> {
        V3::new(self.rows[0].dot(v), self.rows[1].dot(v), self.rows[2].dot(v))
    }

    /// Rᵀ·v: view space to sphere space, where the texture is looked up.
    #[inline(always)]
    pub fn apply_transpose(&self, v: V3<T>) -> V3<T> {
        let [a, b, c] = self.rows;
        a.scale(v.x) + b.scale(v.y) + c.scale(v.z)
    }
}

/// The equirectangular texture coordinate of a sphere-space unit normal (docs/conventions.md#texture-on-the-sphere):
/// u = 0.5 + atan2(n.x, n.z)/2π (u = 0.5 faces the viewer at rotation 0), v = acos(n.y)/π
/// (v = 0 is the north pole, the texture's top row).
#[inline(always)]
pub fn equirect_uv<T: Real>(n: V3<T>) -> (T, T) {
    let two_pi = T::PI + T::PI;
    let u = T::of(0.5) + n.x.atan2(n.z) / two_pi;
    let v = n.y.max(-T::ONE).min(T::ONE).acos() / T::PI;
    (u, v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: V3<f64>, b: V3<f64>, eps: f64) -> bool {
        (a - b).length() < eps
    }

    #[test]
    fn centre_pixel_faces_the_viewer_and_top_row_points_up() {
        let n = matcap_normal(256.0, 256.0, 512.0, false);
        assert!(close(n, V3::new(0.0, 0.0, 1.0), 1e-12));
        // The rim's top point is at y = 0.5·W − 0.496·W = 0.004·W from the top.
        let top = matcap_normal(256.0, 512.0 * 0.004, 512.0, false);
        assert!(close(top, V3::new(0.0, 1.0, 0.0), 1e-6), "{top:?}");
        let right = matcap_normal(512.0 * 0.996, 256.0, 512.0, false);
        assert!(close(right, V3::new(1.0, 0.0, 0.0), 1e-6), "{right:?}");
    }

    #[test]
    fn past_the_rim_is_filled_with_the_rim_normal() {
        // The image corner: |m| > 1.
        let corner = matcap_normal(0.5f64, 0.5, 64.0, false);
        assert_eq!(corner.z, 0.0);
        assert!((corner.length() - 1.0).abs() < 1e-12);
        assert!(corner.x < 0.0 && corner.y > 0.0);
        assert!((corner.x + corner.y).abs() < 1e-12);
        // Just inside and just outside the rim the normal is continuous.
        let s = 1000.0;
        let r_px = BLENDER_MATCAP_SCALE * s;
        let inside = matcap_normal(s / 2.0 + r_px - 1e-7, s / 2.0, s, false);
        let outside = matcap_normal(s / 2.0 + r_px + 1e-7, s / 2.0, s, false);
        assert!(close(inside, outside, 1e-3), "{inside:?} {outside:?}");
    }

    #[test]
    fn flip_mirrors_left_and_right() {
        let a = matcap_normal(100.0, 200.0, 512.0, false);
        let b = matcap_normal(412.0, 200.0, 512.0, true);
        assert!(close(a, b, 1e-12));
    }

    #[test]
    fn pixel_disk_test_matches_the_mapping() {
        assert!(pixel_centre_in_disk(256, 256, 512));
        assert!(!pixel_centre_in_disk(0, 0, 512));
        assert!(!pixel_centre_in_disk(0, 256, 512)); // 0.5/512 − 0.5 is past −0.496
        assert!(pixel_centre_in_disk(0, 0, 1));
    }

    #[test]
    fn rotation_y_moves_the_texture_centre_to_the_viewers_right() {
        let r = Rotation::<f64>::from_euler_xyz_degrees([0.0, 30.0, 0.0]);
        let centre = r.apply(V3::new(0.0, 0.0, 1.0));
        assert!(close(centre, V3::new(0.5, 0.0, 3f64.sqrt() / 2.0), 1e-12));
    }

    #[test]
    fn rotation_order_is_blender_xyz() {
        // R = Rz·Ry·Rx: x is applied first. Rotating +y by 90° about x gives +z, then 90° about
        // z leaves +z alone; in the other order +y would go to −x first.
        let r = Rotation::<f64>::from_euler_xyz_degrees([90.0, 0.0, 90.0]);
        assert!(close(r.apply(V3::new(0.0, 1.0, 0.0)), V3::new(0.0, 0.0, 1.0), 1e-12));
        let v = V3::new(0.3, -0.4, 0.5);
        assert!(close(r.apply_transpose(r.apply(v)), v, 1e-12));
    }

    #[test]
    fn equirect_centre_poles_and_seam() {
        let (u, v) = equirect_uv(V3::new(0.0, 0.0, 1.0f64));
        assert!((u - 0.5).abs() < 1e-12 && (v - 0.5).abs() < 1e-12);
        // The viewer's left (−x) is the texture's left quarter: nothing is mirrored.
        let (u, _) = equirect_uv(V3::new(-1.0, 0.0, 0.0f64));
        assert!((u - 0.25).abs() < 1e-12);
        let (_, v) = equirect_uv(V3::new(0.0, 1.0, 0.0f64));
        assert_eq!(v, 0.0);
        let (u, v) = equirect_uv(V3::new(0.0, -1.0, 0.0f64));
        assert!(u.is_finite() && (v - 1.0).abs() < 1e-12);
        // Either side of the seam at the back: u → 0 and u → 1.
        let (ul, _) = equirect_uv(V3::new(-1e-9, 0.0, -1.0f64));
        let (ur, _) = equirect_uv(V3::new(1e-9, 0.0, -1.0f64));
        assert!(ul < 1e-6 && ur > 1.0 - 1e-6, "{ul} {ur}");
        // n.y a hair past 1 from rounding still maps to the pole, not NaN.
        let (_, v) = equirect_uv(V3::new(0.0, 1.0 + 1e-7, 0.0f64));
        assert_eq!(v, 0.0);
    }
}
