//! Ground truth for the vision estimates, from the camera's true poses and the depth readback.
//!
//! - Heading: the true horizontal direction of the camera's displacement from A to B, in A's
//!   frame: t = R_Aᵀ(c_B − c_A), heading = atan2(t_x, t_z) (> 0 to the right, as ex).
//! - Turning: the change of the optical axis's yaw about the world's vertical, from A to B
//!   (> 0 counter-clockwise seen from above, that is a turn to the left).
//! - Matches: a keypoint of A, lifted to 3-D with A's depth at the keypoint's own pixel, moved
//!   into B's camera and projected, lands where the true motion puts it; a match is correct
//!   within 2 px of there. The best over the 3 × 3 depths about the keypoint is reported beside
//!   it (an optimistic bound: how much of the error is the keypoint straddling a depth edge).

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

/// How far one correspondence lands from the truth, two ways.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MatchError {
    /// The distance (pixels) between its keypoint in B and where the true motion puts its
    /// keypoint of A lifted with the depth of the keypoint's own pixel: the precision figures.
    /// `None` where that depth is unknown (the sky of the far wall).
    pub own_depth_px: Option<f64>,
    /// The smallest such distance over the depths of the keypoint's pixel and its eight
    /// neighbours: a blob on an occluding edge may belong to either surface, and this bound
    /// says how much of the own-depth error is that. It is optimistic (it can only be
    /// smaller): reported beside the own-depth figure, never in its place. `None` where no
    /// depth of the 3 × 3 is known.
    pub best_of_3x3_px: Option<f64>,
}

/// For each correspondence, where its keypoint in B lies from where the true motion puts its
/// keypoint of A ([`MatchError`]: with the keypoint's own depth, and the best of the 3 × 3
/// depths about it). The keypoint's own pixel is the one that contains it (pixel centres at
/// i + 0.5, CONVENTIONS.md); one outside the image has no depth.
pub fn match_errors_px(
    fa: &Features,
    fb: &Features,
    correspondences: &[Correspondence],
    depth_a_m: &[f32],
    camera: &CameraIntrinsics,
    world_from_a: &Isometry3<f64>,
    world_from_b: &Isometry3<f64>,
) -> Vec<MatchError> {
    let (w, h) = (fa.width as i64, fa.height as i64);
    correspondences
        .iter()
        .map(|c| {
            let ka = &fa.keypoints[c.a as usize];
            let kb = &fb.keypoints[c.b as usize];
            let (i, j) = (ka.x.floor() as i64, ka.y.floor() as i64);
            let mut out = MatchError::default();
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
                        if (di, dj) == (0, 0) {
                            out.own_depth_px = Some(e);
                        }
                        out.best_of_3x3_px = Some(out.best_of_3x3_px.map_or(e, |b| b.min(e)));
                    }
                }
            }
            out
        })
        .collect()
}

/// Correct and known correspondences, with the keypoint's own depth and with the best of the
/// 3 × 3 (the precision is correct ÷ known; pooled over pairs by adding the counts).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PrecisionCounts {
    /// Within the tolerance with the keypoint's own depth.
    pub within: usize,
    /// Whose own depth is known.
    pub known: usize,
    /// Within the tolerance with the best of the 3 × 3 depths.
    pub within_best_of_3x3: usize,
    /// With any of the 3 × 3 depths known.
    pub known_best_of_3x3: usize,
}

impl PrecisionCounts {
    /// The precision with the keypoint's own depth (0 when nothing is known).
    pub fn precision(&self) -> f64 {
        self.within as f64 / self.known.max(1) as f64
    }

    /// The precision with the best of the 3 × 3 depths (0 when nothing is known).
    pub fn precision_best_of_3x3(&self) -> f64 {
        self.within_best_of_3x3 as f64 / self.known_best_of_3x3.max(1) as f64
    }
}

impl std::ops::AddAssign for PrecisionCounts {
    fn add_assign(&mut self, other: Self) {
        self.within += other.within;
        self.known += other.known;
        self.within_best_of_3x3 += other.within_best_of_3x3;
        self.known_best_of_3x3 += other.known_best_of_3x3;
    }
}

/// How many of the known errors are within `tolerance_px`, both ways.
pub fn precision_counts(errors: &[MatchError], tolerance_px: f64) -> PrecisionCounts {
    let count = |e: &mut dyn Iterator<Item = f64>| {
        let (mut within, mut known) = (0, 0);
        for e in e {
            known += 1;
            if e <= tolerance_px {
                within += 1;
            }
        }
        (within, known)
    };
    let (within, known) = count(&mut errors.iter().filter_map(|e| e.own_depth_px));
    let (within_best_of_3x3, known_best_of_3x3) =
        count(&mut errors.iter().filter_map(|e| e.best_of_3x3_px));
    PrecisionCounts {
        within,
        known,
        within_best_of_3x3,
        known_best_of_3x3,
    }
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

    /// Features of a 10 × 8 image with one keypoint at `(x, y)`.
    fn one_keypoint(x: f32, y: f32) -> Features {
        Features {
            width: 10,
            height: 8,
            keypoints: vec![crate::vision::Keypoint {
                x,
                y,
                scale: 1.2,
                orientation_rad: 0.0,
                response: 1.0,
                laplacian_sign: 1,
                octave: 0,
            }],
            descriptors: vec![0.0; 64],
            descriptor_len: 64,
        }
    }

    #[test]
    fn precision_uses_the_keypoints_own_depth_and_reports_the_3x3_best_beside_it() {
        // A camera stepping 0.1 m right between A and B; the keypoint's own pixel (4, 3) is at
        // 1 m, its right neighbour at 0.5 m, the rest unknown (infinite).
        let k = CameraIntrinsics {
            fx: 100.0,
            fy: 100.0,
            cx: 5.0,
            cy: 4.0,
        };
        let a = Isometry3::identity();
        let b = Isometry3::translation(0.1, 0.0, 0.0);
        let mut depth = vec![f32::INFINITY; 80];
        depth[3 * 10 + 4] = 1.0;
        depth[3 * 10 + 5] = 0.5;
        let fa = one_keypoint(4.5, 3.5);
        let c = [Correspondence {
            a: 0,
            b: 0,
            dist2: 0.0,
        }];
        // At 1 m the point moves 10 px left, at 0.5 m 20 px left. B's keypoint where the
        // neighbour's depth puts it: the own depth misses by 10 px, the 3 × 3 best by 0.
        let fb = one_keypoint(4.5 - 20.0, 3.5);
        let e = match_errors_px(&fa, &fb, &c, &depth, &k, &a, &b);
        assert_eq!(e.len(), 1);
        assert!((e[0].own_depth_px.unwrap() - 10.0).abs() < 1e-6, "{e:?}");
        assert!(e[0].best_of_3x3_px.unwrap() < 1e-6, "{e:?}");
        let counts = precision_counts(&e, 2.0);
        assert_eq!(
            counts,
            PrecisionCounts {
                within: 0,
                known: 1,
                within_best_of_3x3: 1,
                known_best_of_3x3: 1
            }
        );
        assert_eq!(
            (counts.precision(), counts.precision_best_of_3x3()),
            (0.0, 1.0)
        );
        // Where the own depth puts it, both agree.
        let fb = one_keypoint(4.5 - 10.0, 3.5);
        let e = match_errors_px(&fa, &fb, &c, &depth, &k, &a, &b);
        assert!(e[0].own_depth_px.unwrap() < 1e-6 && e[0].best_of_3x3_px.unwrap() < 1e-6);
        // Own pixel without depth: unknown there, known in the 3 × 3.
        depth[3 * 10 + 4] = f32::INFINITY;
        let e = match_errors_px(&fa, &fb, &c, &depth, &k, &a, &b);
        assert_eq!(e[0].own_depth_px, None);
        assert!((e[0].best_of_3x3_px.unwrap() - 10.0).abs() < 1e-6, "{e:?}");
        let counts = precision_counts(&e, 2.0);
        assert_eq!((counts.known, counts.known_best_of_3x3), (0, 1));
        // Pooling adds the counts.
        let mut pooled = counts;
        pooled += counts;
        assert_eq!(
            (pooled.known_best_of_3x3, pooled.within_best_of_3x3),
            (2, 0)
        );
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
