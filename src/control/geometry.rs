//! Where the camera is, for the controllers: the ERS-7's head chain (aibo-ers7.md §1.6, Tekkotsu
//! `ERS-7.kin`), the head pose the actions look through, and the first-order image motion of a
//! body turn and a head pan, which the turn control needs to tell the body's rotation from the
//! parallax of a camera that sits 17 cm ahead of the body's turning axis.
//!
//! `control` depends only on `robot` types (CONVENTIONS.md, "Module layering"), so the chain's
//! figures are repeated here; `tests/control_geometry.rs` holds them equal to `sim::kinematics`.
//!
//! ```text
//!   body-level frame L: origin at the body origin (the walk turns about it), x forward and
//!   level, z up; the body is pitched nose down by β (walk.prm body_angle, 12°)
//!
//!   camera c = Ry(β)·[T + Ry(−tilt)·Rz(pan)·(N + Ry(−nod)·C)]      T tilt joint, N neck, C camera
//!   pan axis â = Ry(β)·Ry(−tilt)·ẑ through q = Ry(β)·T
//!
//!   horizontal image motion (an angle, > 0 the scene moves right) of features at depth Z:
//!     Δex ≈ ω·û − (v·r̂)/Z        ω rotation vector, v translation of the camera,
//!                                 û its "up" axis, r̂ its image-right axis
//!     body turn dθ:  ω = dθ·ẑ,  v = dθ·ẑ × c
//!     head pan  dp:  ω = dp·â,  v = dp·â × (c − q)
//!   so Δex = dθ·K_θ + dp·K_p, with K_θ = ẑ·û − (ẑ × c)·r̂/Z and K_p = â·û − (â × (c − q))·r̂/Z.
//! ```
//!
//! Looking forward at a wall 0.15 m away, K_θ ≈ 2.1: a still image would mean the body turned half
//! as far as it did. The turn control divides the parallax out with the depth the head's IR
//! measures along the optical axis ([`TurnGeometry::body_rotation_rad`]).

use nalgebra::{Rotation3, Vector3};

use crate::robot::{HEAD_NOD_RANGE_RAD, HeadAngles};

/// Tilt joint in the body frame (metres; `ERS-7.kin`).
pub const TILT_JOINT_IN_BODY_M: [f64; 3] = [0.0675, 0.0, 0.0195];
/// Neck length from the tilt joint to the nod joint (metres), along the pan axis.
pub const NECK_LENGTH_M: f64 = 0.080;
/// Camera origin in the nod frame (metres): 81.06 mm forward, 14.6 mm down.
pub const CAMERA_IN_NOD_M: [f64; 3] = [0.08106, 0.0, -0.0146];
/// How far ahead of the camera the near IR's origin lies along the head's axis (metres; the
/// IR sits at 76.9 mm in the nod frame, the camera at 81.06 mm, so the camera is 4 mm ahead).
pub const IR_BEHIND_CAMERA_M: f64 = 0.0042;

/// A head pose the actions look through (pan is the controllers' to set).
///
/// - Walking ([`ViewingPose::walking`]): all joints at 0, so the camera looks along the body's
///   x axis, 12° down (the walk holds the body 12° nose down). The trot rolls the body about
///   that axis (±1.5°); with the camera on the axis the roll only turns the image about its
///   centre. With the camera levelled instead (nod up by 12°), the roll axis is tilted 12° from
///   the optical axis, so the roll has a yaw component (sin 12° of it) that the thesis's
///   frame-to-frame vanishing point does not average out: walking straight without noise, its
///   mean ex was +3.3° levelled and +0.1° along the axis (README, "Closed-loop control"), and a
///   biased ex is a turn. The view 12° down still holds the walls ahead and the grass; the head
///   IR's beam meets the floor 0.8 m ahead, beyond the near sensor's range, so the veto only
///   sees what stands in the way.
/// - Turning ([`ViewingPose::level`] of the body's pitch; [`ViewingPose::turning`] for the
///   default 12°): the camera levelled (nod = the body's pitch). Facing a
///   wall 13 cm away the level camera sees only the wall (its top is 33° above the camera's
///   axis); looking 12° down it sees the lower poster stripes of the start pose's wall, whose
///   repetition multiplied the measured image motion by three there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewingPose {
    /// Neck tilt (radians, ≤ 0). Tilt only leans the neck further down, so it stays at 0.
    pub tilt_rad: f32,
    /// Head nod (radians, > 0 up).
    pub nod_rad: f32,
}

impl ViewingPose {
    /// The walking pose: all joints 0.
    pub fn walking() -> Self {
        Self {
            tilt_rad: 0.0,
            nod_rad: 0.0,
        }
    }

    /// The turning pose for the default body pitch (12°, [`TurnGeometry::default`]): the camera
    /// levelled.
    pub fn turning() -> Self {
        Self::level(TurnGeometry::default().body_pitch_rad)
    }

    /// The pose that levels the camera on a body pitched `body_pitch_rad` nose down (> 0): nod
    /// up by the pitch, within the nod joint's range (−15…45°).
    pub fn level(body_pitch_rad: f64) -> Self {
        let (lo, hi) = HEAD_NOD_RANGE_RAD;
        Self {
            tilt_rad: 0.0,
            nod_rad: (body_pitch_rad as f32).clamp(lo, hi),
        }
    }
}

/// The geometry of the turn's image motion: the body's pitch and the head chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurnGeometry {
    /// Body pitch while walking, > 0 nose down (radians; default 12°, walk.prm `body_angle`).
    pub body_pitch_rad: f64,
}

impl Default for TurnGeometry {
    fn default() -> Self {
        Self {
            body_pitch_rad: 12f64.to_radians(),
        }
    }
}

/// The camera's place and axes in the body-level frame for one head pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraPlacement {
    /// Camera position relative to the body origin (metres).
    pub position_m: Vector3<f64>,
    /// The camera's image-right axis.
    pub right: Vector3<f64>,
    /// The camera's up axis (image up).
    pub up: Vector3<f64>,
    /// The optical axis.
    pub forward: Vector3<f64>,
    /// The pan axis.
    pub pan_axis: Vector3<f64>,
    /// A point on the pan axis (metres).
    pub pan_axis_point_m: Vector3<f64>,
}

impl TurnGeometry {
    /// The camera's placement in the body-level frame for these head angles.
    pub fn camera(&self, head: HeadAngles) -> CameraPlacement {
        let y = Vector3::y_axis();
        let z = Vector3::z_axis();
        let pitch = Rotation3::from_axis_angle(&y, self.body_pitch_rad);
        let tilt = Rotation3::from_axis_angle(&y, -(head.tilt_rad as f64));
        let pan = Rotation3::from_axis_angle(&z, head.pan_rad as f64);
        let nod = Rotation3::from_axis_angle(&y, -(head.nod_rad as f64));
        let t = Vector3::from(TILT_JOINT_IN_BODY_M);
        let head_rot = pitch * tilt * pan * nod;
        let position = pitch
            * (t + tilt
                * pan
                * (Vector3::new(0.0, 0.0, NECK_LENGTH_M) + nod * Vector3::from(CAMERA_IN_NOD_M)));
        CameraPlacement {
            position_m: position,
            // Image right is the head's −y, image up its +z, the optical axis its +x.
            right: head_rot * -Vector3::y(),
            up: head_rot * Vector3::z(),
            forward: head_rot * Vector3::x(),
            pan_axis: pitch * tilt * Vector3::z(),
            pan_axis_point_m: pitch * t,
        }
    }

    /// The gains (K_θ, K_p) of the module docs: the horizontal image motion (radians) per radian
    /// of body turn and per radian of head pan, for features at `depth_m` along the optical
    /// axis.
    pub fn image_motion_gains(&self, head: HeadAngles, depth_m: f64) -> (f64, f64) {
        let c = self.camera(head);
        let z = Vector3::z();
        let k_body = z.dot(&c.up) - z.cross(&c.position_m).dot(&c.right) / depth_m;
        let arm = c.position_m - c.pan_axis_point_m;
        let k_pan = c.pan_axis.dot(&c.up) - c.pan_axis.cross(&arm).dot(&c.right) / depth_m;
        (k_body, k_pan)
    }

    /// The body's rotation (radians, counter-clockwise) over a pair of frames from the image's
    /// horizontal motion `delta_ex_rad` (the steering's Δex, > 0 the scene moved right), the
    /// head's pan change over the same pair `delta_pan_rad` (encoders) and the depth of the
    /// scene (`depth_m`, e.g. from the head IR), at the head pose `head` (the pair's mean).
    pub fn body_rotation_rad(
        &self,
        head: HeadAngles,
        delta_ex_rad: f64,
        delta_pan_rad: f64,
        depth_m: f64,
    ) -> f64 {
        let (k_body, k_pan) = self.image_motion_gains(head, depth_m);
        (delta_ex_rad - delta_pan_rad * k_pan) / k_body
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn head(pan_deg: f32, nod_deg: f32) -> HeadAngles {
        HeadAngles {
            tilt_rad: 0.0,
            pan_rad: pan_deg.to_radians(),
            nod_rad: nod_deg.to_radians(),
        }
    }

    #[test]
    fn the_viewing_pose_levels_the_camera() {
        let g = TurnGeometry::default();
        let pose = ViewingPose::turning();
        let c = g.camera(head(0.0, pose.nod_rad.to_degrees()));
        assert!(c.forward.z.abs() < 1e-6, "{:?}", c.forward);
        assert!((c.up.z - 1.0).abs() < 1e-6);
        // About 17 cm ahead of the body origin (the pitch carries it forward) and 7 cm above.
        assert!((c.position_m.x - 0.168).abs() < 0.005, "{:?}", c.position_m);
        assert!((c.position_m.z - 0.069).abs() < 0.005, "{:?}", c.position_m);
    }

    #[test]
    fn far_scenes_see_pure_rotation() {
        let g = TurnGeometry::default();
        let (kb, kp) = g.image_motion_gains(head(0.0, 12.0), 1e9);
        assert!((kb - 1.0).abs() < 1e-6 && (kp - 12f64.to_radians().cos()).abs() < 1e-3);
    }

    #[test]
    fn a_near_wall_doubles_the_image_motion_of_a_body_turn() {
        let g = TurnGeometry::default();
        let (kb, _) = g.image_motion_gains(head(0.0, 12.0), 0.15);
        assert!(kb > 2.0 && kb < 2.2, "{kb}");
        // Looking sideways, the camera's motion is mostly along its axis: little parallax.
        let (kb, _) = g.image_motion_gains(head(80.0, 12.0), 0.22);
        assert!(kb > 1.2 && kb < 1.6, "{kb}");
    }

    #[test]
    fn the_body_rotation_inverts_the_image_motion() {
        let g = TurnGeometry::default();
        let h = head(40.0, 12.0);
        let (kb, kp) = g.image_motion_gains(h, 0.4);
        let (dt, dp) = (0.03, -0.025);
        let dex = dt * kb + dp * kp;
        assert!((g.body_rotation_rad(h, dex, dp, 0.4) - dt).abs() < 1e-12);
        // A left body turn moves the scene right.
        assert!(kb > 0.0);
    }
}
