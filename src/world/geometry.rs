//! The plot, the maze walls, the goal landmark, the start pose and the workspace.

use serde::{Deserialize, Serialize};

use super::appearance::Texture;
use super::units::deg;

/// The plot of artificial grass the maze stands on (thesis §4: 2.5 m × 3.4 m).
///
/// The world origin is at the plot's centre, on its surface (z = 0); x runs along the long side.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Plot {
    /// Extent along world x (default: 3.4 m).
    pub length_m: f64,
    /// Extent along world y (default: 2.5 m).
    pub width_m: f64,
    /// Height of the plot's surface above the lab floor, so that the chest IR can see its edge
    /// (default: 0.0 m, flush with the floor).
    pub plot_height_m: f64,
    /// Surface texture (default: procedural grass).
    pub texture: Texture,
}

impl Default for Plot {
    fn default() -> Self {
        Self {
            length_m: 3.4,
            width_m: 2.5,
            plot_height_m: 0.0,
            texture: Texture::Grass,
        }
    }
}

/// A straight maze wall: a box from `start` to `end` (its centre line on the floor).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wall {
    /// One end of the centre line, (x, y) in metres.
    pub start: (f64, f64),
    /// The other end of the centre line, (x, y) in metres.
    pub end: (f64, f64),
    /// Thickness (default: 0.02 m).
    #[serde(default = "Wall::default_thickness_m")]
    pub thickness_m: f64,
    /// Height above the plot (default: 0.35 m; at least 0.3 m to hide the lab from the robot).
    #[serde(default = "Wall::default_height_m")]
    pub height_m: f64,
    /// Texture on both faces (default: procedural posters).
    #[serde(default = "Wall::default_texture")]
    pub texture: Texture,
}

impl Wall {
    fn default_thickness_m() -> f64 {
        0.02
    }
    fn default_height_m() -> f64 {
        0.35
    }
    fn default_texture() -> Texture {
        Texture::Posters
    }

    /// Length of the centre line (metres).
    pub fn length_m(&self) -> f64 {
        let (dx, dy) = (self.end.0 - self.start.0, self.end.1 - self.start.1);
        (dx * dx + dy * dy).sqrt()
    }
}

/// The goal landmark: a square pattern of red and blue patches lying on the floor (thesis
/// Figure 3.6), seen by the zenith camera.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Goal {
    /// Centre x (metres).
    pub x_m: f64,
    /// Centre y (metres).
    pub y_m: f64,
    /// Rotation of the pattern about +z (file: `yaw_deg`; default: 0).
    #[serde(rename = "yaw_deg", with = "deg")]
    pub yaw_rad: f64,
    /// Side of the square pattern (default: 0.24 m).
    pub size_m: f64,
    /// Patches per side of the checkerboard of red and blue (default: 2).
    pub cells: u32,
}

impl Default for Goal {
    fn default() -> Self {
        Self {
            x_m: 0.0,
            y_m: 0.0,
            yaw_rad: 0.0,
            size_m: 0.24,
            cells: 2,
        }
    }
}

/// The robot's start pose and its random perturbation (uniform in ± the given ranges).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StartPose {
    /// Body centre x (metres).
    pub x_m: f64,
    /// Body centre y (metres).
    pub y_m: f64,
    /// Heading, counter-clockwise from +x (file: `yaw_deg`).
    #[serde(rename = "yaw_deg", with = "deg")]
    pub yaw_rad: f64,
    /// Position perturbation, uniform in ± this on x and y (default: 0.02 m).
    pub perturb_xy_m: f64,
    /// Heading perturbation, uniform in ± this (file: `perturb_yaw_deg`; default: 3°).
    #[serde(rename = "perturb_yaw_deg", with = "deg")]
    pub perturb_yaw_rad: f64,
}

impl Default for StartPose {
    fn default() -> Self {
        Self {
            x_m: 0.0,
            y_m: 0.0,
            yaw_rad: 0.0,
            perturb_xy_m: 0.02,
            perturb_yaw_rad: 3f64.to_radians(),
        }
    }
}

/// The workspace: the rectangle the robot must stay in (leaving it ends a learning episode).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Workspace {
    /// Minimum x (default: −1.7 m).
    pub min_x_m: f64,
    /// Maximum x (default: 1.7 m).
    pub max_x_m: f64,
    /// Minimum y (default: −1.25 m).
    pub min_y_m: f64,
    /// Maximum y (default: 1.25 m).
    pub max_y_m: f64,
}

impl Default for Workspace {
    fn default() -> Self {
        Self {
            min_x_m: -1.7,
            max_x_m: 1.7,
            min_y_m: -1.25,
            max_y_m: 1.25,
        }
    }
}

impl Workspace {
    /// Whether (x, y) lies inside (bounds included).
    pub fn contains(&self, x_m: f64, y_m: f64) -> bool {
        (self.min_x_m..=self.max_x_m).contains(&x_m) && (self.min_y_m..=self.max_y_m).contains(&y_m)
    }
}
