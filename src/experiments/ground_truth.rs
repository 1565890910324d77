//! Ground truth for the vision estimates, from the camera's true poses and the depth readback.
//!
//! - Heading: the true horizontal direction of the camera's displacement from A to B, in A's
//!   frame: t = R_Aᵀ(c_B − c_A), heading = atan2(t_x, t_z) (> 0 to the right, as ex).
//! - Turning: the change of the optical axis's yaw about the world's vertical, from A to B
//!   (> 0 counter-clockwise seen from above, that is a turn to the left).
//! - Matches: a keypoint of A, lifted to 3-D with A's depth, moved into B's camera and
//!   projected, lands where the true motion puts it; a match is correct within 2 px of there.

use nalgebra::{Isometry3, Point3, Vector3};

use crate::vision::{CameraIntrinsics, Correspondence, Features};

/// The displacement of the camera from A to B in A's frame (metres).
pub fn displacement_in_a(
    world_from_a: &Isometry3<f64>,
    world_from_b: &Isometry3<f64>,
) -> Vector3<f64> {
    world_from_a.rotation.inverse()
        * (world_from_b.translation.vector - world_from_a.translation.vector)
}

/// The true heading of the displacement from A to B in A's frame: atan2(t_x, t_z) (radians).
pub fn true_heading_rad(world_from_a: &Isometry3<f64>, world_from_b: &Isometry3<f64>) -> f64 {
    let t = displacement_in_a(world_from_a, world_from_b);
    libm::atan2(t.x, t.z)
}

/// The yaw of the camera's optical axis about the world's vertical (radians, counter-clockwise
/// from +x seen from above).
pub fn optical_axis_yaw_rad(world_from_camera: &Isometry3<f64>) -> f64 {
    let z = world_from_camera.rotation * Vector3::z();
    libm::atan2(z.y, z.x)
}

/// The change of the optical axis's yaw from A to B, wrapped to (−π, π] (> 0: a turn left).
pub fn yaw_change_rad(world_from_a: &Isometry3<f64>, world_from_b: &Isometry3<f64>) -> f64 {
    crate::sim::wrap_angle(optical_axis_yaw_rad(world_from_b) - optical_axis_yaw_rad(world_from_a))
}

/// Where keypoint `p` of A (pixels) truly appears in B, lifted with `depth_m` (along the optical
/// axis); `None` for a point at infinity or one that ends behind B.
pub fn true_position_in_b(
    p: [f32; 2],
    depth_m: f64,
    camera: &CameraIntrinsics,
    world_from_a: &Isometry3<f64>,
    world_from_b: &Isometry3<f64>,
) -> Option<[f64; 2]> {
    if !depth_m.is_finite() || depth_m <= 0.0 {
        return None;
    }
    let x = (f64::from(p[0]) - f64::from(camera.cx)) / f64::from(camera.fx) * depth_m;
    let y = (f64::from(p[1]) - f64::from(camera.cy)) / f64::from(camera.fy) * depth_m;
    let in_b = world_from_b.inverse() * (world_from_a * Point3::new(x, y, depth_m));
    (in_b.z > 1e-6).then(|| {
        [
            f64::from(camera.cx) + f64::from(camera.fx) * in_b.x / in_b.z,
            f64::from(camera.cy) + f64::from(camera.fy) * in_b.y / in_b.z,
        ]
    })
}

/// For each correspondence, the distance (pixels) between its keypoint in B and where the true
/// motion puts its keypoint of A. A's depth is read at the keypoint's pixel and its eight
/// neighbours, and the nearest prediction counts: a blob on an occluding edge belongs to either
/// surface. `None` where no depth is known (the sky of the far wall, the image border).
pub fn match_errors_px(
    fa: &Features,
    fb: &Features,
    correspondences: &[Correspondence],
    depth_a_m: &[f32],
    camera: &CameraIntrinsics,
    world_from_a: &Isometry3<f64>,
    world_from_b: &Isometry3<f64>,
) -> Vec<Option<f64>> {
    let (w, h) = (fa.width as i64, fa.height as i64);
    correspondences
        .iter()
        .map(|c| {
            let ka = &fa.keypoints[c.a as usize];
            let kb = &fb.keypoints[c.b as usize];
            let (i, j) = (ka.x.floor() as i64, ka.y.floor() as i64);
            let mut best: Option<f64> = None;
            for dj in -1..=1 {
                for di in -1..=1 {
                    let (x, y) = (i + di, j + dj);
                    if x < 0 || y < 0 || x >= w || y >= h {
                        continue;
                    }
                    let d = f64::from(depth_a_m[(y * w + x) as usize]);
                    if let Some(p) =
                        true_position_in_b([ka.x, ka.y], d, camera, world_from_a, world_from_b)
                    {
                        let e = libm::hypot(p[0] - f64::from(kb.x), p[1] - f64::from(kb.y));
                        best = Some(best.map_or(e, |b: f64| b.min(e)));
                    }
                }
            }
            best
        })
        .collect()
}

/// How many of the known errors are within `tolerance_px`, and how many are known (the
/// precision is their ratio, pooled over pairs by summing both).
pub fn precision_counts(errors: &[Option<f64>], tolerance_px: f64) -> (usize, usize) {
    let known = errors.iter().flatten();
    let good = known.clone().filter(|&&e| e <= tolerance_px).count();
    (good, known.count())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    #[test]
    fn a_point_seen_from_the_same_pose_stays_put() {
        let k = CameraIntrinsics::default();
        let pose = Isometry3::from_parts(
            Translation3::new(0.3, -0.2, 0.1),
            UnitQuaternion::from_euler_angles(0.1, -0.2, 0.7),
        );
        let p = true_position_in_b([50.5, 120.25], 1.7, &k, &pose, &pose).unwrap();
        assert!((p[0] - 50.5).abs() < 1e-9 && (p[1] - 120.25).abs() < 1e-9);
    }

    #[test]
    fn moving_right_is_a_positive_heading_and_turning_left_a_positive_yaw() {
        let a = Isometry3::identity();
        // Optical frame: +x right, +z forward.
        let b = Isometry3::translation(0.1, 0.0, 0.1);
        assert!((true_heading_rad(&a, &b) - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
        // A camera looking along world +x (optical z = world x), turned left about world z.
        let look = UnitQuaternion::face_towards(&Vector3::x(), &-Vector3::z());
        let a = Isometry3::from_parts(Translation3::identity(), look);
        let b = Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.2) * look,
        );
        assert!((yaw_change_rad(&a, &b) - 0.2).abs() < 1e-9);
    }
}
