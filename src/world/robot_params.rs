//! The simulated ERS-7's parameters: body, walk, noise, head, sensors and physics. These are the
//! simulator's own parameter structs; world files deserialise straight into them.
//!
//! Figures and their sources: `shared/reference/aibo-ers7.md` (section numbers below).

use serde::{Deserialize, Serialize};

use super::units::{deg, deg_pair};

/// The robot's body (§1.1, §1.6, §1.7).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotBody {
    /// Overall length including the head (default: 0.319 m).
    pub length_m: f64,
    /// Overall width (default: 0.180 m).
    pub width_m: f64,
    /// Height of the trunk box itself (default: 0.10 m).
    pub trunk_height_m: f64,
    /// Mass (default: 1.6 kg).
    pub mass_kg: f64,
    /// Height of the body frame's origin (shoulder height) above the floor while walking
    /// (Tekkotsu walk `body_height`; default: 0.105 m).
    pub body_height_m: f64,
    /// Body pitch held by the walk, positive nose down (walk.prm `body_angle`; file:
    /// `body_pitch_deg`; default: 12°).
    #[serde(rename = "body_pitch_deg", with = "deg")]
    pub body_pitch_rad: f64,
    /// Centre of the footprint (the collider's box, `length_m` × `width_m`) ahead of the body
    /// origin (default: 0.0195 m, so that the 319 mm span from 140 mm behind the body origin to
    /// 179 mm ahead of it, 30 mm ahead of the camera at 149 mm).
    pub footprint_center_x_m: f64,
    /// The marker on the robot's back for the zenith tracker.
    pub marker: super::appearance::Marker,
}

impl Default for RobotBody {
    fn default() -> Self {
        Self {
            length_m: 0.319,
            width_m: 0.180,
            trunk_height_m: 0.10,
            mass_kg: 1.6,
            body_height_m: 0.105,
            body_pitch_rad: 12f64.to_radians(),
            footprint_center_x_m: 0.0195,
            marker: Default::default(),
        }
    }
}

/// The walk engine, commanded like Tekkotsu's walk server (§1.7, §2.4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WalkParams {
    /// Speed of a forward value of +1 (default: 0.160 m/s, walk.prm).
    pub max_forward_m_per_s: f64,
    /// Speed of a forward value of −1 (default: 0.156 m/s).
    pub max_backward_m_per_s: f64,
    /// Speed of a strafe value of ±1 (default: 0.103 m/s).
    pub max_strafe_m_per_s: f64,
    /// Turn rate of a turn value of ±1 (file: `max_turn_deg_per_s`; default: 2.03 rad/s).
    #[serde(rename = "max_turn_deg_per_s", with = "deg")]
    pub max_turn_rad_per_s: f64,
    /// Linear acceleration limit (assumption, no source gives it; default: 0.5 m/s²).
    pub accel_m_per_s2: f64,
    /// Angular acceleration limit (assumption; file: `turn_accel_deg_per_s2`; default: 6 rad/s²).
    #[serde(rename = "turn_accel_deg_per_s2", with = "deg")]
    pub turn_accel_rad_per_s2: f64,
    /// Dead-man stop: the walk stops after this long without a command (default: 3 s).
    pub deadman_s: f64,
    /// Trot period (default: 0.67 s, walk.prm).
    pub gait_period_s: f64,
    /// Vertical head bob amplitude over a gait period (default: 0.005 m).
    pub bob_m: f64,
    /// Lateral sway amplitude (default: 0.004 m).
    pub sway_m: f64,
    /// Roll amplitude (file: `roll_deg`; default: 1.5°).
    #[serde(rename = "roll_deg", with = "deg")]
    pub roll_rad: f64,
}

impl Default for WalkParams {
    fn default() -> Self {
        Self {
            max_forward_m_per_s: 0.160,
            max_backward_m_per_s: 0.156,
            max_strafe_m_per_s: 0.103,
            max_turn_rad_per_s: 2.03,
            accel_m_per_s2: 0.5,
            turn_accel_rad_per_s2: 6.0,
            deadman_s: 3.0,
            gait_period_s: 0.67,
            bob_m: 0.005,
            sway_m: 0.004,
            roll_rad: 1.5f64.to_radians(),
        }
    }
}

/// Random errors of the walk, the reasons the thesis gives for open-loop walking being useless.
/// All drawn from the episode's seed; `--no-noise` zeroes every one of them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WalkNoise {
    /// σ of the per-episode yaw-rate bias (file: `yaw_rate_bias_deg_per_s`; default: 2°/s).
    #[serde(rename = "yaw_rate_bias_deg_per_s", with = "deg")]
    pub yaw_rate_bias_rad_per_s: f64,
    /// σ of the per-episode relative turn-gain error (default: 0.10).
    pub turn_gain: f64,
    /// σ of the per-episode relative speed-gain error (default: 0.05).
    pub speed_gain: f64,
    /// σ of the per-step relative speed noise (default: 0.05).
    pub step_speed: f64,
    /// σ of the per-step lateral slip per step, in metres (default: 0.002 m).
    pub step_lateral_m: f64,
    /// σ of the per-step yaw error (file: `step_yaw_deg`; default: 0.3°).
    #[serde(rename = "step_yaw_deg", with = "deg")]
    pub step_yaw_rad: f64,
}

impl Default for WalkNoise {
    fn default() -> Self {
        Self {
            yaw_rate_bias_rad_per_s: 2f64.to_radians(),
            turn_gain: 0.10,
            speed_gain: 0.05,
            step_speed: 0.05,
            step_lateral_m: 0.002,
            step_yaw_rad: 0.3f64.to_radians(),
        }
    }
}

impl WalkNoise {
    /// No random error at all (`--no-noise`).
    pub fn none() -> Self {
        Self {
            yaw_rate_bias_rad_per_s: 0.0,
            turn_gain: 0.0,
            speed_gain: 0.0,
            step_speed: 0.0,
            step_lateral_m: 0.0,
            step_yaw_rad: 0.0,
        }
    }
}

/// The head's joints (§1.5): limits and the head pointer's speeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HeadParams {
    /// Neck tilt (tilt1) limits (file: `tilt_range_deg`; default: (−75°, 0°)).
    #[serde(rename = "tilt_range_deg", with = "deg_pair")]
    pub tilt_range_rad: (f64, f64),
    /// Pan limits (file: `pan_range_deg`; default: (−88°, 88°)).
    #[serde(rename = "pan_range_deg", with = "deg_pair")]
    pub pan_range_rad: (f64, f64),
    /// Nod (tilt2) limits (file: `nod_range_deg`; default: (−15°, 45°)).
    #[serde(rename = "nod_range_deg", with = "deg_pair")]
    pub nod_range_rad: (f64, f64),
    /// Tilt speed (file: `tilt_speed_deg_per_s`; default: 3.185 rad/s, HeadPointerMC).
    #[serde(rename = "tilt_speed_deg_per_s", with = "deg")]
    pub tilt_speed_rad_per_s: f64,
    /// Pan speed (file: `pan_speed_deg_per_s`; default: 5.7814 rad/s).
    #[serde(rename = "pan_speed_deg_per_s", with = "deg")]
    pub pan_speed_rad_per_s: f64,
    /// Nod speed (file: `nod_speed_deg_per_s`; default: 5.7814 rad/s).
    #[serde(rename = "nod_speed_deg_per_s", with = "deg")]
    pub nod_speed_rad_per_s: f64,
}

impl Default for HeadParams {
    fn default() -> Self {
        Self {
            tilt_range_rad: ((-75f64).to_radians(), 0.0),
            pan_range_rad: ((-88f64).to_radians(), 88f64.to_radians()),
            nod_range_rad: ((-15f64).to_radians(), 45f64.to_radians()),
            tilt_speed_rad_per_s: 3.18523,
            pan_speed_rad_per_s: 5.7814,
            nod_speed_rad_per_s: 5.7814,
        }
    }
}

/// One IR distance sensor (§1.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IrSensor {
    /// Shortest distance it reports (mm).
    pub min_mm: f64,
    /// Longest distance it reports (mm).
    pub max_mm: f64,
    /// Measurement period (s); between updates the last reading repeats.
    pub period_s: f64,
    /// σ of the noise relative to the distance (assumption; default: 0.02).
    #[serde(default = "IrSensor::default_relative_sigma")]
    pub relative_sigma: f64,
    /// σ of the absolute noise (assumption; default: 2 mm).
    #[serde(default = "IrSensor::default_absolute_sigma_mm")]
    pub absolute_sigma_mm: f64,
}

impl IrSensor {
    fn default_relative_sigma() -> f64 {
        0.02
    }
    fn default_absolute_sigma_mm() -> f64 {
        2.0
    }
}

/// The three IR sensors: head near, head far, chest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorParams {
    /// Head near IR (default: 50–500 mm, 50 ms).
    pub near: IrSensor,
    /// Head far IR (default: 200–1500 mm, 50 ms).
    pub far: IrSensor,
    /// Chest IR (default: 100–900 mm, 40 ms), 30° below the body axis.
    pub chest: IrSensor,
    /// Accelerometer noise σ (default: 0.05 m/s²).
    pub accel_sigma_m_per_s2: f64,
}

impl Default for SensorParams {
    fn default() -> Self {
        let ir = |min_mm, max_mm, period_s| IrSensor {
            min_mm,
            max_mm,
            period_s,
            relative_sigma: IrSensor::default_relative_sigma(),
            absolute_sigma_mm: IrSensor::default_absolute_sigma_mm(),
        };
        Self {
            near: ir(50.0, 500.0, 0.050),
            far: ir(200.0, 1500.0, 0.050),
            chest: ir(100.0, 900.0, 0.040),
            accel_sigma_m_per_s2: 0.05,
        }
    }
}

/// Fixed-step physics (rapier with `enhanced-determinism`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PhysicsParams {
    /// Physics step (default: 1/240 s).
    pub timestep_s: f64,
    /// Physics steps per camera frame (default: 8, so frames are at 30 Hz).
    pub steps_per_frame: u32,
}

impl Default for PhysicsParams {
    fn default() -> Self {
        Self {
            timestep_s: 1.0 / 240.0,
            steps_per_frame: 8,
        }
    }
}
