//! What the renderer needs beyond geometry: textures, the lab around the plot, lighting, the
//! robot's marker and scripted occluders over the zenith view.

use serde::{Deserialize, Serialize};

/// A surface texture: procedural (generated from the world's seed), an image file (path relative
/// to the world file), or a flat grey (for texture-free tests).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Texture {
    /// Poster-like rectangles, text-like strokes and photographs-like blobs on a wall.
    Posters,
    /// Bricks with mortar and per-brick shading.
    Bricks,
    /// Graffiti-like shapes: curves, circles, letters.
    Graffiti,
    /// Artificial grass (the plot's default).
    Grass,
    /// The lab around the plot: floor, furniture-like shapes, walls.
    Lab,
    /// An image file, path relative to the world file's folder.
    File(String),
    /// A flat grey level in [0, 1]: no texture at all.
    Flat(f64),
}

/// The lab around the plot, so that the robot does not stare into a void over the walls.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Surroundings {
    /// Texture of the lab floor, walls and ceiling (default: procedural lab).
    pub texture: Texture,
    /// Distance from the plot centre to the lab's walls (default: 4.0 m).
    pub room_half_size_m: f64,
    /// Height of the lab's ceiling above the plot (default: 3.0 m).
    pub room_height_m: f64,
}

impl Default for Surroundings {
    fn default() -> Self {
        Self {
            texture: Texture::Lab,
            room_half_size_m: 4.0,
            room_height_m: 3.0,
        }
    }
}

/// Ambient plus one directional light, and scripted intensity changes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Lighting {
    /// Ambient intensity (default: 0.45).
    pub ambient: f64,
    /// Directional light intensity (default: 0.6).
    pub directional: f64,
    /// Direction the light travels, world frame, normalised at load (default: (0.3, 0.2, −1)).
    pub direction: (f64, f64, f64),
    /// Scripted changes of overall intensity over simulated time (default: none).
    pub schedule: Vec<LightChange>,
}

impl Default for Lighting {
    fn default() -> Self {
        Self {
            ambient: 0.45,
            directional: 0.6,
            direction: (0.3, 0.2, -1.0),
            schedule: Vec::new(),
        }
    }
}

/// From simulated time `t_s` on, the lights are scaled by `scale` (until the next change).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightChange {
    /// Simulated time of the change (seconds).
    pub t_s: f64,
    /// Factor on ambient and directional intensity (1 = as configured).
    pub scale: f64,
}

/// A moving opaque occluder between the lamp and the maze (a person crossing), seen by the
/// zenith camera only: a horizontal rectangle at `height_m`, moving through `path` waypoints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Occluder {
    /// Size along x and y (metres).
    pub size_m: (f64, f64),
    /// Height above the plot (metres; above the walls and below the zenith camera).
    pub height_m: f64,
    /// Grey level in [0, 1] (default: 0.25).
    #[serde(default = "Occluder::default_grey")]
    pub grey: f64,
    /// Waypoints `(t_s, x_m, y_m)`, linearly interpolated; outside their time span the occluder
    /// is not there.
    pub path: Vec<(f64, f64, f64)>,
}

impl Occluder {
    fn default_grey() -> f64 {
        0.25
    }
}

/// The robot's marker for the zenith tracker (thesis Figure 3.6): a red patch at the rear and a
/// blue one near the head, on the robot's back.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Marker {
    /// Side of the (square) red patch at the rear (default: 0.08 m).
    pub red_size_m: f64,
    /// Side of the (square) blue patch near the head (default: 0.06 m).
    pub blue_size_m: f64,
    /// Distance of the red patch's centre behind the body centre (default: 0.07 m).
    pub red_offset_m: f64,
    /// Distance of the blue patch's centre ahead of the body centre (default: 0.08 m).
    pub blue_offset_m: f64,
}

impl Default for Marker {
    fn default() -> Self {
        Self {
            red_size_m: 0.08,
            blue_size_m: 0.06,
            red_offset_m: 0.07,
            blue_offset_m: 0.08,
        }
    }
}
