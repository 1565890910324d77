//! The zenith tracker's and the reward's parameters (thesis §2.5, §3.4), and the marker geometry
//! the renderer draws and the tracker measures. Both world sections, `tracker` and `reward`, are
//! optional: a world file without them takes these defaults.

use serde::{Deserialize, Serialize};

use super::RobotBody;
use super::units::deg_pair;

/// Height of the top of the robot's trunk box in the body frame (metres): the marker lies on it
/// (1 mm above it, [`marker_centres_in_body`]).
pub const TRUNK_TOP_IN_BODY_M: f64 = 0.04;

/// Height of the goal landmark's patches above the plot (metres), clear of the grass.
pub const GOAL_HEIGHT_M: f64 = 0.002;

/// The centres of the marker's red (rear) and blue (front) patches in the body frame (x forward,
/// y left, z up), as `[x, y, z]` metres: on the body's x axis, 1 mm above the trunk's top.
pub fn marker_centres_in_body(body: &RobotBody) -> ([f64; 3], [f64; 3]) {
    let z = TRUNK_TOP_IN_BODY_M + 0.001;
    (
        [-body.marker.red_offset_m, 0.0, z],
        [body.marker.blue_offset_m, 0.0, z],
    )
}

/// The zenith tracker (thesis §3.4): colour segmentation, marker finding, the region of interest
/// and the anti-error layer. World file section `tracker` (optional).
///
/// The defaults work for the shipped worlds under their light schedules (a scale down to 0.3)
/// with the renderer's saturated red and blue patches.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrackerParams {
    /// Importance image: pixels whose HSV value V (in [0, 1]) is below this are "black" and
    /// ignored (default: 0.12).
    pub value_min: f64,
    /// Importance image: pixels whose HSV saturation S (in [0, 1]) is below this are "white or
    /// grey" and ignored (default: 0.5).
    pub saturation_min: f64,
    /// The red hue band, from its first to its last hue counter-clockwise on the colour wheel
    /// (wrapping through 0 when the first is larger): the double threshold of §3.4 (file:
    /// `red_hue_deg`; default: (335°, 25°)).
    #[serde(rename = "red_hue_deg", with = "deg_pair")]
    pub red_hue_rad: (f64, f64),
    /// The blue hue band (file: `blue_hue_deg`; default: (200°, 265°)).
    #[serde(rename = "blue_hue_deg", with = "deg_pair")]
    pub blue_hue_rad: (f64, f64),
    /// The area filter: a region is a candidate marker patch or goal cell when its area lies
    /// within these fractions of that patch's nominal image area (the world's marker and goal
    /// sizes seen through the zenith camera; default: (0.4, 1.8)).
    pub area_ratio: (f64, f64),
    /// The distance filter: the relative tolerance on the red–blue spacing of the marker and on
    /// the goal's cell spacing, measured on the plot after back-projection (default: 0.25).
    pub spacing_tolerance: f64,
    /// Whether to search a window around the last known robot position first (thesis §3.4;
    /// default: true). Without it every frame is searched whole.
    pub use_roi: bool,
    /// Width of the region of interest (thesis §4: ROIwidth; default: 120 px).
    pub roi_width_px: u32,
    /// Height of the region of interest (thesis §4: ROIheight; default: 120 px).
    pub roi_height_px: u32,
    /// Anti-error layer: the smallest region (pixels) that may stand for a partly hidden patch
    /// (default: 4 px).
    pub recovery_min_area_px: u32,
    /// Anti-error layer: growth of the position's uncertainty per frame in which the robot is
    /// held at its last position (default: 0.01 m, about twice the walk's top speed per frame
    /// at 30 Hz).
    pub uncertainty_growth_m: f64,
    /// Anti-error layer: past this uncertainty the robot is reported lost (default: 0.10 m, ten
    /// held frames).
    pub max_uncertainty_m: f64,
}

impl Default for TrackerParams {
    fn default() -> Self {
        Self {
            value_min: 0.12,
            saturation_min: 0.5,
            red_hue_rad: (335f64.to_radians(), 25f64.to_radians()),
            blue_hue_rad: (200f64.to_radians(), 265f64.to_radians()),
            area_ratio: (0.4, 1.8),
            spacing_tolerance: 0.25,
            use_roi: true,
            roi_width_px: 120,
            roi_height_px: 120,
            recovery_min_area_px: 4,
            uncertainty_growth_m: 0.01,
            max_uncertainty_m: 0.10,
        }
    }
}

/// The reward of the learning (thesis §2.5), computed from the tracker's output only. World file
/// section `reward` (optional). The formula is documented in `reward::reward`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RewardParams {
    /// The goal is reached when the tracked body origin is within this distance of the goal
    /// landmark's centre (default: 0.30 m). Evaluation by ground truth uses the same radius.
    pub goal_radius_m: f64,
    /// Weight of the distance to the goal in the potential Φ, per metre (default: 1/3, so that
    /// 0.3 m straight at the goal is worth about +0.1).
    pub distance_weight_per_m: f64,
    /// Weight of the relative angle ϕ/π in the potential Φ (default: 0.1: turning from facing
    /// away to facing the goal is worth +0.1).
    pub heading_weight: f64,
    /// Distances beyond this count as this in Φ, which keeps |Φ| ≤ 1 and so every reward in
    /// [−1, 1] (default: 2.7 m, enough for the T-maze's start, 2.55 m from the goal).
    pub distance_cap_m: f64,
    /// The constant in Φ = offset − (w_d·min(d, d_cap) + w_ϕ·ϕ/π) (default: 1, so Φ ∈ [0, 1]
    /// before a terminal state). It does not change which policy is best, but it sets the
    /// sign of what an action that changes nothing earns, γΦ − Φ = −(1 − γ)Φ: with Φ ≥ 0 a
    /// step spent against a wall costs a little; with Φ ≤ 0 (offset 0) it would pay, and a
    /// learner that bootstraps finds walking into walls a local optimum.
    pub potential_offset: f64,
}

impl Default for RewardParams {
    fn default() -> Self {
        Self {
            goal_radius_m: 0.30,
            distance_weight_per_m: 1.0 / 3.0,
            heading_weight: 0.1,
            distance_cap_m: 2.7,
            potential_offset: 1.0,
        }
    }
}
