//! Figures of the stock ERS-7 that the wire values are scaled by (`shared/reference/aibo-ers7.md`).

/// Camera frame rate of the ERS-7 (MI7 §3.2.1): 30 frames per second.
pub const CAMERA_FPS: u32 = 30;
/// Camera frame period in milliseconds (1000 / 30).
pub const CAMERA_FRAME_PERIOD_MS: f64 = 1000.0 / CAMERA_FPS as f64;

/// Neck tilt (tilt1) range, (min, max) in radians: −75° … 0° (MI7 §2.1.1, Tekkotsu `outputRanges`).
pub const HEAD_TILT_RANGE_RAD: (f32, f32) = (-75.0 * DEG, 0.0);
/// Neck pan range, (min, max) in radians: −88° … +88°, positive to the left.
pub const HEAD_PAN_RANGE_RAD: (f32, f32) = (-88.0 * DEG, 88.0 * DEG);
/// Head nod (tilt2) range, (min, max) in radians: −15° … +45°, positive up.
pub const HEAD_NOD_RANGE_RAD: (f32, f32) = (-15.0 * DEG, 45.0 * DEG);

/// Head near IR range, (min, max) in millimetres (MI7 §3.2.5).
pub const IR_NEAR_RANGE_MM: (f32, f32) = (50.0, 500.0);
/// Head far IR range, (min, max) in millimetres.
pub const IR_FAR_RANGE_MM: (f32, f32) = (200.0, 1500.0);
/// Chest IR range, (min, max) in millimetres.
pub const IR_CHEST_RANGE_MM: (f32, f32) = (100.0, 900.0);

/// Stock `walk.prm` maximum forward speed (m/s), the scale of a walk value of +1.
pub const WALK_MAX_FORWARD_M_PER_S: f64 = 0.160;
/// Stock `walk.prm` maximum backward speed (m/s), the scale of a walk value of −1.
pub const WALK_MAX_BACKWARD_M_PER_S: f64 = 0.156;
/// Stock `walk.prm` maximum strafe speed (m/s).
pub const WALK_MAX_STRAFE_M_PER_S: f64 = 0.103;
/// Stock `walk.prm` maximum turn rate (rad/s).
pub const WALK_MAX_TURN_RAD_PER_S: f64 = 2.03;

const DEG: f32 = std::f32::consts::PI / 180.0;
