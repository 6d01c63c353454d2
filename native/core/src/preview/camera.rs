//! The preview's camera: a view matrix (world → camera, looking down −z) and an OpenGL clip
//! projection, as Blender's `matrix_world.inverted()` and `calc_matrix_camera` give them.

use std::str::FromStr;

use glam::{Mat4, Vec3};

use super::mesh::Mesh;
use crate::error::{Error, Result};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub view: Mat4,
    pub projection: Mat4,
    /// Whose Workbench the preview matches through this camera.
    pub workbench: Workbench,
}

/// The Blender whose Workbench a preview matches where two differ: the incident vector of a
/// perspective view.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Workbench {
    /// Blender 5.0 and docs/preview.md#what-it-draws: I = normalize(−P), the direction to the sample.
    #[default]
    Blender5,
    /// Blender 4.2 LTS and 4.3: their composite's `get_view_vector_from_screen_uv` inverts the
    /// projection by hand and takes the ray's depth as −(P₂₂ + P₂₃) (row, column) where 1 is
    /// right, so I's slope from the view axis shrinks by (f − n)/(f + n + 2fn): to 0.83 for
    /// Blender's default clipping, 0.1 to 1000 (measured against 4.2's and 4.3's Workbench;
    /// 4.4 draws as 5.0).
    Blender4_2,
}

/// The field of view of Blender's default camera along the image's longer side (50 mm lens, 36 mm
/// sensor).
const DEFAULT_LENS_FOV: f32 = 0.691_150_4; // 2·atan(18/50)

impl FromStr for Workbench {
    type Err = Error;

    /// As the Python API names them: "5.0" or "4.2".
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "5.0" => Ok(Workbench::Blender5),
            "4.2" => Ok(Workbench::Blender4_2),
            _ => Err(Error::invalid("workbench", crate::validate::must_be("\"5.0\" or \"4.2\"", format!("{s:?}")))),
        }
    }
}

impl Camera {
    /// A camera from its matrices, checked: finite and invertible.
    pub fn new(view: Mat4, projection: Mat4) -> Result<Camera> {
        for (name, m) in [("view", view), ("projection", projection)] {
            if !m.is_finite() {
                return Err(Error::invalid(name, "must be a finite 4×4 matrix"));
            }
            if m.determinant() == 0.0 {
                return Err(Error::invalid(name, "is singular (it maps space flat)"));
            }
        }
        Ok(Camera { view, projection, workbench: Workbench::default() })
    }

    /// This camera, matching `workbench`'s lookups.
    pub fn for_workbench(self, workbench: Workbench) -> Camera {
        Camera { workbench, ..self }
    }

    /// What the incident vector's depth is scaled by in perspective, the direction to a sample
    /// (x, y, z) being taken as (x, y, z·scale): 1 but in Blender 4.2 ([`Workbench`]).
    pub fn incident_depth_scale(&self) -> f32 {
        match self.workbench {
            Workbench::Blender5 => 1.0,
            Workbench::Blender4_2 => -(self.projection.z_axis.z + self.projection.w_axis.z),
        }
    }

    /// Whether the projection is a perspective one, as Workbench decides it (its last row's
    /// last element is 0): then the incident vector is the direction to each sample, else
    /// the view axis.
    pub fn is_perspective(&self) -> bool {
        self.projection.w_axis.w == 0.0
    }

    /// A perspective camera with Blender's default lens that frames `mesh` in a
    /// `width`×`height` image, looking from `direction` (from the mesh's centre towards the
    /// camera; Blender's front view is −Y), world Z up on screen: its bounding box, seen from
    /// there, is centred and fills `FRAME_FILL` of the picture along the dimension it fills
    /// first, every corner inside.
    pub fn frame(mesh: &Mesh, width: usize, height: usize, direction: Vec3) -> Result<Camera> {
        if !direction.is_finite() || direction.length_squared() == 0.0 {
            return Err(Error::invalid("direction", "must be a finite, non-zero vector"));
        }
        if width == 0 || height == 0 {
            return Err(Error::invalid("size", "must be at least 1×1"));
        }
        let direction = direction.normalize();
        let (lo, hi) = mesh.bounds().unwrap_or((Vec3::ZERO, Vec3::ZERO));
        let radius = ((hi - lo).length() * 0.5).max(1e-3);
        let aspect = width as f32 / height as f32;
        // Blender fits the lens's field of view to the image's longer side.
        let fov_y =
            if aspect >= 1.0 { 2.0 * ((DEFAULT_LENS_FOV * 0.5).tan() / aspect).atan() } else { DEFAULT_LENS_FOV };
        let half = Vec3::new((fov_y * 0.5).tan() * aspect, (fov_y * 0.5).tan(), 1.0);
        let up = if direction.cross(Vec3::Z).length_squared() < 1e-8 { Vec3::Y } else { Vec3::Z };
        // The view's axes in world space: right, up, and towards the camera.
        let towards = direction;
        let right = up.cross(towards).normalize();
        let axes = [right, towards.cross(right), towards];
        let mut centre = (lo + hi) * 0.5;
        let mut distance = radius;
        // Fitted, then re-centred on screen (perspective leaves the box off-centre where its
        // near side is larger than its far side) and fitted again, until both settle.
        for round in 0..FRAME_ROUNDS {
            let corners: Vec<Vec3> = (0..8)
                .map(|i| {
                    let corner = Vec3::select(glam::BVec3::new(i & 1 != 0, i & 2 != 0, i & 4 != 0), hi, lo) - centre;
                    Vec3::new(corner.dot(axes[0]), corner.dot(axes[1]), corner.dot(axes[2]))
                })
                .collect();
            // A corner (x, y, z) is inside FRAME_FILL of the edge where |x| ≤ fill·half.x·(d − z).
            let nearest = corners.iter().map(|c| c.z).fold(f32::MIN, f32::max);
            distance = corners
                .iter()
                .map(|c| c.z + (c.x.abs() / half.x).max(c.y.abs() / half.y) / FRAME_FILL)
                .fold(nearest + radius * 1e-3, f32::max);
            if round + 1 == FRAME_ROUNDS {
                break;
            }
            let on_screen = |c: &Vec3| (c.truncate() / (distance - c.z)) / half.truncate();
            let (low, high) = corners
                .iter()
                .map(on_screen)
                .fold((glam::Vec2::MAX, glam::Vec2::MIN), |(l, h), p| (l.min(p), h.max(p)));
            let offset = (low + high) * 0.5 * half.truncate() * distance;
            centre += axes[0] * offset.x + axes[1] * offset.y;
        }
        let eye = centre + direction * distance;
        let view = glam::camera::rh::view::look_at_mat4(eye, centre, up);
        let near = (distance - radius * 1.5).max(distance * 1e-3);
        let projection = glam::camera::rh::proj::opengl::perspective(fov_y, aspect, near, distance + radius * 1.5);
        Camera::new(view, projection)
    }
}

/// How much of a framed picture the mesh's bounding box fills along its fuller dimension: a
/// margin of 3 % each side, about Blender's View Selected's.
const FRAME_FILL: f32 = 0.94;
/// Fits of the distance in `Camera::frame`, each after re-centring on the one before.
const FRAME_ROUNDS: usize = 4;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn singular_or_infinite_matrices_are_refused_by_name() {
        let ok = Mat4::IDENTITY;
        assert!(Camera::new(ok, ok).is_ok());
        let e = Camera::new(Mat4::ZERO, ok).unwrap_err().to_string();
        assert!(e.starts_with("view: is singular"), "{e}");
        let mut nan = ok;
        nan.x_axis.y = f32::NAN;
        assert!(Camera::new(ok, nan).unwrap_err().to_string().starts_with("projection: must be a finite"));
    }

    #[test]
    fn blender_4_2_scales_the_incident_depth_by_its_projection_s_clipping() {
        let (n, f) = (0.1, 1000.0);
        let projection = glam::camera::rh::proj::opengl::perspective(0.7, 1.5, n, f);
        let camera = Camera::new(Mat4::IDENTITY, projection).unwrap();
        assert_eq!(camera.incident_depth_scale(), 1.0);
        let lts = camera.for_workbench(Workbench::Blender4_2);
        // The slope shrinks by (f − n)/(f + n + 2fn), 0.8332 as measured on 4.2.
        let shrink = 1.0 / lts.incident_depth_scale();
        assert!((shrink - (f - n) / (f + n + 2.0 * f * n)).abs() < 1e-6 && (shrink - 0.8332).abs() < 1e-4, "{shrink}");
        assert_eq!("4.2".parse::<Workbench>().unwrap(), Workbench::Blender4_2);
        assert_eq!("5.0".parse::<Workbench>().unwrap(), Workbench::Blender5);
        let e = "4.3".parse::<Workbench>().unwrap_err().to_string();
        assert!(e.starts_with("workbench: must be \"5.0\" or \"4.2\""), "{e}");
    }

    #[test]
    fn frame_puts_the_mesh_in_view_from_the_direction_given() {
        let mesh =
            Mesh::new("mesh", vec![[2.0, 3.0, 4.0], [4.0, 3.0, 4.0], [3.0, 5.0, 6.0]], None, vec![[0, 1, 2]]).unwrap();
        let camera = Camera::frame(&mesh, 200, 100, Vec3::new(0.0, -1.0, 0.0)).unwrap();
        assert!(camera.is_perspective());
        // From the front (−Y), world +X is to the right and +Z up.
        let right = camera.view.transform_vector3(Vec3::X);
        let up = camera.view.transform_vector3(Vec3::Z);
        assert!(right.abs_diff_eq(Vec3::X, 1e-6) && up.abs_diff_eq(Vec3::Y, 1e-6), "{right:?} {up:?}");
        assert!(Camera::frame(&mesh, 10, 10, Vec3::ZERO).is_err());
        // Looking straight down has Y up instead.
        assert!(Camera::frame(&mesh, 10, 10, Vec3::Z).is_ok());
    }

    /// The bounding box's corners on screen (NDC x and y) through `camera`.
    fn box_on_screen(camera: &Camera, lo: Vec3, hi: Vec3) -> (glam::Vec2, glam::Vec2) {
        (0..8)
            .map(|i| Vec3::select(glam::BVec3::new(i & 1 != 0, i & 2 != 0, i & 4 != 0), hi, lo))
            .map(|p| camera.projection.project_point3(camera.view.transform_point3(p)).truncate())
            .fold((glam::Vec2::MAX, glam::Vec2::MIN), |(l, h), p| (l.min(p), h.max(p)))
    }

    #[test]
    fn frame_fills_the_picture_with_the_bounding_box_centred_and_whole() {
        let cube = |size: Vec3| {
            let p = (0..8).map(|i| [(i & 1) as f32, ((i >> 1) & 1) as f32, (i >> 2) as f32]);
            Mesh::new("box", p.map(|c| (Vec3::from(c) * size).to_array()).collect(), None, vec![[0, 3, 5], [1, 6, 7]])
                .unwrap()
        };
        let views = [Vec3::NEG_Y, Vec3::new(1.0, -1.0, 0.7), Vec3::Z, Vec3::new(-0.2, -1.0, -2.0)];
        for (size, (width, height)) in [
            (Vec3::ONE, (256, 256)),
            (Vec3::new(4.0, 0.2, 0.2), (256, 256)),
            (Vec3::new(0.3, 0.3, 3.0), (320, 180)),
            (Vec3::new(2.0, 1.0, 0.5), (180, 320)),
        ] {
            let mesh = cube(size);
            let (lo, hi) = mesh.bounds().unwrap();
            for direction in views {
                let camera = Camera::frame(&mesh, width, height, direction).unwrap();
                let (low, high) = box_on_screen(&camera, lo, hi);
                let filled = (high - low) * 0.5;
                let at = format!("{size:?} in {width}×{height} from {direction:?}: {low:?}..{high:?}");
                assert!(low.min_element() >= -0.95 && high.max_element() <= 0.95, "inside, with a margin: {at}");
                assert!(filled.max_element() >= 0.9, "fills at least 90 % one way: {at}");
                assert!(((low + high) * 0.5).abs().max_element() < 0.01, "centred: {at}");
            }
        }
    }
}
