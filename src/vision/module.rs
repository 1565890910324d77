//! The vision module of Table 2.2 as one component.
//!
//! Given the current observation (frame and sensors) and the current motion (the action being
//! carried out), and keeping the previous frames' features, one [`VisionModule::step`]:
//!
//! ```text
//!  1. V_t: SURF of the frame, once (shared: the state's Bag of Words reads the same features)
//!  2. M_t: matching of V_t against V_(t−1) (exhaustive, or the thesis's KD-tree), ratio test,
//!     mutual check
//!  3. turning:          Table 3.3 ─▶ steering, increments Δex, Δey     (the controller adds them)
//!     forward/backward: Table 3.1 ─▶ vanishing point ─▶ average of the last h ─▶ ex, ey
//!                       or the derotated RANSAC focus over `baseline_frames` ─▶ ex, ey
//!     none:             matching only
//! ```
//!
//! Outputs are per pair: the module accumulates nothing for the controller (the turn
//! increments are the controller's to add). The history of vanishing points is cleared when the
//! motion changes, so that points from before a turn do not bias the average after it.
//!
//! Wall-clock timings of the phases are reported apart from the results ([`PhaseTimings`]);
//! no result depends on them.

use std::collections::VecDeque;
use std::sync::Arc;
use std::time::Instant;

use nalgebra::Rotation3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::robot::{GrayFrame, Observation};

use super::camera::CameraIntrinsics;
use super::correspondence::{
    Correspondence, CorrespondenceParams, WindowPairs, correspondence_ratio, correspondences,
};
use super::derotation::{Derotation, GravityFilter};
use super::kdtree::{
    KdTree, KdTreeParams, SearchScratch, SearchStats, build_group_trees,
    nearest_two_both_ways_trees,
};
use super::matching::{DescriptorGroups, NearestTwo, nearest_two_both_ways_grouped};
use super::ransac::{Flow, RansacParams, RansacRefusal, estimate_focus};
use super::steering::{self, Steering, SteeringParams, SteeringRefusal};
use super::surf::{Features, Surf, SurfParams, SurfParamsError};
use super::vanishing_point::{
    self, VanishingPointHistory, VanishingPointParams, VanishingPointRefusal, WalkDirection,
};

/// The motion being carried out (Table 2.2's u_k, with "none" for standing still).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Motion {
    /// Walking forward: vanishing point.
    Forward,
    /// Walking backward: vanishing point (base points at A).
    Backward,
    /// Turning left or right: steering angle.
    Turn,
    /// No estimate, matching only.
    None,
}

/// Which nearest-neighbour search matches descriptors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MatcherKind {
    /// Best-bin-first KD-tree (the thesis's choice, §3.2).
    KdTree,
    /// Exhaustive search.
    Exhaustive,
}

/// Which estimator gives the heading when walking.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EstimatorKind {
    /// Table 3.1 with the average of Table 2.2.
    Thesis,
    /// The derotated RANSAC focus of expansion over a multi-frame baseline.
    Ransac,
}

/// Everything the module is configured by.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VisionParams {
    /// SURF (default: the thesis's OpenCV setting).
    pub surf: SurfParams,
    /// Matcher (default: exhaustive). The thesis chose its KD-tree for speed (§3.2, §4.1); here,
    /// at a frame's few hundred 128-value descriptors, exhaustive search is exact and several
    /// times faster than the best-bin-first tree at the thesis's 250 leaves (README,
    /// benchmarks), so it is the default; `MatcherKind::KdTree` gives the thesis's matcher.
    pub matcher: MatcherKind,
    /// KD-tree parameters (default: 250 leaves, 5 neighbours).
    pub kdtree: KdTreeParams,
    /// Ratio test, mutual check, optional window.
    pub correspondence: CorrespondenceParams,
    /// Table 3.1 and the averaging.
    pub vanishing_point: VanishingPointParams,
    /// Table 3.3.
    pub steering: SteeringParams,
    /// The RANSAC baseline.
    pub ransac: RansacParams,
    /// Heading estimator when walking (default: the thesis's).
    pub estimator: EstimatorKind,
    /// Intrinsics of the camera (default: the ERS-7's).
    pub camera: CameraIntrinsics,
    /// Derotate the RANSAC flow with the measured rotation (default: true).
    pub derotate: bool,
    /// Accelerometer readings averaged for the attitude (default: 20 frames, one gait period
    /// of the stock trot; 1 reads each frame alone; see `vision::derotation`).
    pub gravity_window_frames: usize,
    /// Seed of the RANSAC stream (default: 0).
    pub seed: u64,
}

impl Default for VisionParams {
    fn default() -> Self {
        Self {
            surf: SurfParams::default(),
            matcher: MatcherKind::Exhaustive,
            kdtree: KdTreeParams::default(),
            correspondence: CorrespondenceParams::default(),
            vanishing_point: VanishingPointParams::default(),
            steering: SteeringParams::default(),
            ransac: RansacParams::default(),
            estimator: EstimatorKind::Thesis,
            camera: CameraIntrinsics::default(),
            derotate: true,
            gravity_window_frames: 20,
            seed: 0,
        }
    }
}

/// Why the module could not process an observation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VisionError {
    /// The observation carries no camera frame.
    #[error("observation {frame} carries no camera frame")]
    NoImage {
        /// Frame number of the observation.
        frame: u32,
    },
    /// The SURF parameters cannot work.
    #[error(transparent)]
    Surf(#[from] SurfParamsError),
    /// A cell or bin size of the estimators is not a positive number.
    #[error("vision parameter {name} must be a positive number, got {value}")]
    NotPositive {
        /// The parameter, e.g. `vanishing_point.precision_px`.
        name: &'static str,
        /// Its value.
        value: f32,
    },
}

/// One frame's features, computed once and shared by every consumer.
#[derive(Debug)]
pub struct FrameFeatures {
    /// Frame number of the observation.
    pub frame: u32,
    /// SURF keypoints and descriptors.
    pub features: Features,
    /// The descriptors in their matching groups (by the sign of the Laplacian, or one).
    pub groups: DescriptorGroups,
    /// A KD-tree over each group (built when the matcher is the KD-tree).
    pub trees: Vec<KdTree>,
    /// The camera's measured attitude (level, yaw-free frame).
    pub attitude: Rotation3<f32>,
}

/// Wall-clock time of each phase (seconds); not part of any result.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PhaseTimings {
    /// SURF and the tree of the current frame.
    pub surf_s: f64,
    /// Matching and correspondences.
    pub match_s: f64,
    /// Refinement and estimation.
    pub refine_s: f64,
}

impl PhaseTimings {
    /// The sum of the phases.
    pub fn total_s(&self) -> f64 {
        self.surf_s + self.match_s + self.refine_s
    }
}

/// What the matching of a pair of frames gave.
#[derive(Debug, Clone, PartialEq)]
pub struct PairReport {
    /// Frame number of A (the older frame of the pair).
    pub frame_a: u32,
    /// Frame number of B (the current frame).
    pub frame_b: u32,
    /// Keypoints in A and in B.
    pub keypoints: [usize; 2],
    /// Raw nearest-neighbour matches (every keypoint of A that has a neighbour in B).
    pub raw_matches: usize,
    /// Correspondences after the ratio test and the mutual check.
    pub correspondences: Vec<Correspondence>,
    /// Correspondences ÷ keypoints of the image with fewer (thesis §4).
    pub correspondence_ratio: f64,
    /// The final set after refinement: the correspondences themselves with motion none (no
    /// refinement), empty when the estimator refused the pair.
    pub inliers: Vec<Correspondence>,
    /// What the KD-tree searches cost (`None` for exhaustive search).
    pub search: Option<SearchStats>,
}

/// The estimate of a step.
#[derive(Debug, Clone, PartialEq)]
pub enum Estimate {
    /// Nothing asked (motion none) or nothing to compare with (the first frame).
    NotRequested,
    /// Walking: the vanishing point (or focus of expansion) and the errors from the average
    /// (Table 2.2 3(d)–(f)); these are errors, not increments.
    Heading {
        /// This pair's point, in A's pixels.
        point: [f32; 2],
        /// The average of the last h points (the point itself for RANSAC).
        averaged: [f32; 2],
        /// ex = atan((averaged_x − cx)/fx) (radians).
        ex_rad: f32,
        /// ey = atan((averaged_y − cy)/fy) (radians).
        ey_rad: f32,
    },
    /// Turning: the steering estimate and its increments Δex, Δey (Table 2.2 3(b)–(c)), for the
    /// controller to accumulate.
    Steering(Steering),
    /// The estimator refused this pair; the controller keeps its previous errors.
    Refused(Refusal),
}

/// Why an estimator gave nothing for a pair (its own refusal, kept typed).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum Refusal {
    /// Table 3.1's vanishing point.
    #[error(transparent)]
    VanishingPoint(#[from] VanishingPointRefusal),
    /// Table 3.3's steering angle.
    #[error(transparent)]
    Steering(#[from] SteeringRefusal),
    /// The RANSAC focus of expansion.
    #[error(transparent)]
    Ransac(#[from] RansacRefusal),
}

impl Estimate {
    /// The increments (turning) or errors (walking) of ex and ey, `None` when refused or not
    /// requested.
    pub fn errors_rad(&self) -> Option<(f32, f32)> {
        match self {
            Estimate::Heading { ex_rad, ey_rad, .. } => Some((*ex_rad, *ey_rad)),
            Estimate::Steering(s) => Some((s.delta_ex_rad, s.delta_ey_rad)),
            _ => None,
        }
    }
}

/// The result of one step.
#[derive(Debug, Clone)]
pub struct VisionStep {
    /// The current frame's features (for the state).
    pub frame: Arc<FrameFeatures>,
    /// The pair that was matched (`None` on the first frame).
    pub pair: Option<PairReport>,
    /// The estimate.
    pub estimate: Estimate,
    /// Wall-clock timings.
    pub timing: PhaseTimings,
}

/// The vision module: SURF, matching, and the estimators, with the state of Table 2.2 (the
/// previous frames' features and the last h vanishing points).
#[derive(Debug)]
pub struct VisionModule {
    params: VisionParams,
    surf: Surf,
    scratch: SearchScratch,
    /// The last frames, oldest first (as many as the RANSAC baseline needs).
    history: VecDeque<Arc<FrameFeatures>>,
    vanishing_points: VanishingPointHistory,
    gravity: GravityFilter,
    last_motion: Motion,
    rng: ChaCha8Rng,
}

impl VisionModule {
    /// A module with these parameters.
    pub fn new(params: VisionParams) -> Result<Self, VisionError> {
        let surf = Surf::new(params.surf.clone())?;
        for (name, value) in [
            (
                "vanishing_point.precision_px",
                params.vanishing_point.precision_px,
            ),
            ("steering.precision_rad", params.steering.precision_rad),
        ] {
            // Written so that NaN fails too.
            if !(value > 0.0 && value.is_finite()) {
                return Err(VisionError::NotPositive { name, value });
            }
        }
        // A named sub-stream of the seed for the RANSAC draws.
        let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
        rng.set_stream(0x5641_4e49_5348_494e); // "VANISHIN"
        Ok(Self {
            vanishing_points: VanishingPointHistory::new(params.vanishing_point.history_len),
            gravity: GravityFilter::new(params.gravity_window_frames),
            params,
            surf,
            scratch: SearchScratch::default(),
            history: VecDeque::new(),
            last_motion: Motion::None,
            rng,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &VisionParams {
        &self.params
    }

    /// Forgets the previous frames and vanishing points.
    pub fn reset(&mut self) {
        self.history.clear();
        self.vanishing_points.clear();
        self.gravity.clear();
        self.last_motion = Motion::None;
    }

    /// Extracts the features of a frame (and its tree, for the KD-tree matcher).
    pub fn extract(
        &mut self,
        frame_number: u32,
        image: &GrayFrame,
        attitude: Rotation3<f32>,
    ) -> FrameFeatures {
        let features = self.surf.extract(image);
        let groups =
            DescriptorGroups::new(&features, self.params.correspondence.same_laplacian_sign);
        let dim = features.descriptor_len.max(1);
        let trees = if self.params.matcher == MatcherKind::KdTree {
            build_group_trees(&groups, dim, self.params.kdtree.leaf_size)
        } else {
            Vec::new()
        };
        FrameFeatures {
            frame: frame_number,
            features,
            groups,
            trees,
            attitude,
        }
    }

    /// One step of Table 2.2 on the current observation.
    pub fn step(
        &mut self,
        observation: &Observation,
        motion: Motion,
    ) -> Result<VisionStep, VisionError> {
        let image = observation.image.as_ref().ok_or(VisionError::NoImage {
            frame: observation.frame,
        })?;
        let t0 = Instant::now();
        let attitude = self.gravity.attitude(observation);
        let current = Arc::new(self.extract(observation.frame, image, attitude));
        let mut timing = PhaseTimings {
            surf_s: t0.elapsed().as_secs_f64(),
            ..Default::default()
        };
        if motion != self.last_motion {
            self.vanishing_points.clear();
            self.last_motion = motion;
        }
        let use_baseline = self.params.estimator == EstimatorKind::Ransac
            && matches!(motion, Motion::Forward | Motion::Backward);
        let previous = if use_baseline {
            self.history.front().cloned()
        } else {
            self.history.back().cloned()
        };
        let (pair, estimate) = match previous {
            Some(a) => {
                let (pair, estimate) = self.compare(&a, &current, motion, &mut timing);
                (Some(pair), estimate)
            }
            None => (None, Estimate::NotRequested),
        };
        // The thesis's estimator compares consecutive frames: only the RANSAC baseline needs
        // older ones (each frame holds its descriptors twice and its trees).
        let keep = match self.params.estimator {
            EstimatorKind::Ransac => self.params.ransac.baseline_frames.max(1),
            EstimatorKind::Thesis => 1,
        };
        self.history.push_back(current.clone());
        while self.history.len() > keep {
            self.history.pop_front();
        }
        Ok(VisionStep {
            frame: current,
            pair,
            estimate,
            timing,
        })
    }

    /// Matches frame `a` (older) against `b` (newer) and runs the estimator of `motion`,
    /// updating the vanishing-point history when walking with the thesis's estimator.
    pub fn compare(
        &mut self,
        a: &FrameFeatures,
        b: &FrameFeatures,
        motion: Motion,
        timing: &mut PhaseTimings,
    ) -> (PairReport, Estimate) {
        let t0 = Instant::now();
        let (fa, fb) = (&a.features, &b.features);
        let (corrs, raw, search) = self.correspond(a, b);
        let t1 = Instant::now();
        timing.match_s += (t1 - t0).as_secs_f64();
        let mut pair = PairReport {
            frame_a: a.frame,
            frame_b: b.frame,
            keypoints: [fa.len(), fb.len()],
            raw_matches: raw,
            correspondence_ratio: correspondence_ratio(corrs.len(), fa.len(), fb.len()),
            inliers: corrs.clone(),
            correspondences: corrs,
            search,
        };
        let camera = self.params.camera;
        let estimate = match motion {
            Motion::None => Estimate::NotRequested,
            Motion::Turn => {
                match steering::estimate(
                    fa,
                    fb,
                    &pair.correspondences,
                    &self.params.correspondence,
                    &camera,
                    &self.params.steering,
                ) {
                    Ok(s) => {
                        pair.inliers = s.inliers.clone();
                        Estimate::Steering(s)
                    }
                    Err(e) => Estimate::Refused(e.into()),
                }
            }
            Motion::Forward | Motion::Backward => {
                let direction = if motion == Motion::Forward {
                    WalkDirection::Forward
                } else {
                    WalkDirection::Backward
                };
                match self.params.estimator {
                    EstimatorKind::Thesis => self.thesis_heading(a, b, direction, &mut pair),
                    EstimatorKind::Ransac => self.ransac_heading(a, b, direction, &mut pair),
                }
            }
        };
        if matches!(estimate, Estimate::Refused(_)) {
            pair.inliers.clear();
        }
        timing.refine_s += t1.elapsed().as_secs_f64();
        (pair, estimate)
    }

    /// Raw matching and the correspondence tests.
    fn correspond(
        &mut self,
        a: &FrameFeatures,
        b: &FrameFeatures,
    ) -> (Vec<Correspondence>, usize, Option<SearchStats>) {
        let (fa, fb) = (&a.features, &b.features);
        let params = &self.params.correspondence;
        if fa.is_empty() || fb.is_empty() {
            return (Vec::new(), 0, None);
        }
        if let Some(side) = params.window_px {
            let window = WindowPairs::new(fa, fb, side, params.same_laplacian_sign);
            let corrs = window.correspond(params, |_, _| true);
            let raw = (0..fa.len()).filter(|&i| window.has_candidates(i)).count();
            return (corrs, raw, None);
        }
        let dim = fa.descriptor_len.max(1);
        let use_trees = self.params.matcher == MatcherKind::KdTree
            && a.trees.len() == a.groups.groups.len()
            && b.trees.len() == b.groups.groups.len();
        let (a_to_b, b_to_a, stats): (Vec<NearestTwo>, Vec<NearestTwo>, Option<SearchStats>) =
            if use_trees {
                let (ab, ba, stats) = nearest_two_both_ways_trees(
                    &a.groups,
                    &b.groups,
                    &a.trees,
                    &b.trees,
                    &self.params.kdtree,
                    &mut self.scratch,
                );
                (ab, ba, Some(stats))
            } else {
                let (ab, ba) = nearest_two_both_ways_grouped(&a.groups, &b.groups, dim);
                (ab, ba, None)
            };
        let raw = a_to_b.iter().filter(|n| n.is_some()).count();
        (correspondences(&a_to_b, &b_to_a, params), raw, stats)
    }

    fn thesis_heading(
        &mut self,
        a: &FrameFeatures,
        b: &FrameFeatures,
        direction: WalkDirection,
        pair: &mut PairReport,
    ) -> Estimate {
        let (fa, fb) = (&a.features, &b.features);
        match vanishing_point::estimate(
            fa,
            fb,
            &pair.correspondences,
            direction,
            &self.params.correspondence,
            &self.params.vanishing_point,
        ) {
            Ok(vp) => {
                self.vanishing_points.push(vp.point);
                let averaged = self.vanishing_points.average().unwrap_or(vp.point);
                pair.inliers = vp.inliers;
                let camera = &self.params.camera;
                Estimate::Heading {
                    point: vp.point,
                    averaged,
                    ex_rad: camera.ex_rad(averaged[0]),
                    ey_rad: camera.ey_rad(averaged[1]),
                }
            }
            Err(e) => Estimate::Refused(e.into()),
        }
    }

    fn ransac_heading(
        &mut self,
        a: &FrameFeatures,
        b: &FrameFeatures,
        direction: WalkDirection,
        pair: &mut PairReport,
    ) -> Estimate {
        let camera = self.params.camera;
        let derotation = if self.params.derotate {
            Derotation::between(&a.attitude, &b.attitude)
        } else {
            Derotation::identity()
        };
        let flows: Vec<Flow> = pair
            .correspondences
            .iter()
            .filter_map(|c| {
                let ka = &a.features.keypoints[c.a as usize];
                let kb = &b.features.keypoints[c.b as usize];
                derotation.apply(&camera, [kb.x, kb.y]).map(|pb| Flow {
                    a: [ka.x, ka.y],
                    b: pb,
                    correspondence: *c,
                })
            })
            .collect();
        match estimate_focus(&flows, direction, &self.params.ransac, &mut self.rng) {
            Ok(focus) => {
                pair.inliers = focus
                    .inliers
                    .iter()
                    .map(|&i| flows[i].correspondence)
                    .collect();
                Estimate::Heading {
                    point: focus.point,
                    averaged: focus.point,
                    ex_rad: camera.ex_rad(focus.point[0]),
                    ey_rad: camera.ey_rad(focus.point[1]),
                }
            }
            Err(e) => Estimate::Refused(e.into()),
        }
    }
}
