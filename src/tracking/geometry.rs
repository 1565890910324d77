//! The zenith camera's model as the tracker needs it: projection and back-projection at a known
//! height, and where the marker's patches lie on a robot that walks with its trunk pitched.
//!
//! The zenith camera (CONVENTIONS.md) is a pinhole `height_m` above the plot centre looking
//! straight down, u along world +x, v along world −y:
//!
//! ```text
//!   u = cx + f·x/(H − z)        x = (u − cx)·(H − z)/f
//!   v = cy − f·y/(H − z)        y = −(v − cy)·(H − z)/f
//! ```
//!
//! The marker's patches lie on the trunk's top, which the walk pitches nose down by
//! `body_pitch` (12°): seen from the side, with the body origin O at `body_height` (105 mm),
//!
//! ```text
//!          red (rear) ●‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾● blue (front)   z ≈ 160 mm | 128 mm
//!                      ‾‾‾‾‾‾‾‾‾‾‾‾‾‾ trunk top ‾‾‾‾‾‾‾‾‾‾‾‾‾‾
//!                                      O (body origin)                  z = 105 mm
//! ```
//!
//! so the red patch is about 3 cm higher than the blue one, and each is back-projected at its
//! own height; at the plot's edge a floor-plane projection would be off by about 9 cm. The body
//! origin then lies on the line from red to blue (the body's x axis seen from above), at the
//! patches' known offsets along it. The gait's bob (±5 mm) and roll (1.5°) are left out: they
//! move a patch by less than a millimetre on the plot.

use crate::world::{GOAL_HEIGHT_M, World, marker_centres_in_body};

/// A point on the plot (world x, y in metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlotPoint {
    /// World x (metres).
    pub x_m: f64,
    /// World y (metres).
    pub y_m: f64,
}

/// The zenith camera and the marker's geometry, from a world file.
#[derive(Debug, Clone, PartialEq)]
pub struct ZenithGeometry {
    /// Image width (pixels).
    pub width: u32,
    /// Image height (pixels).
    pub height: u32,
    focal_px: f64,
    cx: f64,
    cy: f64,
    camera_height_m: f64,
    /// Height of the red patch's centre above the plot (metres).
    pub red_height_m: f64,
    /// Height of the blue patch's centre above the plot (metres).
    pub blue_height_m: f64,
    /// The red patch's centre ahead of the body origin, seen from above (metres; negative:
    /// behind).
    pub red_along_m: f64,
    /// The blue patch's centre ahead of the body origin, seen from above (metres).
    pub blue_along_m: f64,
    /// Height of the body origin above the plot (metres).
    pub body_height_m: f64,
    /// Nominal image area of the red patch (pixels).
    pub red_area_px: f64,
    /// Nominal image area of the blue patch (pixels).
    pub blue_area_px: f64,
    /// Nominal image area of one goal cell (pixels).
    pub goal_cell_area_px: f64,
    /// Side of one goal cell (metres).
    pub goal_cell_m: f64,
    /// Goal cells per side.
    pub goal_cells: u32,
}

impl ZenithGeometry {
    /// The geometry of `world`'s zenith camera, robot and goal.
    pub fn new(world: &World) -> ZenithGeometry {
        let cam = &world.zenith_camera;
        let (cx, cy) = cam.principal_point();
        let f = cam.focal_px();
        let body = &world.robot;
        let (s, c) = (
            libm::sin(body.body_pitch_rad),
            libm::cos(body.body_pitch_rad),
        );
        // The body frame pitched nose down by θ: a body point (x, 0, z) lies x·cos θ + z·sin θ
        // ahead of the origin and −x·sin θ + z·cos θ above it.
        let (red, blue) = marker_centres_in_body(body);
        let along = |p: [f64; 3]| p[0] * c + p[2] * s;
        let up = |p: [f64; 3]| body.body_height_m - p[0] * s + p[2] * c;
        let red_height_m = up(red);
        let blue_height_m = up(blue);
        let scale = |z: f64| f / (cam.height_m - z);
        let goal_cell_m = world.goal.size_m / world.goal.cells.max(1) as f64;
        let m = &body.marker;
        ZenithGeometry {
            width: cam.width,
            height: cam.height,
            focal_px: f,
            cx,
            cy,
            camera_height_m: cam.height_m,
            red_height_m,
            blue_height_m,
            red_along_m: along(red),
            blue_along_m: along(blue),
            body_height_m: body.body_height_m,
            // A square patch tilted by θ about the body's y axis is foreshortened by cos θ.
            red_area_px: (m.red_size_m * scale(red_height_m)).powi(2) * c,
            blue_area_px: (m.blue_size_m * scale(blue_height_m)).powi(2) * c,
            goal_cell_area_px: (goal_cell_m * scale(GOAL_HEIGHT_M)).powi(2),
            goal_cell_m,
            goal_cells: world.goal.cells.max(1),
        }
    }

    /// Where a world point at (x, y, z) lands in the image, (u, v) pixels.
    pub fn project(&self, x_m: f64, y_m: f64, z_m: f64) -> (f64, f64) {
        let k = self.focal_px / (self.camera_height_m - z_m);
        (self.cx + k * x_m, self.cy - k * y_m)
    }

    /// The point at height `z_m` above the plot seen at pixel (u, v).
    pub fn back_project(&self, u: f64, v: f64, z_m: f64) -> PlotPoint {
        let k = (self.camera_height_m - z_m) / self.focal_px;
        PlotPoint {
            x_m: (u - self.cx) * k,
            y_m: -(v - self.cy) * k,
        }
    }

    /// The marker's red–blue spacing on the plot (metres, seen from above).
    pub fn marker_spacing_m(&self) -> f64 {
        self.blue_along_m - self.red_along_m
    }

    /// Pixels per metre on the plane at height `z_m` (the image scale there).
    pub fn pixels_per_m(&self, z_m: f64) -> f64 {
        self.focal_px / (self.camera_height_m - z_m)
    }

    /// The body pose (origin on the plot, heading in radians) from the image centroids of the
    /// red and blue patches, each back-projected at its own height. `None` when the two
    /// coincide.
    pub fn body_from_patches(
        &self,
        red_px: (f64, f64),
        blue_px: (f64, f64),
    ) -> Option<(PlotPoint, f64)> {
        let r = self.back_project(red_px.0, red_px.1, self.red_height_m);
        let b = self.back_project(blue_px.0, blue_px.1, self.blue_height_m);
        let (dx, dy) = (b.x_m - r.x_m, b.y_m - r.y_m);
        let d = (dx * dx + dy * dy).sqrt();
        // Also refuses NaN.
        if d.is_nan() || d <= 1e-9 {
            return None;
        }
        let (ex, ey) = (dx / d, dy / d);
        // The origin from each patch, averaged: the error of either centroid counts half.
        let x = (r.x_m - ex * self.red_along_m + b.x_m - ex * self.blue_along_m) / 2.0;
        let y = (r.y_m - ey * self.red_along_m + b.y_m - ey * self.blue_along_m) / 2.0;
        Some((PlotPoint { x_m: x, y_m: y }, libm::atan2(ey, ex)))
    }

    /// Where the patches of a robot standing at (x, y, yaw) land: (red, blue) image points.
    pub fn patches_of_body(&self, x_m: f64, y_m: f64, yaw_rad: f64) -> ((f64, f64), (f64, f64)) {
        let (c, s) = (libm::cos(yaw_rad), libm::sin(yaw_rad));
        let red = self.project(
            x_m + c * self.red_along_m,
            y_m + s * self.red_along_m,
            self.red_height_m,
        );
        let blue = self.project(
            x_m + c * self.blue_along_m,
            y_m + s * self.blue_along_m,
            self.blue_height_m,
        );
        (red, blue)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_red_patch_rides_higher_than_the_blue_one_on_the_pitched_trunk() {
        let g = ZenithGeometry::new(
            &World::load(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/tmaze.ron")).unwrap(),
        );
        assert!((g.red_height_m - 0.1597).abs() < 1e-3, "{}", g.red_height_m);
        assert!(
            (g.blue_height_m - 0.1285).abs() < 1e-3,
            "{}",
            g.blue_height_m
        );
        assert!((g.marker_spacing_m() - 0.1467).abs() < 1e-3);
        // About 7.4 mm a pixel on the trunk's top.
        assert!((1.0 / g.pixels_per_m(0.16) - 0.0074).abs() < 2e-4);
    }

    #[test]
    fn patches_of_a_body_back_project_to_that_body() {
        let g = ZenithGeometry::new(
            &World::load(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/tmaze.ron")).unwrap(),
        );
        for (x, y, yaw) in [(0.0, 0.0, 0.0), (1.6, 1.1, 2.0), (-1.6, -1.15, -2.5)] {
            let (r, b) = g.patches_of_body(x, y, yaw);
            let (p, h) = g.body_from_patches(r, b).unwrap();
            assert!((p.x_m - x).abs() < 1e-9 && (p.y_m - y).abs() < 1e-9);
            assert!((h - yaw).abs() < 1e-9);
        }
    }

    #[test]
    fn a_floor_plane_projection_would_be_off_by_centimetres_at_the_plot_edge() {
        let g = ZenithGeometry::new(
            &World::load(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/tmaze.ron")).unwrap(),
        );
        let (r, b) = g.patches_of_body(1.6, 1.15, 0.0);
        let mid = ((r.0 + b.0) / 2.0, (r.1 + b.1) / 2.0);
        let floor = g.back_project(mid.0, mid.1, 0.0);
        let off = ((floor.x_m - 1.6).powi(2) + (floor.y_m - 1.15).powi(2)).sqrt();
        assert!(off > 0.06, "{off}");
    }
}
