//! Guards the heading estimators in simulation: walking straight down the T-maze's stem with
//! the noise off (the gait's bob, sway and roll stay), against the true horizontal direction of
//! the camera's displacement over each estimator's own window of frames (in its first frame),
//! the derotated RANSAC focus over its 20-frame baseline has a median error ≤ 2° and the thesis's
//! vanishing point averaged over h pairs ≤ 5°. With the default noise both are reported.

use std::collections::VecDeque;
use std::path::Path;

use aibo_nav::experiments::ground_truth::true_heading_rad;
use aibo_nav::experiments::sim_run::{SimFrame, intrinsics, record, rendering_robot};
use aibo_nav::robot::WalkCommand;
use aibo_nav::vision::{Estimate, EstimatorKind, Motion, VisionModule, VisionParams};
use aibo_nav::world::World;

const FRAMES: usize = 240;
const WARM_UP: usize = 30;
/// The thesis's estimator runs at 10 Hz, on every third frame.
const THESIS_STRIDE: usize = 3;

fn walk(noise: bool) -> (Vec<SimFrame>, VisionParams) {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut world = World::load(repo.join("worlds/tmaze.ron")).unwrap();
    if !noise {
        world = world.without_noise();
    }
    let mut robot = rendering_robot(&world, &repo.join("worlds"), 0).unwrap();
    let frames = record(&mut robot, FRAMES, false, |_| {
        WalkCommand::new(1.0, 0.0, 0.0)
    })
    .unwrap();
    let params = VisionParams {
        camera: intrinsics(&world),
        ..Default::default()
    };
    (frames, params)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// Median errors (degrees) of the RANSAC and the averaged thesis estimates, and their counts.
fn errors(frames: &[SimFrame], params: &VisionParams) -> ((f64, usize), (f64, usize)) {
    let mut ransac = VisionModule::new(VisionParams {
        estimator: EstimatorKind::Ransac,
        ..params.clone()
    })
    .unwrap();
    let baseline = params.ransac.baseline_frames;
    assert!(baseline >= 10);
    let mut e_ransac = Vec::new();
    for (k, f) in frames.iter().enumerate().skip(WARM_UP) {
        let step = ransac.step(&f.observation, Motion::Forward).unwrap();
        if let (Estimate::Heading { ex_rad, .. }, Some(pair)) = (&step.estimate, &step.pair) {
            let a = pair.frame_a as usize;
            if k - a == baseline {
                let truth = true_heading_rad(&frames[a].world_from_camera, &f.world_from_camera);
                e_ransac.push((f64::from(*ex_rad) - truth).abs().to_degrees());
            }
        }
    }
    let mut thesis = VisionModule::new(params.clone()).unwrap();
    let h = params.vanishing_point.history_len;
    // First frames of the pairs whose points are in the average.
    let mut starts: VecDeque<usize> = VecDeque::new();
    let mut e_thesis = Vec::new();
    let mut previous = None;
    for (k, f) in frames
        .iter()
        .enumerate()
        .skip(WARM_UP)
        .step_by(THESIS_STRIDE)
    {
        let step = thesis.step(&f.observation, Motion::Forward).unwrap();
        if let Some(a) = previous {
            if let Estimate::Heading { .. } = step.estimate {
                starts.push_back(a);
                while starts.len() > h {
                    starts.pop_front();
                }
            }
            // A full average: from the first frame of the oldest pair averaged.
            if let (Estimate::Heading { ex_rad, .. }, true) = (&step.estimate, starts.len() == h) {
                let truth =
                    true_heading_rad(&frames[starts[0]].world_from_camera, &f.world_from_camera);
                e_thesis.push((f64::from(*ex_rad) - truth).abs().to_degrees());
            }
        }
        previous = Some(k);
    }
    (
        (median(e_ransac.clone()), e_ransac.len()),
        (median(e_thesis.clone()), e_thesis.len()),
    )
}

#[test]
fn walking_down_the_stem_both_estimators_find_the_heading() {
    let (frames, params) = walk(false);
    let ((ransac, nr), (thesis, nt)) = errors(&frames, &params);
    println!(
        "no noise: derotated RANSAC over {} frames: median {ransac:.2}° ({nr} estimates); thesis \
         averaged over {} pairs: median {thesis:.2}° ({nt} estimates)",
        params.ransac.baseline_frames, params.vanishing_point.history_len
    );
    assert!(nr >= 100 && nt >= 30, "too few estimates: {nr}, {nt}");
    assert!(ransac <= 2.0, "RANSAC median error {ransac}°");
    assert!(thesis <= 5.0, "thesis median error {thesis}°");

    let (frames, params) = walk(true);
    let ((ransac, nr), (thesis, nt)) = errors(&frames, &params);
    println!(
        "default noise: derotated RANSAC: median {ransac:.2}° ({nr} estimates); thesis averaged: \
         median {thesis:.2}° ({nt} estimates)"
    );
}
