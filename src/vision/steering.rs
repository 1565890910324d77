//! The steering angle of the thesis (Table 3.3, "Steering angle refinement") and the error
//! increments of Table 2.2, 3(a)–(c).
//!
//! ```text
//!  correspondences ─▶ motion vectors based at A ─▶ angles atan2(−dv, du)
//!   ─▶ histogram of precision q ─▶ dominant angle o, confidence = #in its bin ÷ #vectors
//!   ─▶ below min_confidence? refuse (no dominant angle)
//!   ─▶ re-match inside maxDistance with angle within q of o ─▶ mean vector M:
//!      dx = mean(u_B − u_A), dy = mean(v_B − v_A), M_A = atan2(−dy, dx), |M| = hypot(dx, dy)
//! ```
//!
//! How this reads the thesis where it is terse:
//!
//! - q has no unit in the thesis; radians is the reading that gives a useful histogram (0.25 rad
//!   ≈ 14°). The circle is cut into round(2π/q) equal bins (25 of 0.2513 rad), so that no bin is
//!   a sliver.
//! - min_confidence has no value in the thesis. Uniformly random angles put 1/25 = 4 % of the
//!   vectors in a bin on average, and the fullest of 25 bins holds about 10 % of 100 random
//!   vectors; a coherent shift whose angle falls on a bin border splits between two bins. The
//!   default, 0.2, is twice the random maximum and still accepts a border-split shift with up to
//!   half the vectors being outliers.
//! - "Similarity is defined by q": a re-matched vector's angle lies within q of the dominant
//!   bin's centre (so a shift split across a border is caught whole).
//! - The mean angle and the module are those of the mean vector, as the issue's JSON fields
//!   define them.
//!
//! Increments (Table 2.2 3(b)–(c)): Δex is the mean over the re-matched features of
//! atan((u_B − cx)/fx) − atan((u_A − cx)/fx), Δey likewise in v: the change of the features'
//! angles in CONVENTIONS.md's sense (Δex > 0: the scene moved right). The thesis's
//! |M|·cos(M_A)·openingAngleH/resolutionH is the small-angle approximation of this. The
//! controller accumulates them; this module does not.
//!
//! The same increments as medians over the re-matched features (`median_delta_ex_rad`,
//! `median_delta_ey_rad`; for an even count the mean of the two middle values) are what the
//! turn control accumulates: Table 3.3 re-matches the correspondences whose motion has an angle
//! *similar* to the dominant one, inside a window of maxDistance, and does not check the
//! magnitude. On a repetitive texture (the stripes of a poster a few centimetres away) a
//! keypoint then also matches the next stripe in the direction of motion, 10–20 px away where
//! the true motion is 1.5 px, and a handful of those raised the mean by 70 % in a pair measured
//! against the renderer's depth (README, "Closed-loop control"). The median of the same inliers
//! is the true motion there.

use serde::{Deserialize, Serialize};

use super::camera::CameraIntrinsics;
use super::correspondence::{Correspondence, CorrespondenceParams, WindowPairs};
use super::motion::{BasePoints, motion_vectors};
use super::surf::Features;

/// Parameters of Table 3.3.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SteeringParams {
    /// Angular precision of the histogram and of "similar angle" (default: 0.25 rad; q).
    pub precision_rad: f32,
    /// Least share of vectors in the dominant bin (default: 0.2; minConfidence, see the module
    /// docs for the choice).
    pub min_confidence: f32,
    /// Side of the square re-match window (default: 50 px; maxDistance).
    pub max_distance_px: f32,
    /// Fewest motion vectors to try (default: 3).
    pub min_vectors: usize,
}

impl Default for SteeringParams {
    fn default() -> Self {
        Self {
            precision_rad: 0.25,
            min_confidence: 0.2,
            max_distance_px: 50.0,
            min_vectors: 3,
        }
    }
}

/// Why no steering angle came out of a pair.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SteeringRefusal {
    /// Too few correspondences.
    #[error("{vectors} motion vectors, fewer than {min}")]
    TooFewVectors {
        /// Motion vectors available.
        vectors: usize,
        /// The minimum.
        min: usize,
    },
    /// No dominant angle (Table 3.3 step 6).
    #[error("dominant angle confidence {confidence:.3} below {min:.3}")]
    NoDominantAngle {
        /// The dominant bin's share.
        confidence: f32,
        /// minConfidence.
        min: f32,
    },
    /// The re-match found nothing.
    #[error("no correspondence survived the re-match")]
    EmptyRematch,
}

/// The steering estimate of one pair.
#[derive(Debug, Clone, PartialEq)]
pub struct Steering {
    /// Mean angle M_A = atan2(−dy, dx), counter-clockwise on screen (radians).
    pub angle_rad: f32,
    /// Module |M| of the mean vector (pixels).
    pub magnitude_px: f32,
    /// mean(u_B − u_A) over the re-matched correspondences (pixels).
    pub dx_px: f32,
    /// mean(v_B − v_A) (pixels, down).
    pub dy_px: f32,
    /// Share of the first vectors in the dominant bin.
    pub confidence: f32,
    /// Δex: mean change of the features' horizontal angle (radians; > 0 the scene moved right).
    pub delta_ex_rad: f32,
    /// Δey: mean change of the features' vertical angle (radians; > 0 the scene moved down).
    pub delta_ey_rad: f32,
    /// Δex as the median over the re-matched correspondences (radians; see the module docs).
    pub median_delta_ex_rad: f32,
    /// Δey as the median over the re-matched correspondences (radians).
    pub median_delta_ey_rad: f32,
    /// The re-matched correspondences.
    pub inliers: Vec<Correspondence>,
}

/// Table 3.3 on the correspondences of a pair.
pub fn estimate(
    fa: &Features,
    fb: &Features,
    correspondences: &[Correspondence],
    matching: &CorrespondenceParams,
    camera: &CameraIntrinsics,
    params: &SteeringParams,
) -> Result<Steering, SteeringRefusal> {
    let vectors = motion_vectors(fa, fb, correspondences, BasePoints::Previous);
    if vectors.len() < params.min_vectors.max(1) {
        return Err(SteeringRefusal::TooFewVectors {
            vectors: vectors.len(),
            min: params.min_vectors.max(1),
        });
    }
    let tau = std::f32::consts::TAU;
    let bins = ((tau / params.precision_rad).round() as usize).max(1);
    let width = tau / bins as f32;
    let bin_of = |angle: f32| -> usize {
        let a = if angle < 0.0 { angle + tau } else { angle };
        ((a / width) as usize).min(bins - 1)
    };
    let angle_of = |d: [f32; 2]| libm::atan2f(-d[1], d[0]);
    let mut histogram = vec![0usize; bins];
    for v in &vectors {
        histogram[bin_of(angle_of(v.direction()))] += 1;
    }
    // The fullest bin; ties to the lower bin.
    let (dominant, &count) = histogram
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(&a.0)))
        .expect("at least one bin");
    let confidence = count as f32 / vectors.len() as f32;
    if confidence < params.min_confidence {
        return Err(SteeringRefusal::NoDominantAngle {
            confidence,
            min: params.min_confidence,
        });
    }
    let centre = (dominant as f32 + 0.5) * width;
    let q = params.precision_rad;
    let similar = |a: u32, b: u32| {
        let ka = &fa.keypoints[a as usize];
        let kb = &fb.keypoints[b as usize];
        let angle = angle_of([kb.x - ka.x, kb.y - ka.y]);
        let mut diff = (angle - centre).abs() % tau;
        if diff > std::f32::consts::PI {
            diff = tau - diff;
        }
        diff <= q
    };
    // The re-match window (maxDistance), built only once a dominant angle is found.
    let window = WindowPairs::new(fa, fb, params.max_distance_px, matching.same_laplacian_sign);
    let inliers = window.correspond(matching, similar);
    if inliers.is_empty() {
        return Err(SteeringRefusal::EmptyRematch);
    }
    let n = inliers.len() as f64;
    let (mut sdx, mut sdy, mut sex, mut sey) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut dex = Vec::with_capacity(inliers.len());
    let mut dey = Vec::with_capacity(inliers.len());
    for c in &inliers {
        let ka = &fa.keypoints[c.a as usize];
        let kb = &fb.keypoints[c.b as usize];
        sdx += f64::from(kb.x - ka.x);
        sdy += f64::from(kb.y - ka.y);
        let (ex, ey) = (
            camera.ex_rad(kb.x) - camera.ex_rad(ka.x),
            camera.ey_rad(kb.y) - camera.ey_rad(ka.y),
        );
        sex += f64::from(ex);
        sey += f64::from(ey);
        dex.push(ex);
        dey.push(ey);
    }
    let (dx, dy) = ((sdx / n) as f32, (sdy / n) as f32);
    Ok(Steering {
        angle_rad: libm::atan2f(-dy, dx),
        magnitude_px: libm::hypotf(dx, dy),
        dx_px: dx,
        dy_px: dy,
        confidence,
        delta_ex_rad: (sex / n) as f32,
        delta_ey_rad: (sey / n) as f32,
        median_delta_ex_rad: median(&mut dex).ok_or(SteeringRefusal::EmptyRematch)?,
        median_delta_ey_rad: median(&mut dey).ok_or(SteeringRefusal::EmptyRematch)?,
        inliers,
    })
}

/// The median (the mean of the two middle values for an even count); `None` when empty.
fn median(values: &mut [f32]) -> Option<f32> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f32::total_cmp);
    let n = values.len();
    Some(if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Features at `points`, keypoint k with the k-th unit descriptor: only keypoints of the
    /// same index match (distance 0, every other √2, beyond the window's distance cap).
    fn features(points: &[[f32; 2]]) -> Features {
        let signed: Vec<([f32; 2], i8)> = points.iter().map(|&p| (p, 1)).collect();
        crate::vision::test_support::features(&signed)
    }

    /// A pair whose keypoint k moves by `motions[k]` (pixels, image coordinates), and the
    /// correspondences k ↔ k.
    fn pair(motions: &[[f32; 2]]) -> (Features, Features, Vec<Correspondence>) {
        let a: Vec<[f32; 2]> = (0..motions.len())
            .map(|k| [30.0 + 37.0 * (k % 4) as f32, 30.0 + 29.0 * (k / 4) as f32])
            .collect();
        let b: Vec<[f32; 2]> = a
            .iter()
            .zip(motions)
            .map(|(p, m)| [p[0] + m[0], p[1] + m[1]])
            .collect();
        let c = crate::vision::test_support::identity_correspondences(motions.len());
        (features(&a), features(&b), c)
    }

    fn steer(motions: &[[f32; 2]], params: &SteeringParams) -> Result<Steering, SteeringRefusal> {
        let (fa, fb, c) = pair(motions);
        let camera = CameraIntrinsics::default();
        estimate(
            &fa,
            &fb,
            &c,
            &CorrespondenceParams::default(),
            &camera,
            params,
        )
    }

    /// A motion of `len` px at `angle` rad, counter-clockwise on screen.
    fn at(angle: f32, len: f32) -> [f32; 2] {
        [len * angle.cos(), -len * angle.sin()]
    }

    #[test]
    fn fewer_vectors_than_the_minimum_are_refused_and_the_minimum_is_enough() {
        let p = SteeringParams::default();
        let shift = [5.0, -2.0];
        assert_eq!(
            steer(&[shift; 2], &p),
            Err(SteeringRefusal::TooFewVectors { vectors: 2, min: 3 })
        );
        let s = steer(&[shift; 3], &p).unwrap();
        assert!(
            (s.dx_px - 5.0).abs() < 1e-5 && (s.dy_px + 2.0).abs() < 1e-5,
            "{s:?}"
        );
        // angle = atan2(−dy, dx): up and to the right on screen.
        assert!((s.angle_rad - 2f32.atan2(5.0)).abs() < 1e-5, "{s:?}");
        assert!((s.magnitude_px - 29f32.sqrt()).abs() < 1e-5);
        assert_eq!((s.confidence, s.inliers.len()), (1.0, 3));
        // The scene moved right: Δex > 0, and up: Δey < 0. The angles' changes differ a little
        // across the image (atan): the median is one of them, near the mean.
        assert!(s.delta_ex_rad > 0.0 && s.delta_ey_rad < 0.0, "{s:?}");
        let near = |m: f32, mean: f32| (m - mean).abs() < 0.05 * mean.abs();
        assert!(near(s.median_delta_ex_rad, s.delta_ex_rad), "{s:?}");
        assert!(near(s.median_delta_ey_rad, s.delta_ey_rad), "{s:?}");
    }

    #[test]
    fn a_dominant_bin_of_exactly_min_confidence_counts_and_ties_go_to_the_lower_bin() {
        let p = SteeringParams::default();
        // Five vectors in five bins (of 25): each bin holds 1/5, exactly min_confidence.
        let angles = [0.1f32, 1.4, 2.7, 4.0, 5.3];
        let motions: Vec<[f32; 2]> = angles.iter().map(|&a| at(a, 5.0)).collect();
        let s = steer(&motions, &p).unwrap();
        assert_eq!(s.confidence, 0.2);
        // The tie goes to the lowest bin, [0, 0.25): only the vector at 0.1 rad is similar.
        assert_eq!(s.inliers.len(), 1, "{s:?}");
        assert!((s.angle_rad - 0.1).abs() < 1e-4, "{s:?}");
        // A sixth bin: 1/6 of the vectors in the fullest, below the minimum.
        let mut six = motions.clone();
        six.push(at(3.3, 5.0));
        match steer(&six, &p) {
            Err(SteeringRefusal::NoDominantAngle { confidence, min }) => {
                assert!((confidence - 1.0 / 6.0).abs() < 1e-6 && min == 0.2)
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn angles_wrap_around_the_circle() {
        let p = SteeringParams::default();
        // Just below and just above the +u axis: bins 24 and 0, similar across the wrap.
        let motions = [at(-0.05, 5.0), at(-0.05, 5.0), at(0.05, 5.0), at(2.0, 5.0)];
        let s = steer(&motions, &p).unwrap();
        assert_eq!(s.confidence, 0.5, "{s:?}");
        assert_eq!(s.inliers.len(), 3, "{s:?}");
        assert!(s.angle_rad.abs() < 0.05 && s.dy_px.abs() < 0.2, "{s:?}");
        // An angle of exactly 0 is in the first bin, not the last: here it breaks the tie
        // between the first (0 and 0.1 rad) and the last (−0.08 rad twice).
        let zero = [at(0.0, 5.0), at(0.1, 5.0), at(-0.08, 5.0), at(-0.08, 5.0)];
        let s = steer(&zero, &p).unwrap();
        assert_eq!((s.confidence, s.inliers.len()), (0.5, 4), "{s:?}");
        // Pointing left, the angles ±π meet in the middle bin's neighbours.
        let left = [at(3.1, 5.0), at(-3.1, 5.0), at(3.12, 5.0)];
        let s = steer(&left, &p).unwrap();
        assert_eq!(s.inliers.len(), 3, "{s:?}");
        assert!((s.dx_px + 5.0).abs() < 0.01, "{s:?}");
    }

    #[test]
    fn the_median_ignores_a_minority_of_far_matches() {
        let mut v = vec![1.4, 1.5, 1.6, 1.5, 20.0, 18.0, 1.4];
        assert_eq!(median(&mut v), Some(1.5));
        assert_eq!(median(&mut [2.0, 4.0]), Some(3.0));
        assert_eq!(median(&mut []), None);
    }
}
