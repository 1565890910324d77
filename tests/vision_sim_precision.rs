//! Guards match precision against ground truth on rendered frames: ≥ 90 % of the final inliers,
//! pooled over forward pairs (the thesis's estimator, 10 Hz) and over turning pairs (30 Hz), lie
//! within 2 px of where the true motion puts them (A's keypoint lifted with the depth readback,
//! moved with the true camera poses, projected into B).

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use aibo_nav::experiments::ground_truth::{match_errors_px, precision_counts};
use aibo_nav::experiments::sim_run::{intrinsics, record, rendering_robot};
use aibo_nav::robot::WalkCommand;
use aibo_nav::vision::{FrameFeatures, Motion, VisionModule, VisionParams};
use aibo_nav::world::World;

fn pooled_precision(forward: f32, turn: f32, motion: Motion, stride: usize) -> (f64, usize, usize) {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let world = World::load(repo.join("worlds/tmaze.ron")).unwrap();
    let camera = intrinsics(&world);
    let mut robot = rendering_robot(&world, &repo.join("worlds"), 3).unwrap();
    let frames = record(&mut robot, 110, true, |_| {
        WalkCommand::new(forward, 0.0, turn)
    })
    .unwrap();
    let mut module = VisionModule::new(VisionParams {
        camera,
        ..Default::default()
    })
    .unwrap();
    let mut kept: BTreeMap<u32, Arc<FrameFeatures>> = BTreeMap::new();
    let (mut good, mut known, mut pairs) = (0usize, 0usize, 0usize);
    for f in frames.iter().skip(20).step_by(stride) {
        let step = module.step(&f.observation, motion).unwrap();
        kept.insert(f.observation.frame, step.frame.clone());
        let Some(pair) = &step.pair else { continue };
        let a = pair.frame_a as usize;
        let errors = match_errors_px(
            &kept[&pair.frame_a].features,
            &step.frame.features,
            &pair.inliers,
            frames[a].depth_m.as_deref().unwrap(),
            &camera,
            &frames[a].world_from_camera,
            &f.world_from_camera,
        );
        let (within, n) = precision_counts(&errors, 2.0);
        good += within;
        known += n;
        pairs += 1;
    }
    (good as f64 / known.max(1) as f64, known, pairs)
}

#[test]
fn inliers_land_where_the_true_motion_puts_them() {
    for (name, forward, turn, motion, stride) in [
        ("walking forward", 1.0, 0.0, Motion::Forward, 3),
        ("turning in place", 0.0, 0.25, Motion::Turn, 1),
    ] {
        let (p, n, pairs) = pooled_precision(forward, turn, motion, stride);
        println!(
            "{name}: {:.1} % of {n} inliers of {pairs} pairs within 2 px",
            100.0 * p
        );
        assert!(n >= 1000, "{name}: only {n} inliers checked");
        assert!(p >= 0.9, "{name}: precision {p}");
    }
}
