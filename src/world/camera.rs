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

impl RobotCamera {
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
