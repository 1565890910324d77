//! The ERS-7's head chain: where the camera and the head IR sensors are, given the body pose and
//! the head joint angles (aibo-ers7.md §1.3, §1.6, from Tekkotsu's `ERS-7.kin`).
//!
//! Body frame: x forward, y left, z up, origin on the centre line at shoulder height. At zero
//! joint angles the neck stands vertical above the tilt joint and the camera looks along +x:
//!
//! ```text
//!            nod joint (67.5, 0, 99.5) ── 81.06 mm forward, 14.6 mm down ──▶ camera (148.56, 0, 84.9)
//!               │ 80 mm (neck; pan turns about it)
//!   tilt joint (67.5, 0, 19.5)
//!   ─────────── body origin (0, 0, 0) ── front-leg rotors at x = 65 mm
//! ```
//!
//! Signs (CONVENTIONS.md): tilt ≤ 0 leans the neck forward and down, pan > 0 turns left, nod > 0
//! looks up. Chain: `T(tilt joint) · Ry(−tilt) · Rz(pan) · T(0, 0, 80 mm) · Ry(−nod) · T(camera)`.
//! A positive rotation about +y turns +x towards −z (down), hence the minus signs.
//!
//! The camera frame of the renderer and the vision code is the computer-vision one: +z along the
//! optical axis, +x to the image's right, +y down (ARCHITECTURE.md).

use nalgebra::{Isometry3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// Tilt joint position in the body frame (metres).
pub const TILT_JOINT_IN_BODY_M: [f64; 3] = [0.0675, 0.0, 0.0195];
/// Length of the neck from the tilt joint to the nod joint (metres).
pub const NECK_LENGTH_M: f64 = 0.080;
/// Camera origin in the nod frame (metres): 81.06 mm forward, 14.6 mm down.
pub const CAMERA_IN_NOD_M: [f64; 3] = [0.08106, 0.0, -0.0146];
/// Near IR origin in the nod frame (metres), from its body-frame position (144.4, −2.8, 101.4) mm
/// at zero joint angles.
pub const NEAR_IR_IN_NOD_M: [f64; 3] = [0.0769, -0.0028, 0.0019];
/// Far IR origin in the nod frame (metres), from (144.4, 8.0, 100.6) mm at zero joint angles.
pub const FAR_IR_IN_NOD_M: [f64; 3] = [0.0769, 0.0080, 0.0011];
/// Chest IR origin in the body frame (metres).
pub const CHEST_IR_IN_BODY_M: [f64; 3] = [0.1091, 0.0, -0.0034];
/// Chest IR beam angle below the body's x axis (radians): 30°.
pub const CHEST_IR_DOWN_RAD: f64 = std::f64::consts::PI / 6.0;

/// Head joint angles in radians (tilt ≤ 0 down, pan > 0 left, nod > 0 up).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HeadJoints {
    /// Neck tilt (tilt1).
    pub tilt_rad: f64,
    /// Neck pan.
    pub pan_rad: f64,
    /// Head nod (tilt2).
    pub nod_rad: f64,
}

/// The nod frame (the head) in the body frame: x along the head's view direction.
pub fn body_from_head(joints: HeadJoints) -> Isometry3<f64> {
    let t = TILT_JOINT_IN_BODY_M;
    let tilt = rot_y(-joints.tilt_rad);
    let pan = Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), joints.pan_rad),
    );
    let neck = Isometry3::translation(0.0, 0.0, NECK_LENGTH_M);
    let nod = rot_y(-joints.nod_rad);
    Isometry3::translation(t[0], t[1], t[2]) * tilt * pan * neck * nod
}

/// The camera in the body frame, as a computer-vision camera frame (+z optical axis, +x image
/// right, +y image down).
pub fn body_from_camera(joints: HeadJoints) -> Isometry3<f64> {
    let c = CAMERA_IN_NOD_M;
    body_from_head(joints) * Isometry3::translation(c[0], c[1], c[2]) * head_from_optical()
}

/// The body frame in the world, from its position, heading and attitude.
///
/// `pitch_rad > 0` is nose down (the walk's 12° body angle), `roll_rad > 0` lifts the left side.
pub fn world_from_body(
    x_m: f64,
    y_m: f64,
    z_m: f64,
    yaw_rad: f64,
    pitch_rad: f64,
    roll_rad: f64,
) -> Isometry3<f64> {
    // Yaw about world z, then nose-down pitch about the body's y (a positive rotation about +y
    // tips +x downwards), then roll about the body's x.
    let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw_rad)
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), pitch_rad)
        * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), roll_rad);
    Isometry3::from_parts(Translation3::new(x_m, y_m, z_m), q)
}

/// Rotation from the optical frame (+z forward, +x right, +y down) to a frame with x forward,
/// y left, z up.
pub fn head_from_optical() -> Isometry3<f64> {
    // Columns: optical x (right) = −y_head, optical y (down) = −z_head, optical z = +x_head.
    let m = Rotation3::from_matrix_unchecked(nalgebra::Matrix3::new(
        0.0, 0.0, 1.0, //
        -1.0, 0.0, 0.0, //
        0.0, -1.0, 0.0,
    ));
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_rotation_matrix(&m),
    )
}

fn rot_y(angle_rad: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), angle_rad),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;

    fn close(a: Vector3<f64>, b: [f64; 3], tol: f64) -> bool {
        (a - Vector3::from(b)).norm() < tol
    }

    #[test]
    fn camera_at_zero_joints_matches_the_kin_file() {
        let cam = body_from_camera(HeadJoints::default());
        assert!(close(cam.translation.vector, [0.14856, 0.0, 0.0849], 1e-6));
        // Optical axis along body +x, image right along body −y, image down along body −z.
        assert!(close(cam.rotation * Vector3::z(), [1.0, 0.0, 0.0], 1e-12));
        assert!(close(cam.rotation * Vector3::x(), [0.0, -1.0, 0.0], 1e-12));
        assert!(close(cam.rotation * Vector3::y(), [0.0, 0.0, -1.0], 1e-12));
    }

    #[test]
    fn joint_signs_follow_the_conventions() {
        let axis = |j: HeadJoints| body_from_camera(j).rotation * Vector3::z();
        let left = axis(HeadJoints {
            pan_rad: 0.5,
            ..Default::default()
        });
        assert!(left.y > 0.0, "pan > 0 looks left");
        let up = axis(HeadJoints {
            nod_rad: 0.3,
            ..Default::default()
        });
        assert!(up.z > 0.0, "nod > 0 looks up");
        let down = axis(HeadJoints {
            tilt_rad: -0.5,
            ..Default::default()
        });
        assert!(down.z < 0.0, "tilt < 0 looks down");
    }

    #[test]
    fn ir_offsets_reproduce_the_kin_file_positions() {
        let head = body_from_head(HeadJoints::default());
        let near = head * Point3::from(NEAR_IR_IN_NOD_M);
        assert!(close(near.coords, [0.1444, -0.0028, 0.1014], 1e-6));
        let far = head * Point3::from(FAR_IR_IN_NOD_M);
        assert!(close(far.coords, [0.1444, 0.0080, 0.1006], 1e-6));
    }

    #[test]
    fn body_pitch_is_nose_down() {
        let b = world_from_body(0.0, 0.0, 0.105, 0.0, 12f64.to_radians(), 0.0);
        let fwd = b.rotation * Vector3::x();
        assert!(fwd.z < 0.0);
        let b = world_from_body(0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2, 0.0, 0.1);
        assert!(
            (b.rotation * Vector3::x()).y > 0.999,
            "yaw is counter-clockwise"
        );
        assert!(
            (b.rotation * Vector3::y()).z > 0.0,
            "roll > 0 lifts the left side"
        );
    }
}
