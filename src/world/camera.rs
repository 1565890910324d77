//! Camera models (CONVENTIONS.md, "Cameras and pixels").
//!
//! Pixel coordinates have their origin at the image's top-left corner, u to the right, v down;
//! the centre of pixel (i, j) is at (i + 0.5, j + 0.5). A camera looks along its +z axis with
//! x to the right of the image and y down (the usual computer-vision frame), so that a point
//! (x, y, z) in the camera frame projects to u = cx + fx·x/z, v = cy + fy·y/z.

use serde::{Deserialize, Serialize};

use super::units::deg;

/// The robot camera: an undistorted pinhole by default (208×160 greyscale, linear luminance).
///
/// Default: the Sony/Webots field of view 56.9° × 45.2°: fx = 104 / tan(28.45°),
/// fy = 80 / tan(22.6°), cx = 104, cy = 80. The field of view is derived, never set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotCamera {
    /// Width in pixels (default: 208).
    pub width: u32,
    /// Height in pixels (default: 160).
    pub height: u32,
    /// Focal length along u, in pixels (default: ≈ 191.9).
    pub fx: f64,
    /// Focal length along v, in pixels (default: ≈ 192.2).
    pub fy: f64,
    /// Principal point u (default: 104).
    pub cx: f64,
    /// Principal point v (default: 80).
    pub cy: f64,
    /// Brown–Conrady distortion (k1, k2, p1, p2, k3), `None` for an ideal pinhole (default).
    /// Tekkotsu's 208×160 calibration is (−0.147005, 0.38485, −0.00347777, 0.00012873, 0).
    pub distortion: Option<[f64; 5]>,
}

impl Default for RobotCamera {
    fn default() -> Self {
        Self {
            width: 208,
            height: 160,
            fx: 104.0 / libm::tan(28.45f64.to_radians()),
            fy: 80.0 / libm::tan(22.6f64.to_radians()),
            cx: 104.0,
            cy: 80.0,
            distortion: None,
        }
    }
}

/// A robot's frames whose size the world's robot camera cannot be scaled to: another aspect
/// ratio (Tekkotsu's host simulator sends 160×120, 4:3; the ERS-7's layers are 13:10).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "the robot's camera sends {frame_width}×{frame_height} frames, but the world's robot camera is \
     {camera_width}×{camera_height}: another aspect ratio, so its intrinsics cannot be scaled to \
     the frames (the ERS-7's layers are 416×320, 208×160, 104×80, 52×40); give the world file a \
     robot_camera of the robot's size and calibration"
)]
pub struct FrameSizeMismatch {
    /// The frames' width (pixels).
    pub frame_width: u32,
    /// The frames' height (pixels).
    pub frame_height: u32,
    /// The world camera's width (pixels).
    pub camera_width: u32,
    /// The world camera's height (pixels).
    pub camera_height: u32,
}

impl RobotCamera {
    /// This camera for frames of `width × height`: itself when the size is its own; with the
    /// same aspect ratio, fx, fy, cx, cy scaled by `width / self.width` (the same pinhole seen
    /// at another resolution, as Tekkotsu's filter-bank layers are; distortion is in normalised
    /// coordinates and stays); otherwise an error naming both sizes.
    pub fn scaled_to(&self, width: u32, height: u32) -> Result<RobotCamera, FrameSizeMismatch> {
        let same_aspect =
            u64::from(width) * u64::from(self.height) == u64::from(height) * u64::from(self.width);
        if width == 0 || height == 0 || !same_aspect {
            return Err(FrameSizeMismatch {
                frame_width: width,
                frame_height: height,
                camera_width: self.width,
                camera_height: self.height,
            });
        }
        let s = f64::from(width) / f64::from(self.width);
        Ok(RobotCamera {
            width,
            height,
            fx: self.fx * s,
            fy: self.fy * s,
            cx: self.cx * s,
            cy: self.cy * s,
            distortion: self.distortion,
        })
    }

    /// Horizontal field of view (radians), derived from the intrinsics.
    pub fn hfov_rad(&self) -> f64 {
        2.0 * libm::atan(self.width as f64 / 2.0 / self.fx)
    }

    /// Vertical field of view (radians), derived from the intrinsics.
    pub fn vfov_rad(&self) -> f64 {
        2.0 * libm::atan(self.height as f64 / 2.0 / self.fy)
    }
}

/// The zenith camera: a pinhole looking straight down from above the plot centre, sRGB output.
/// Image u runs along world +x and v along world −y.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ZenithCamera {
    /// Width in pixels (default: 480).
    pub width: u32,
    /// Height in pixels (default: 360).
    pub height: u32,
    /// Height of the optical centre above the plot surface (default: 2.7 m).
    pub height_m: f64,
    /// Horizontal field of view (file: `hfov_deg`; default: 70°). Pixels are square, the
    /// principal point is the image centre.
    #[serde(rename = "hfov_deg", with = "deg")]
    pub hfov_rad: f64,
}

impl Default for ZenithCamera {
    fn default() -> Self {
        Self {
            width: 480,
            height: 360,
            height_m: 2.7,
            hfov_rad: 70f64.to_radians(),
        }
    }
}

impl ZenithCamera {
    /// Focal length in pixels (both axes).
    pub fn focal_px(&self) -> f64 {
        self.width as f64 / 2.0 / libm::tan(self.hfov_rad / 2.0)
    }

    /// Principal point (cx, cy) in pixels: the image centre.
    pub fn principal_point(&self) -> (f64, f64) {
        (self.width as f64 / 2.0, self.height as f64 / 2.0)
    }

    /// Where a world point at (x, y, z) projects, as (u, v) in pixels.
    pub fn project(&self, x_m: f64, y_m: f64, z_m: f64) -> (f64, f64) {
        let f = self.focal_px();
        let (cx, cy) = self.principal_point();
        let depth = self.height_m - z_m;
        (cx + f * x_m / depth, cy - f * y_m / depth)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_layer_of_the_same_aspect_scales_the_intrinsics_and_another_aspect_is_refused() {
        let camera = RobotCamera::default();
        assert_eq!(camera.scaled_to(208, 160).unwrap(), camera);
        let half = camera.scaled_to(104, 80).unwrap();
        assert_eq!(
            (half.width, half.height, half.cx, half.cy),
            (104, 80, 52.0, 40.0)
        );
        assert_eq!((half.fx, half.fy), (camera.fx / 2.0, camera.fy / 2.0));
        assert!((half.hfov_rad() - camera.hfov_rad()).abs() < 1e-12);
        let err = camera.scaled_to(160, 120).unwrap_err().to_string();
        assert!(err.contains("160×120") && err.contains("208×160"), "{err}");
    }
}
