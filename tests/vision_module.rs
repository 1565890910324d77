//! Guards the Table 2.2 vision module as one component: the first frame has nothing to compare
//! with, a frame-less observation is an error, features are computed once and shared, the
//! vanishing points are averaged over the last h and forgotten when the motion changes,
//! unrelated frames are refused, and the RANSAC baseline spans its frames.

#[path = "vision_common/mod.rs"]
mod common;

use std::sync::Arc;

use aibo_nav::vision::{
    Estimate, EstimatorKind, MatcherKind, Motion, VisionError, VisionModule, VisionParams,
};
use common::Image;

const W: usize = 208;
const H: usize = 160;

/// Frames of a forward walk towards `heading`: frame n is the drawing zoomed by 1.03ⁿ about it.
fn walk(seed: u64, heading: (f32, f32), frames: usize) -> Vec<Image> {
    let drawing = common::texture_scaled(W + 60, H + 60, seed, 2);
    (0..frames)
        .map(|n| {
            let z = 1.03f32.powi(n as i32);
            common::render_with(
                &drawing,
                2,
                |u, v| {
                    (
                        heading.0 + (u - heading.0) / z + 30.0,
                        heading.1 + (v - heading.1) / z + 30.0,
                    )
                },
                W,
                H,
            )
        })
        .collect()
}

fn point(e: &Estimate) -> ([f32; 2], [f32; 2]) {
    match e {
        Estimate::Heading {
            point, averaged, ..
        } => (*point, *averaged),
        other => panic!("no heading: {other:?}"),
    }
}

#[test]
fn the_first_frame_has_nothing_to_compare_with() {
    let frames = walk(1, (110.0, 75.0), 1);
    let mut m = VisionModule::new(VisionParams::default()).unwrap();
    let step = m
        .step(&common::observation(0, &frames[0]), Motion::Forward)
        .unwrap();
    assert!(step.pair.is_none());
    assert_eq!(step.estimate, Estimate::NotRequested);
    assert!(!step.frame.features.is_empty());
}

#[test]
fn an_observation_without_a_frame_is_an_error() {
    let mut m = VisionModule::new(VisionParams::default()).unwrap();
    let mut obs = common::observation(7, &walk(1, (110.0, 75.0), 1)[0]);
    obs.image = None;
    assert_eq!(
        m.step(&obs, Motion::None).unwrap_err(),
        VisionError::NoImage { frame: 7 }
    );
}

#[test]
fn cell_and_bin_sizes_that_are_not_positive_are_refused() {
    for bad in [0.0, -40.0, f32::NAN] {
        let mut p = VisionParams::default();
        p.vanishing_point.precision_px = bad;
        assert!(
            matches!(
                VisionModule::new(p).unwrap_err(),
                VisionError::NotPositive {
                    name: "vanishing_point.precision_px",
                    ..
                }
            ),
            "{bad}"
        );
        let mut p = VisionParams::default();
        p.steering.precision_rad = bad;
        assert!(
            matches!(
                VisionModule::new(p).unwrap_err(),
                VisionError::NotPositive {
                    name: "steering.precision_rad",
                    ..
                }
            ),
            "{bad}"
        );
    }
}

#[test]
fn features_are_computed_once_and_shared() {
    let frames = walk(2, (90.0, 85.0), 2);
    let mut m = VisionModule::new(VisionParams::default()).unwrap();
    let first = m
        .step(&common::observation(0, &frames[0]), Motion::None)
        .unwrap();
    // The module keeps the very same features for the next pair.
    assert!(Arc::strong_count(&first.frame) >= 2);
    let second = m
        .step(&common::observation(1, &frames[1]), Motion::None)
        .unwrap();
    let pair = second.pair.unwrap();
    assert_eq!((pair.frame_a, pair.frame_b), (0, 1));
    assert_eq!(
        pair.keypoints,
        [first.frame.features.len(), second.frame.features.len()]
    );
    // With motion none there is no refinement: the inliers are the correspondences.
    assert_eq!(pair.inliers, pair.correspondences);
    assert_eq!(second.estimate, Estimate::NotRequested);
    assert!(
        pair.correspondence_ratio > 0.5,
        "{}",
        pair.correspondence_ratio
    );
}

#[test]
fn vanishing_points_are_averaged_over_h_and_forgotten_when_the_motion_changes() {
    let heading = (120.0, 70.0);
    let frames = walk(3, heading, 5);
    let params = VisionParams::default();
    let h = params.vanishing_point.history_len;
    assert!(h >= 3);
    let mut m = VisionModule::new(params).unwrap();
    m.step(&common::observation(0, &frames[0]), Motion::Forward)
        .unwrap();
    let mut points = Vec::new();
    for (n, f) in frames.iter().enumerate().skip(1).take(3) {
        let step = m
            .step(&common::observation(n as u32, f), Motion::Forward)
            .unwrap();
        let (p, avg) = point(&step.estimate);
        points.push(p);
        let mean = [
            points.iter().map(|p| p[0]).sum::<f32>() / points.len() as f32,
            points.iter().map(|p| p[1]).sum::<f32>() / points.len() as f32,
        ];
        assert!((avg[0] - mean[0]).abs() < 1e-3 && (avg[1] - mean[1]).abs() < 1e-3);
        assert!((p[0] - heading.0).hypot(p[1] - heading.1) < 4.0, "{p:?}");
        if let Estimate::Heading { ex_rad, .. } = step.estimate {
            assert!((ex_rad - ((avg[0] - 104.0) / 191.9).atan()).abs() < 1e-3);
        }
    }
    // A turn in between: the next forward pair starts a new average.
    m.step(&common::observation(10, &frames[3]), Motion::Turn)
        .unwrap();
    let step = m
        .step(&common::observation(11, &frames[4]), Motion::Forward)
        .unwrap();
    let (p, avg) = point(&step.estimate);
    assert_eq!(p, avg);
}

#[test]
fn unrelated_frames_are_refused() {
    let a = &walk(4, (100.0, 80.0), 1)[0];
    let b = &walk(5, (100.0, 80.0), 1)[0];
    for estimator in [EstimatorKind::Thesis, EstimatorKind::Ransac] {
        let mut m = VisionModule::new(VisionParams {
            estimator,
            ..Default::default()
        })
        .unwrap();
        m.step(&common::observation(0, a), Motion::Forward).unwrap();
        let step = m.step(&common::observation(1, b), Motion::Forward).unwrap();
        let pair = step.pair.unwrap();
        println!(
            "{estimator:?}: {} correspondences, {} inliers, {:?}",
            pair.correspondences.len(),
            pair.inliers.len(),
            step.estimate
        );
        assert!(
            matches!(step.estimate, Estimate::Refused(_)),
            "{estimator:?}: {:?}",
            step.estimate
        );
        assert!(pair.inliers.is_empty(), "a refused pair has no final set");
    }
    let mut m = VisionModule::new(VisionParams::default()).unwrap();
    m.step(&common::observation(0, a), Motion::Turn).unwrap();
    let step = m.step(&common::observation(1, b), Motion::Turn).unwrap();
    assert!(
        matches!(step.estimate, Estimate::Refused(_)),
        "{:?}",
        step.estimate
    );
}

#[test]
fn the_ransac_baseline_spans_its_frames() {
    let heading = (80.0, 90.0);
    let frames = walk(6, heading, 6);
    let mut params = VisionParams {
        estimator: EstimatorKind::Ransac,
        ..Default::default()
    };
    params.ransac.baseline_frames = 3;
    let mut m = VisionModule::new(params).unwrap();
    for (n, f) in frames.iter().enumerate() {
        let step = m
            .step(&common::observation(n as u32, f), Motion::Forward)
            .unwrap();
        if let Some(pair) = step.pair {
            // A is the oldest kept frame: up to three frames back.
            assert_eq!(pair.frame_a, n.saturating_sub(3) as u32);
            let (p, _) = point(&step.estimate);
            assert!(
                (p[0] - heading.0).hypot(p[1] - heading.1) < 3.0,
                "frame {n}: {p:?}"
            );
        }
    }
}

#[test]
fn both_matchers_agree_on_a_frame_pair() {
    let frames = walk(7, (100.0, 80.0), 2);
    let mut out = Vec::new();
    for matcher in [MatcherKind::KdTree, MatcherKind::Exhaustive] {
        let mut m = VisionModule::new(VisionParams {
            matcher,
            ..Default::default()
        })
        .unwrap();
        m.step(&common::observation(0, &frames[0]), Motion::None)
            .unwrap();
        let step = m
            .step(&common::observation(1, &frames[1]), Motion::None)
            .unwrap();
        let pair = step.pair.unwrap();
        assert_eq!(pair.search.is_some(), matcher == MatcherKind::KdTree);
        out.push(pair.correspondences);
    }
    // 250 leaves cover a whole frame's tree: the KD-tree search is exact here.
    assert_eq!(out[0], out[1]);
}

#[test]
fn a_spatial_window_limits_the_matches_to_nearby_keypoints() {
    let frames = walk(8, (100.0, 80.0), 2);
    let mut params = VisionParams::default();
    params.correspondence.window_px = Some(20.0);
    let mut m = VisionModule::new(params).unwrap();
    let a = m
        .step(&common::observation(0, &frames[0]), Motion::None)
        .unwrap();
    let b = m
        .step(&common::observation(1, &frames[1]), Motion::None)
        .unwrap();
    let pair = b.pair.unwrap();
    assert!(!pair.correspondences.is_empty());
    for c in &pair.correspondences {
        let ka = &a.frame.features.keypoints[c.a as usize];
        let kb = &b.frame.features.keypoints[c.b as usize];
        assert!((ka.x - kb.x).abs() <= 10.0 && (ka.y - kb.y).abs() <= 10.0);
    }
}
