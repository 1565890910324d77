//! The turn's per-pair image motion, robustly: the median of the features' angle changes over
//! the steering's inliers, where Table 3.3 takes their mean.
//!
//! Table 3.3 re-matches the correspondences whose motion has an angle *similar* to the dominant
//! one, inside a window of maxDistance: the magnitude is not checked. On a repetitive texture
//! (the stripes of a poster a few centimetres away) a keypoint then also matches the next
//! stripe in the direction of motion, 10–20 px away where the true motion is 1.5 px, and a
//! handful of those raised the mean by 70 % in a pair measured against the renderer's depth
//! (README, "Closed-loop control"). The median of the same inliers is the true motion there.
//!
//! ```text
//!   inliers (a, b) of the pair ─▶ Δex_i = atan((u_b − cx)/fx) − atan((u_a − cx)/fx)
//!                               ─▶ Δex = median_i Δex_i, Δey likewise
//! ```

use crate::vision::{CameraIntrinsics, Correspondence, FrameFeatures};

/// The medians (Δex, Δey) in radians of the inliers' angle changes from `a` (the older frame)
/// to `b`; `None` without inliers or when an index is out of range.
pub fn median_increments(
    a: &FrameFeatures,
    b: &FrameFeatures,
    inliers: &[Correspondence],
    camera: &CameraIntrinsics,
) -> Option<(f32, f32)> {
    let (ka, kb) = (&a.features.keypoints, &b.features.keypoints);
    let mut dex = Vec::with_capacity(inliers.len());
    let mut dey = Vec::with_capacity(inliers.len());
    for c in inliers {
        let (pa, pb) = (ka.get(c.a as usize)?, kb.get(c.b as usize)?);
        dex.push(camera.ex_rad(pb.x) - camera.ex_rad(pa.x));
        dey.push(camera.ey_rad(pb.y) - camera.ey_rad(pa.y));
    }
    Some((median(&mut dex)?, median(&mut dey)?))
}

/// The median (the mean of the two middle values for an even count).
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

    #[test]
    fn the_median_ignores_a_minority_of_far_matches() {
        let mut v = vec![1.4, 1.5, 1.6, 1.5, 20.0, 18.0, 1.4];
        assert_eq!(median(&mut v), Some(1.5));
        assert_eq!(median(&mut [2.0, 4.0]), Some(3.0));
        assert_eq!(median(&mut []), None);
    }
}
