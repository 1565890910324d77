//! Pinhole cameras as the renderer draws them (CONVENTIONS.md, "Cameras and pixels").
//!
//! A camera frame is the computer-vision one: +z along the optical axis, +x to the image's right,
//! +y down. A point (x, y, z) in it lands at u = cx + fx·x/z, v = cy + fy·y/z, the centre of
//! pixel (i, j) being (i + 0.5, j + 0.5). [`Pinhole::clip_from_camera`] builds the projection so
//! that this holds exactly under wgpu's viewport transform
//!
//! ```text
//!   u = (x_ndc + 1) / 2 · width        x_ndc = 2u/width − 1
//!   v = (1 − y_ndc) / 2 · height       y_ndc = 1 − 2v/height      (NDC y up, image v down)
//! ```
//!
//! Depth is an infinite "reverse-z" projection: z_ndc = near / z, so that 1 is at the near plane,
//! 0 at infinity, and the metres along the optical axis come back exactly as near / depth.
//!
//! The zenith camera hangs `height_m` above the plot centre looking straight down, image u along
//! world +x and v along world −y:
//!
//! ```text
//!        camera z (optical axis) = world −z
//!        camera x (image right)  = world +x        v ▼   ┌──────────┐
//!        camera y (image down)   = world −y              │  +y up   │ ▶ u, +x right
//!                                                        └──────────┘
//! ```

use nalgebra::{Isometry3, Matrix3, Matrix4, Point3, Rotation3, Translation3, UnitQuaternion};

use crate::world::{RobotCamera, ZenithCamera};

/// An ideal pinhole: image size and intrinsics in pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pinhole {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Focal length along u (pixels).
    pub fx: f64,
    /// Focal length along v (pixels).
    pub fy: f64,
    /// Principal point u (pixels).
    pub cx: f64,
    /// Principal point v (pixels).
    pub cy: f64,
}

impl Pinhole {
    /// The robot camera's pinhole from the world file's intrinsics.
    pub fn robot(camera: &RobotCamera) -> Pinhole {
        Pinhole {
            width: camera.width,
            height: camera.height,
            fx: camera.fx,
            fy: camera.fy,
            cx: camera.cx,
            cy: camera.cy,
        }
    }

    /// The zenith camera's pinhole: square pixels, principal point at the image centre.
    pub fn zenith(camera: &ZenithCamera) -> Pinhole {
        let f = camera.focal_px();
        let (cx, cy) = camera.principal_point();
        Pinhole {
            width: camera.width,
            height: camera.height,
            fx: f,
            fy: f,
            cx,
            cy,
        }
    }

    /// Where a point in the camera frame lands, as (u, v) pixels; `None` behind the camera.
    pub fn project(&self, point_in_camera: &Point3<f64>) -> Option<(f64, f64)> {
        let p = point_in_camera;
        (p.z > 0.0).then(|| (self.cx + self.fx * p.x / p.z, self.cy + self.fy * p.y / p.z))
    }

    /// Clip coordinates from camera coordinates, infinite reverse-z with the near plane at
    /// `near_m` (see the module docs).
    pub fn clip_from_camera(&self, near_m: f64) -> Matrix4<f64> {
        let (w, h) = (self.width as f64, self.height as f64);
        #[rustfmt::skip]
        let m = Matrix4::new(
            2.0 * self.fx / w, 0.0,                2.0 * self.cx / w - 1.0, 0.0,
            0.0,               -2.0 * self.fy / h, 1.0 - 2.0 * self.cy / h, 0.0,
            0.0,               0.0,                0.0,                     near_m,
            0.0,               0.0,                1.0,                     0.0,
        );
        m
    }
}

/// The zenith camera's pose: `height_m` above the plot centre, looking down, image u along
/// world +x, v along world −y.
pub fn world_from_zenith_camera(camera: &ZenithCamera) -> Isometry3<f64> {
    // Columns: the camera's x, y, z axes in world coordinates.
    #[rustfmt::skip]
    let r = Matrix3::new(
        1.0,  0.0,  0.0,
        0.0, -1.0,  0.0,
        0.0,  0.0, -1.0,
    );
    Isometry3::from_parts(
        Translation3::new(0.0, 0.0, camera.height_m),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// wgpu's viewport transform: NDC to framebuffer pixels.
    fn pixel_of_clip(pinhole: &Pinhole, clip: nalgebra::Vector4<f64>) -> (f64, f64, f64) {
        let (xn, yn, zn) = (clip.x / clip.w, clip.y / clip.w, clip.z / clip.w);
        (
            (xn + 1.0) / 2.0 * pinhole.width as f64,
            (1.0 - yn) / 2.0 * pinhole.height as f64,
            zn,
        )
    }

    #[test]
    fn projection_matrix_puts_points_where_the_pinhole_formula_does() {
        let pinhole = Pinhole {
            width: 208,
            height: 160,
            fx: 198.8,
            fy: 200.3,
            cx: 102.7,
            cy: 85.0,
        };
        let clip_from_camera = pinhole.clip_from_camera(0.01);
        for (x, y, z) in [
            (0.0, 0.0, 1.0),
            (0.31, -0.2, 0.9),
            (-0.05, 0.07, 0.1),
            (1.5, 1.1, 3.0),
        ] {
            let clip = clip_from_camera * nalgebra::Vector4::new(x, y, z, 1.0);
            let (u, v, depth) = pixel_of_clip(&pinhole, clip);
            assert!((u - (pinhole.cx + pinhole.fx * x / z)).abs() < 1e-9);
            assert!((v - (pinhole.cy + pinhole.fy * y / z)).abs() < 1e-9);
            assert!(
                (0.01 / depth - z).abs() < 1e-9,
                "depth encodes metres along the axis"
            );
        }
    }

    #[test]
    fn principal_point_is_the_image_centre_for_the_default_camera() {
        let pinhole = Pinhole::robot(&RobotCamera::default());
        let clip = pinhole.clip_from_camera(0.01) * nalgebra::Vector4::new(0.0, 0.0, 2.0, 1.0);
        let (u, v, _) = pixel_of_clip(&pinhole, clip);
        assert!((u - 104.0).abs() < 1e-12 && (v - 80.0).abs() < 1e-12);
    }

    #[test]
    fn zenith_pose_maps_world_axes_to_image_axes() {
        let camera = ZenithCamera::default();
        let pinhole = Pinhole::zenith(&camera);
        let camera_from_world = world_from_zenith_camera(&camera).inverse();
        let (u, v) = pinhole
            .project(&(camera_from_world * Point3::new(1.0, 0.5, 0.0)))
            .unwrap();
        let expected = camera.project(1.0, 0.5, 0.0);
        assert!((u - expected.0).abs() < 1e-9 && (v - expected.1).abs() < 1e-9);
        assert!(u > 240.0 && v < 180.0, "+x is right, +y is up in the image");
    }
}
