//! The preview's camera: a view matrix (world → camera, looking down −z) and an OpenGL clip
//! projection, as Blender's `matrix_world.inverted()` and `calc_matrix_camera` give them.

use glam::{Mat4, Vec3};

use super::mesh::Mesh;
use crate::error::{Error, Result};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub view: Mat4,
    pub projection: Mat4,
}

/// The field of view of Blender's default camera along the image's longer side (50 mm lens, 36 mm
/// sensor).
const DEFAULT_LENS_FOV: f32 = 0.691_150_4; // 2·atan(18/50)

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
        Ok(Camera { view, projection })
    }

    /// Whether the projection is a perspective one, as Workbench decides it (its last row's
    /// last element is 0): then the incident vector is the direction to each sample, else
    /// the view axis.
    pub fn is_perspective(&self) -> bool {
        self.projection.w_axis.w == 0.0
    }

    /// A perspective camera with Blender's default lens that frames `mesh` (its bounding
    /// sphere) in a `width`×`height` image, looking from `direction` (from the mesh's centre
    /// towards the camera; Blender's front view is −Y), world Z up on screen.
    pub fn frame(mesh: &Mesh, width: usize, height: usize, direction: Vec3) -> Result<Camera> {
        if !direction.is_finite() || direction.length_squared() == 0.0 {
            return Err(Error::invalid("direction", "must be a finite, non-zero vector"));
        }
        if width == 0 || height == 0 {
            return Err(Error::invalid("size", "must be at least 1×1"));
        }
        let direction = direction.normalize();
        let (lo, hi) = mesh.bounds().unwrap_or((Vec3::ZERO, Vec3::ZERO));
        let centre = (lo + hi) * 0.5;
        let radius = ((hi - lo).length() * 0.5).max(1e-3);
        let aspect = width as f32 / height as f32;
        // Blender fits the lens's field of view to the image's longer side.
        let fov_y =
            if aspect >= 1.0 { 2.0 * ((DEFAULT_LENS_FOV * 0.5).tan() / aspect).atan() } else { DEFAULT_LENS_FOV };
        let narrowest = fov_y.min(2.0 * ((fov_y * 0.5).tan() * aspect).atan());
        // A margin of a tenth around the sphere.
        let distance = radius * 1.1 / (narrowest * 0.5).sin();
        let eye = centre + direction * distance;
        let up = if direction.cross(Vec3::Z).length_squared() < 1e-8 { Vec3::Y } else { Vec3::Z };
        let view = glam::camera::rh::view::look_at_mat4(eye, centre, up);
        let near = (distance - radius * 1.5).max(distance * 1e-3);
        let projection = glam::camera::rh::proj::opengl::perspective(fov_y, aspect, near, distance + radius * 1.5);
        Camera::new(view, projection)
    }
}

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
    fn frame_puts_the_mesh_in_view_from_the_direction_given() {
        let mesh =
            Mesh::new("mesh", vec![[2.0, 3.0, 4.0], [4.0, 3.0, 4.0], [3.0, 5.0, 6.0]], None, vec![[0, 1, 2]]).unwrap();
        let camera = Camera::frame(&mesh, 200, 100, Vec3::new(0.0, -1.0, 0.0)).unwrap();
        assert!(camera.is_perspective());
        // The centre maps to the middle of the image, every corner inside it.
        let centre = camera.projection.project_point3(camera.view.transform_point3(Vec3::new(3.0, 4.0, 5.0)));
        assert!(centre.truncate().length() < 1e-5, "{centre:?}");
        for p in &mesh.positions {
            let ndc = camera.projection.project_point3(camera.view.transform_point3(Vec3::from(*p)));
            assert!(ndc.abs().max_element() < 1.0, "{ndc:?}");
        }
        // From the front (−Y), world +X is to the right and +Z up.
        let right = camera.view.transform_vector3(Vec3::X);
        let up = camera.view.transform_vector3(Vec3::Z);
        assert!(right.abs_diff_eq(Vec3::X, 1e-6) && up.abs_diff_eq(Vec3::Y, 1e-6), "{right:?} {up:?}");
        assert!(Camera::frame(&mesh, 10, 10, Vec3::ZERO).is_err());
        // Looking straight down has Y up instead.
        assert!(Camera::frame(&mesh, 10, 10, Vec3::Z).is_ok());
    }
}
