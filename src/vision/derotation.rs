//! Derotation: removing from the flow the rotation the robot measures between two frames, so
//! that what remains is the flow of the camera's translation, whose focus of expansion is the
//! heading.
//!
//! The robot measures the head joints (encoders) and, from the accelerometer's gravity
//! direction, the body's roll and pitch; both are in every [`Observation`]. It does not measure
//! yaw (the ERS-7 has no gyroscope), so the rotation between frames is taken with the body's
//! yaw unchanged. The camera's attitude in a level, yaw-free frame is the ERS-7 head chain's
//! rotation (the rotations of `sim::kinematics`, without its translations, which a rotation of
//! the flow does not need):
//!
//! ```text
//!   level_from_camera = Ry(pitch)·Rx(roll) · Ry(−tilt)·Rz(pan)·Ry(−nod) · head_from_optical
//!   a_from_b = level_from_camera(A)ᵀ · level_from_camera(B)
//!   pixel p_B ─▶ ray K⁻¹p_B ─▶ a_from_b · ray ─▶ K(·) = where p_B would be, seen with A's attitude
//! ```
//!
//! Body frame x forward, y left, z up; pitch > 0 nose down; the optical frame +z forward, +x
//! right, +y down (ARCHITECTURE.md).
//!
//! While walking, the accelerometer measures the gait's accelerations as well as gravity: the
//! trot's lateral sway accelerates the body in phase with its roll, so that the roll read from
//! one reading is more than twice the true one (in the simulator's gait, ±3.6° against ±1.5°),
//! and a derotation with it turns the flow the wrong way by more than it was turned. The sway is
//! periodic, so its accelerations cancel over a gait cycle: [`GravityFilter`] averages the
//! readings over a window (by default one gait period, 20 frames), which keeps the slow changes
//! of attitude (a slope, the walk's pitch as it starts) and drops the gait's oscillation. The
//! oscillation itself is not observable from the accelerometer; over a baseline of one gait
//! period it also cancels in the flow.

use nalgebra::{Matrix3, Rotation3, Vector3};

use crate::robot::{HeadAngles, Observation, roll_pitch_from_specific_force};

use super::camera::CameraIntrinsics;

/// The camera's rotation relative to the head's x-forward, y-left, z-up frame: optical x
/// (right) = −y, optical y (down) = −z, optical z = +x.
fn head_from_optical() -> Rotation3<f32> {
    Rotation3::from_matrix_unchecked(Matrix3::new(
        0.0, 0.0, 1.0, //
        -1.0, 0.0, 0.0, //
        0.0, -1.0, 0.0,
    ))
}

/// The camera's rotation in the body frame from the head joints.
pub fn body_from_camera_rotation(head: HeadAngles) -> Rotation3<f32> {
    let y = Vector3::y_axis();
    let z = Vector3::z_axis();
    Rotation3::from_axis_angle(&y, -head.tilt_rad)
        * Rotation3::from_axis_angle(&z, head.pan_rad)
        * Rotation3::from_axis_angle(&y, -head.nod_rad)
        * head_from_optical()
}

/// The camera's attitude in a level, yaw-free frame, from the head joints and the body's
/// roll and pitch (radians; pitch > 0 nose down).
pub fn level_from_camera(head: HeadAngles, roll_rad: f32, pitch_rad: f32) -> Rotation3<f32> {
    Rotation3::from_axis_angle(&Vector3::y_axis(), pitch_rad)
        * Rotation3::from_axis_angle(&Vector3::x_axis(), roll_rad)
        * body_from_camera_rotation(head)
}

/// The mean of the last `window` accelerometer readings: gravity's direction with the gait's
/// periodic accelerations averaged out (see the module docs).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GravityFilter {
    window: usize,
    readings: std::collections::VecDeque<[f32; 3]>,
}

impl GravityFilter {
    /// A filter over `window` readings (at least 1; 1 is no filtering).
    pub fn new(window: usize) -> Self {
        Self {
            window: window.max(1),
            readings: std::collections::VecDeque::with_capacity(window.max(1)),
        }
    }

    /// Adds a reading and returns the mean of the stored ones.
    pub fn push(&mut self, accel_m_per_s2: [f32; 3]) -> [f32; 3] {
        if self.readings.len() == self.window {
            self.readings.pop_front();
        }
        self.readings.push_back(accel_m_per_s2);
        let n = self.readings.len() as f32;
        let mut sum = [0.0f32; 3];
        for r in &self.readings {
            for (s, v) in sum.iter_mut().zip(r) {
                *s += v;
            }
        }
        sum.map(|s| s / n)
    }

    /// Forgets the readings.
    pub fn clear(&mut self) {
        self.readings.clear();
    }

    /// The camera's attitude for an observation: its head joints and the filtered gravity
    /// (the observation's reading added to the filter first).
    pub fn attitude(&mut self, observation: &Observation) -> Rotation3<f32> {
        let (roll, pitch) = roll_pitch_from_specific_force(self.push(observation.accel_m_per_s2));
        level_from_camera(observation.head, roll, pitch)
    }
}

/// The rotation of camera B in camera A's frame, and its application to pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Derotation {
    a_from_b: Rotation3<f32>,
}

impl Derotation {
    /// No rotation.
    pub fn identity() -> Self {
        Self {
            a_from_b: Rotation3::identity(),
        }
    }

    /// The rotation between two measured attitudes (A older, B newer).
    pub fn between(level_from_a: &Rotation3<f32>, level_from_b: &Rotation3<f32>) -> Self {
        Self {
            a_from_b: level_from_a.inverse() * level_from_b,
        }
    }

    /// The rotation of B in A.
    pub fn a_from_b(&self) -> &Rotation3<f32> {
        &self.a_from_b
    }

    /// Where pixel `p_b` of B lies when seen with A's attitude; `None` when the ray turns
    /// behind the camera.
    pub fn apply(&self, camera: &CameraIntrinsics, p_b: [f32; 2]) -> Option<[f32; 2]> {
        let r = camera.ray(p_b[0], p_b[1]);
        let v = self.a_from_b * Vector3::new(r[0], r[1], r[2]);
        (v.z > 1e-6).then(|| camera.project([v.x, v.y, v.z]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_filter_averages_out_a_periodic_acceleration() {
        let mut f = GravityFilter::new(4);
        let mut last = [0.0; 3];
        for k in 0..12 {
            let sway = if k % 2 == 0 { 0.4 } else { -0.4 };
            last = f.push([2.0, sway, -9.6]);
        }
        assert_eq!(last, [2.0, 0.0, -9.6]);
        // A backward specific force of 2 m/s²: the nose is down, pitch > 0 (as the simulator's
        // accelerometer and `level_from_camera` have it).
        let (roll, pitch) = roll_pitch_from_specific_force(last);
        assert!(roll.abs() < 1e-6 && (pitch - 2.0f32.atan2(9.6)).abs() < 1e-6);
    }

    #[test]
    fn a_nose_down_pitch_measured_by_the_accelerometer_is_derotated_away() {
        // The body pitches nose down by 0.05 rad between A and B (the head still): the point
        // straight ahead at A's centre appears fy·tan(0.05) above B's centre, and derotating
        // B's pixel with the accelerometer's attitudes brings it back to the centre.
        let g = 9.81f32;
        let observation = |pitch: f32| Observation {
            frame: 0,
            timestamp_ms: 0,
            head: HeadAngles::default(),
            ir: Default::default(),
            // Tekkotsu's axes: backward, left, downward.
            accel_m_per_s2: [g * pitch.sin(), 0.0, -g * pitch.cos()],
            image: None,
        };
        let a = GravityFilter::new(1).attitude(&observation(0.0));
        let b = GravityFilter::new(1).attitude(&observation(0.05));
        let k = CameraIntrinsics::default();
        let p_b = [k.cx, k.cy - k.fy * 0.05f32.tan()];
        let p_a = Derotation::between(&a, &b).apply(&k, p_b).unwrap();
        assert!(
            (p_a[0] - k.cx).abs() < 1e-3 && (p_a[1] - k.cy).abs() < 1e-3,
            "{p_a:?} against ({}, {})",
            k.cx,
            k.cy
        );
    }

    #[test]
    fn at_zero_joints_the_camera_looks_forward() {
        let r = body_from_camera_rotation(HeadAngles::default());
        let z = r * Vector3::z();
        assert!((z - Vector3::x()).norm() < 1e-6);
    }

    #[test]
    fn a_pan_to_the_left_moves_the_scene_right_and_derotation_undoes_it() {
        let k = CameraIntrinsics::default();
        let a = level_from_camera(HeadAngles::default(), 0.0, 0.0);
        let b = level_from_camera(
            HeadAngles {
                pan_rad: 0.1,
                ..Default::default()
            },
            0.0,
            0.0,
        );
        let d = Derotation::between(&a, &b);
        // A point straight ahead in A appears right of the centre in B (the head turned left).
        let ahead_in_b = d.a_from_b().inverse() * Vector3::z();
        let p_b = k.project([ahead_in_b.x, ahead_in_b.y, ahead_in_b.z]);
        assert!(p_b[0] > k.cx + 10.0);
        let back = d.apply(&k, p_b).unwrap();
        assert!((back[0] - k.cx).abs() < 1e-3 && (back[1] - k.cy).abs() < 1e-3);
    }
}
