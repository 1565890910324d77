//! The pinhole intrinsics the vision code needs to turn pixels into angles (CONVENTIONS.md,
//! "Cameras and pixels"): ex = atan((u − cx)/fx), ey = atan((v − cy)/fy).
//!
//! The vision module depends only on `robot` types, so it keeps its own copy of the four
//! numbers; callers fill it from the world file's `RobotCamera`.

use serde::{Deserialize, Serialize};

/// Pinhole intrinsics in pixels (no distortion).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraIntrinsics {
    /// Focal length along u (default: 104 / tan 28.45° ≈ 191.9 px, the ERS-7's 56.9°).
    pub fx: f32,
    /// Focal length along v (default: 80 / tan 22.6° ≈ 192.2 px, the ERS-7's 45.2°).
    pub fy: f32,
    /// Principal point u (default: 104).
    pub cx: f32,
    /// Principal point v (default: 80).
    pub cy: f32,
}

impl Default for CameraIntrinsics {
    fn default() -> Self {
        Self::with_ers7_field_of_view(208, 160)
    }
}

impl CameraIntrinsics {
    /// The ERS-7's field of view (56.9° × 45.2°) on an image of this size, principal point at
    /// the centre: the reading of an image of unknown origin.
    pub fn with_ers7_field_of_view(width: u32, height: u32) -> Self {
        let (w, h) = (width as f64, height as f64);
        Self {
            fx: (w / 2.0 / libm::tan(28.45f64.to_radians())) as f32,
            fy: (h / 2.0 / libm::tan(22.6f64.to_radians())) as f32,
            cx: (w / 2.0) as f32,
            cy: (h / 2.0) as f32,
        }
    }

    /// Horizontal angle of column u: atan((u − cx)/fx), > 0 right of the centre (radians).
    pub fn ex_rad(&self, u: f32) -> f32 {
        libm::atanf((u - self.cx) / self.fx)
    }

    /// Vertical angle of row v: atan((v − cy)/fy), > 0 below the centre (radians).
    pub fn ey_rad(&self, v: f32) -> f32 {
        libm::atanf((v - self.cy) / self.fy)
    }

    /// The ray (x, y, 1) of pixel (u, v) in the camera frame (+z optical axis, +x right, +y down).
    pub fn ray(&self, u: f32, v: f32) -> [f32; 3] {
        [(u - self.cx) / self.fx, (v - self.cy) / self.fy, 1.0]
    }

    /// The pixel of a camera-frame direction with z > 0.
    pub fn project(&self, ray: [f32; 3]) -> [f32; 2] {
        [
            self.cx + self.fx * ray[0] / ray[2],
            self.cy + self.fy * ray[1] / ray[2],
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_conventions_camera() {
        let k = CameraIntrinsics::default();
        assert!((k.fx - 191.9).abs() < 0.1 && (k.fy - 192.2).abs() < 0.1);
        assert_eq!((k.cx, k.cy), (104.0, 80.0));
        assert!(k.ex_rad(150.0) > 0.0 && k.ey_rad(10.0) < 0.0);
        let p = k.project(k.ray(17.25, 140.5));
        assert!((p[0] - 17.25).abs() < 1e-4 && (p[1] - 140.5).abs() < 1e-4);
    }
}
