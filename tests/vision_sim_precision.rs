//! Guards match precision against ground truth on rendered frames: ≥ 90 % of the final inliers,
//! pooled over forward pairs (the thesis's estimator, 10 Hz) and over turning pairs (30 Hz), lie
//! within 2 px of where the true motion puts them (A's keypoint lifted with the depth readback,
//! moved with the true camera poses, projected into B). The depth is the keypoint's own pixel's;
//! the best of the 3 × 3 depths about it is printed beside it (no correspondence is worse by it,
//! and it judges those whose own pixel has no depth too).

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use aibo_nav::experiments::ground_truth::{PrecisionCounts, match_errors_px, precision_counts};
use aibo_nav::experiments::sim_run::{intrinsics, record, rendering_robot};
use aibo_nav::robot::WalkCommand;
use aibo_nav::vision::{FrameFeatures, Motion, VisionModule, VisionParams};
use aibo_nav::world::World;

fn pooled_precision(
    forward: f32,
    turn: f32,
    motion: Motion,
    stride: usize,
) -> (PrecisionCounts, usize) {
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
    let (mut counts, mut pairs) = (PrecisionCounts::default(), 0usize);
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
        counts += precision_counts(&errors, 2.0);
        pairs += 1;
    }
    (counts, pairs)
}

#[test]
fn inliers_land_where_the_true_motion_puts_them() {
    for (name, forward, turn, motion, stride) in [
        ("walking forward", 1.0, 0.0, Motion::Forward, 3),
        ("turning in place", 0.0, 0.25, Motion::Turn, 1),
    ] {
        let (counts, pairs) = pooled_precision(forward, turn, motion, stride);
        let (p, n) = (counts.precision(), counts.known);
        println!(
            "{name}: {:.1} % of {n} inliers of {pairs} pairs within 2 px with their own depth; \
             {:.1} % of {} with the best of the 3 × 3 depths",
            100.0 * p,
            100.0 * counts.precision_best_of_3x3(),
            counts.known_best_of_3x3
        );
        assert!(counts.known_best_of_3x3 >= n, "{counts:?}");
        assert!(counts.within_best_of_3x3 >= counts.within, "{counts:?}");
        assert!(n >= 1000, "{name}: only {n} inliers checked");
        assert!(p >= 0.9, "{name}: precision {p}");
    }
}
