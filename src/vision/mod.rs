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
