//! Vision: SURF, matching, motion vectors, vanishing point and steering angle (thesis §2.2,
//! §2.4 and §3.2; Tables 2.2, 3.1, 3.3).
//!
//! ```text
//!  GrayFrame ─▶ surf ─▶ Features ─┬─▶ kdtree | matching ─▶ correspondence ─▶ motion
//!                                 │       ─▶ vanishing_point (Table 3.1) | ransac (derotated)
//!                                 │       ─▶ steering (Table 3.3)
//!                                 └─▶ the state (Bag of Words)
//!  module: the Table 2.2 step, all of the above as one component
//! ```
//!
//! Depends only on [`crate::robot`] types and external crates (CONVENTIONS.md, "Module
//! layering"). A is the previous frame, B the current one; pixel centres at (i + 0.5, j + 0.5);
//! angles in image coordinates are counter-clockwise on screen, atan2(−dv, du).

mod camera;
mod correspondence;
mod derotation;
mod dot;
mod kdtree;
mod matching;
mod module;
mod motion;
mod ransac;
mod steering;
mod surf;
mod vanishing_point;

pub use camera::CameraIntrinsics;
pub use correspondence::{
    Correspondence, CorrespondenceParams, WindowPairs, correspondence_ratio, correspondences,
    passes_ratio,
};
pub use derotation::{Derotation, body_from_camera_rotation, level_from_camera};
pub use kdtree::{
    KdTree, KdTreeParams, Neighbour, SearchScratch, SearchStats, build_group_trees,
    nearest_two_both_ways_trees,
};
pub use matching::{
    DescriptorGroup, DescriptorGroups, NearestTwo, nearest_one, nearest_two, nearest_two_both_ways,
    nearest_two_both_ways_grouped, scatter, squared_distance,
};
pub use module::{
    Estimate, EstimatorKind, FrameFeatures, MatcherKind, Motion, PairReport, PhaseTimings, Refusal,
    VisionError, VisionModule, VisionParams, VisionStep,
};
pub use motion::{BasePoints, MotionVector, motion_vectors};
pub use ransac::{Flow, FocusOfExpansion, RansacParams, RansacRefusal, estimate_focus};
pub use steering::{Steering, SteeringParams, SteeringRefusal, estimate as estimate_steering};
pub use surf::{
    Features, IntegralImage, Keypoint, Surf, SurfParams, SurfParamsError, fast_atan2, filter_size,
};
pub use vanishing_point::{
    Hypothesis, VanishingPoint, VanishingPointHistory, VanishingPointParams, VanishingPointRefusal,
    WalkDirection, estimate as estimate_vanishing_point, hypotheses, intersections,
};

/// Synthetic features for the vision modules' unit tests.
#[cfg(test)]
pub(crate) mod test_support {
    use super::{Correspondence, Features, Keypoint};

    /// The correspondences k ↔ k of `n` keypoints (exact matches, distance 0).
    pub(crate) fn identity_correspondences(n: usize) -> Vec<Correspondence> {
        (0..n as u32)
            .map(|k| Correspondence {
                a: k,
                b: k,
                dist2: 0.0,
            })
            .collect()
    }

    /// Keypoints at `points` with the given signs of the Laplacian, in a 208×160 frame, each
    /// with its own unit-vector descriptor (so k matches k only).
    pub(crate) fn features(points: &[([f32; 2], i8)]) -> Features {
        let n = points.len();
        assert!(n <= 64, "one unit descriptor per keypoint");
        let mut descriptors = vec![0.0; n * 64];
        for k in 0..n {
            descriptors[k * 64 + k] = 1.0;
        }
        Features {
            width: 208,
            height: 160,
            keypoints: points
                .iter()
                .map(|&([x, y], laplacian_sign)| Keypoint {
                    x,
                    y,
                    scale: 2.0,
                    orientation_rad: 0.0,
                    response: 1.0,
                    laplacian_sign,
                    octave: 0,
                })
                .collect(),
            descriptors,
            descriptor_len: 64,
        }
    }
}
