//! `summary.json`: what a drive did, machine-readable, a function of its inputs and seed only
//! (no wall-clock time: that would break the byte-for-byte determinism checks).
//!
//! ```json
//! {
//!   "seed": 0,
//!   "world": "tmaze",
//!   "world_file": null,
//!   "world_sha256": "…",
//!   "noise": true,
//!   "backend": "sim",
//!   "script": "walk 1,0,0 for 2s",
//!   "frames": 61,
//!   "sim_time_s": 2.0,
//!   "final_pose": { "x_m": -0.9, "y_m": 0.01, "yaw_deg": 1.2 },
//!   "collisions": 0,
//!   "contact_frames": 0,
//!   "path_length_m": 0.3,
//!   "trajectory_sha256": "…"
//! }
//! ```
//!
//! `world`, `world_file`, `world_sha256` say which world ([`WorldRef`]): its name, the world file
//! as given (`null` for a built-in world) and the SHA-256 of the file's bytes (of a built-in
//! world's compiled-in text). `collisions` counts contact onsets (free → touching a wall); `final_pose` is `null` without
//! ground truth. A command source that says how the episode ended (the actions of
//! `aibo-nav act`) adds `"outcome"` after `trajectory_sha256`. Numbers are rounded (positions to 1 µm, angles to 0.0001°) so the text is short
//! and stable.

use serde::{Deserialize, Serialize};

use super::drive::DriveOutcome;
use crate::world::WorldRef;

/// What the caller knows about a drive beyond what the drive loop sees.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SummaryInputs {
    /// The episode's seed.
    pub seed: u64,
    /// Which world: name, file (if any), content hash.
    pub world: WorldRef,
    /// Whether the world's noise was on (`false` with `--no-noise`).
    pub noise: bool,
    /// The backend (`"sim"`, later `"aibo"`).
    pub backend: String,
    /// The command script (or a description of the command source).
    pub script: String,
}

/// The final pose of a drive.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FinalPose {
    /// x in the world (metres).
    pub x_m: f64,
    /// y in the world (metres).
    pub y_m: f64,
    /// Yaw, counter-clockwise from +x, in (−180, 180] degrees.
    pub yaw_deg: f64,
}

impl std::fmt::Display for FinalPose {
    /// `(x m, y m, yaw°)`, as the commands' human summaries print it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "({:.3} m, {:.3} m, {:.1}°)",
            self.x_m, self.y_m, self.yaw_deg
        )
    }
}

/// The contents of `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// The episode's seed.
    pub seed: u64,
    /// Which world (keys `world`, `world_file`, `world_sha256`).
    #[serde(flatten)]
    pub world: WorldRef,
    /// Whether noise was on.
    pub noise: bool,
    /// The backend that was driven.
    pub backend: String,
    /// The command script.
    pub script: String,
    /// Rows in `trajectory.csv` (frame 0 included).
    pub frames: u32,
    /// Simulated time of the last row (seconds).
    pub sim_time_s: f64,
    /// Ground-truth pose at the last row (`null` without ground truth).
    pub final_pose: Option<FinalPose>,
    /// Contact onsets: times the robot started touching a wall.
    pub collisions: u32,
    /// Rows in which the robot touched a wall.
    pub contact_frames: u32,
    /// Length of the ground-truth path (metres).
    pub path_length_m: f64,
    /// SHA-256 of `trajectory.csv`'s bytes (hex).
    pub trajectory_sha256: String,
    /// How the episode ended, where the command source says (`aibo-nav act`: `completed`,
    /// `vetoed`, `timed_out`, `lost_lock`); left out of the JSON otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outcome: Option<String>,
}

impl Summary {
    /// The summary of a drive.
    pub fn new(inputs: SummaryInputs, outcome: &DriveOutcome, trajectory_sha256: String) -> Self {
        let truth = outcome.final_ground_truth;
        Self {
            seed: inputs.seed,
            world: inputs.world,
            noise: inputs.noise,
            backend: inputs.backend,
            script: inputs.script,
            frames: outcome.rows,
            sim_time_s: round(outcome.sim_time_s, 6),
            final_pose: truth.map(|t| FinalPose {
                x_m: round(t.x_m, 6),
                y_m: round(t.y_m, 6),
                yaw_deg: round(t.yaw_rad.to_degrees(), 4),
            }),
            collisions: truth.map_or(0, |t| t.contact_onsets),
            contact_frames: outcome.contact_frames,
            path_length_m: round(outcome.path_length_m, 6),
            trajectory_sha256,
            outcome: None,
        }
    }

    /// The JSON text written to `summary.json` (pretty-printed, ending in a newline).
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("a Summary always serialises");
        s.push('\n');
        s
    }
}

fn round(v: f64, decimals: i32) -> f64 {
    let k = 10f64.powi(decimals);
    let r = (v * k).round() / k;
    if r == 0.0 { 0.0 } else { r }
}
