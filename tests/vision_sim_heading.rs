//! Guards the heading estimators in simulation, on walks whose true heading is off the image
//! centre, so that an estimator that always answers the centre fails:
//!
//! - The body starts turned ±5–15° in the T-maze's stem (and off its centre line, so that it
//!   does not reach a wall) and walks straight, with the head panned back by as much, so the
//!   camera looks down the stem and the walk heads off its optical axis. With the noise off
//!   (the gait's bob, sway and roll stay), against the true horizontal direction of the
//!   camera's displacement over each estimator's own window of frames (in its first frame),
//!   the derotated RANSAC focus over its 20-frame baseline has a median error ≤ 2° and the
//!   thesis's vanishing point averaged over h pairs ≤ 5°, where the true heading is more than
//!   either bound away from the centre.
//! - With the default noise (the walk's yaw bias turns the body, which neither estimator can
//!   tell from a heading), such walks (seeds 0 and 1, turned 12° left and 10° right) keep
//!   within the noisy bounds: 3° RANSAC, 6° thesis.
//! - Walks that curve left and right (no derotation of the body's yaw exists: the link carries
//!   no gyro) put the estimate on the side of the curve, as the true heading is, and further
//!   out than on the straight walk: the forward control steers by that sign.

use std::collections::VecDeque;
use std::path::Path;

use aibo_nav::experiments::ground_truth::true_heading_rad;
use aibo_nav::experiments::sim_run::{SimFrame, intrinsics, record_with_head, rendering_robot};
use aibo_nav::robot::{HeadCommand, WalkCommand};
use aibo_nav::vision::{Estimate, EstimatorKind, Motion, VisionModule, VisionParams};
use aibo_nav::world::World;

const FRAMES: usize = 180;
/// Frames before the first estimate: the head reaches its pan, the walk its speed.
const WARM_UP: usize = 30;
/// The thesis's estimator runs at 10 Hz, on every third frame.
const THESIS_STRIDE: usize = 3;

/// Median errors allowed without noise (degrees).
const RANSAC_BOUND_DEG: f64 = 2.0;
const THESIS_BOUND_DEG: f64 = 5.0;
/// Median errors allowed with the default noise (degrees): the walk's yaw bias rotates the
/// body, which shows as a heading to both estimators (see the module docs).
const NOISY_RANSAC_BOUND_DEG: f64 = 3.0;
const NOISY_THESIS_BOUND_DEG: f64 = 6.0;

/// A walk: the body's start (turned by `yaw_deg`, `y_m` off the stem's centre line), the
/// head's pan, and the turn command (0 for a straight walk).
#[derive(Debug, Clone, Copy)]
struct Walk {
    yaw_deg: f64,
    y_m: f64,
    pan_deg: f32,
    turn: f32,
    noise: bool,
    seed: u64,
}

fn walk(w: Walk) -> (Vec<SimFrame>, VisionParams) {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut world = World::load(repo.join("worlds/tmaze.ron")).unwrap();
    if !w.noise {
        world = world.without_noise();
    }
    world.start.yaw_rad = w.yaw_deg.to_radians();
    world.start.y_m = w.y_m;
    let mut robot = rendering_robot(&world, &repo.join("worlds"), w.seed).unwrap();
    let head = HeadCommand::from_angles_rad(0.0, w.pan_deg.to_radians(), 0.0);
    let frames = record_with_head(&mut robot, FRAMES, false, |k, _| {
        (WalkCommand::new(1.0, 0.0, w.turn), (k == 0).then_some(head))
    })
    .unwrap();
    let params = VisionParams {
        camera: intrinsics(&world),
        ..Default::default()
    };
    (frames, params)
}

fn median(mut v: Vec<f64>) -> f64 {
    assert!(!v.is_empty());
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// One estimator's estimates over a walk: ex and the true heading over its window (radians).
#[derive(Debug, Default)]
struct Estimates {
    ex: Vec<f64>,
    truth: Vec<f64>,
}

impl Estimates {
    fn push(&mut self, ex: f32, truth: f64) {
        self.ex.push(f64::from(ex));
        self.truth.push(truth);
    }

    fn median_error_deg(&self) -> f64 {
        median(
            self.ex
                .iter()
                .zip(&self.truth)
                .map(|(e, t)| (e - t).abs().to_degrees())
                .collect(),
        )
    }

    /// What an estimator that always answers the image centre (ex = 0) would score.
    fn median_centre_error_deg(&self) -> f64 {
        median(self.truth.iter().map(|t| t.abs().to_degrees()).collect())
    }

    fn median_ex_deg(&self) -> f64 {
        median(self.ex.clone()).to_degrees()
    }

    fn median_truth_deg(&self) -> f64 {
        median(self.truth.clone()).to_degrees()
    }

    fn summary(&self) -> String {
        format!(
            "median error {:.2}° (the centre's {:.2}°), median ex {:.2}°, median truth {:.2}°, {} \
             estimates",
            self.median_error_deg(),
            self.median_centre_error_deg(),
            self.median_ex_deg(),
            self.median_truth_deg(),
            self.ex.len()
        )
    }
}

/// The derotated RANSAC estimates and the averaged thesis estimates of a walk.
fn estimates(frames: &[SimFrame], params: &VisionParams) -> (Estimates, Estimates) {
    let mut ransac = VisionModule::new(VisionParams {
        estimator: EstimatorKind::Ransac,
        ..params.clone()
    })
    .unwrap();
    let baseline = params.ransac.baseline_frames;
    assert!(baseline >= 10);
    let mut r = Estimates::default();
    for (k, f) in frames.iter().enumerate().skip(WARM_UP) {
        let step = ransac.step(&f.observation, Motion::Forward).unwrap();
        if let (Estimate::Heading { ex_rad, .. }, Some(pair)) = (&step.estimate, &step.pair) {
            let a = pair.frame_a as usize;
            if k - a == baseline {
                let truth = true_heading_rad(&frames[a].world_from_camera, &f.world_from_camera);
                r.push(*ex_rad, truth);
            }
        }
    }
    let mut thesis = VisionModule::new(params.clone()).unwrap();
    let h = params.vanishing_point.history_len;
    // First frames of the pairs whose points are in the average.
    let mut starts: VecDeque<usize> = VecDeque::new();
    let mut t = Estimates::default();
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
                t.push(*ex_rad, truth);
            }
        }
        previous = Some(k);
    }
    (r, t)
}

/// Checks both estimators of `w` against their bounds, and that the case is one where the
/// centre would fail them.
fn assert_heading_found(name: &str, w: Walk, ransac_bound: f64, thesis_bound: f64) {
    let (frames, params) = walk(w);
    let (r, t) = estimates(&frames, &params);
    println!("{name}: RANSAC {}; thesis {}", r.summary(), t.summary());
    assert!(
        r.ex.len() >= 80 && t.ex.len() >= 20,
        "{name}: too few estimates: {}, {}",
        r.ex.len(),
        t.ex.len()
    );
    // The case discriminates: the true heading is further off-centre than either bound.
    assert!(
        r.median_centre_error_deg() > ransac_bound + 1.0
            && t.median_centre_error_deg() > thesis_bound + 1.0,
        "{name}: the true heading is too close to the centre to test anything: {}; {}",
        r.summary(),
        t.summary()
    );
    assert!(
        r.median_error_deg() <= ransac_bound,
        "{name}: RANSAC {} (bound {ransac_bound}°)",
        r.summary()
    );
    assert!(
        t.median_error_deg() <= thesis_bound,
        "{name}: thesis {} (bound {thesis_bound}°)",
        t.summary()
    );
}

#[test]
fn turned_left_walking_straight_with_the_camera_down_the_stem_both_estimators_find_the_heading() {
    // Heading 12° left of the optical axis: ex ≈ −12°.
    let w = Walk {
        yaw_deg: 12.0,
        y_m: -0.12,
        pan_deg: -12.0,
        turn: 0.0,
        noise: false,
        seed: 0,
    };
    assert_heading_found("turned 12° left", w, RANSAC_BOUND_DEG, THESIS_BOUND_DEG);
}

#[test]
fn turned_right_walking_straight_with_the_camera_down_the_stem_both_estimators_find_the_heading() {
    // Heading 8° right of the optical axis: ex ≈ +8°.
    let w = Walk {
        yaw_deg: -8.0,
        y_m: 0.12,
        pan_deg: 8.0,
        turn: 0.0,
        noise: false,
        seed: 0,
    };
    assert_heading_found("turned 8° right", w, RANSAC_BOUND_DEG, THESIS_BOUND_DEG);
}

#[test]
fn with_the_default_noise_the_heading_stays_within_the_noisy_bound() {
    for (seed, yaw_deg) in [(0, 12.0), (1, -10.0)] {
        let w = Walk {
            yaw_deg,
            y_m: -0.01 * yaw_deg,
            pan_deg: -yaw_deg as f32,
            turn: 0.0,
            noise: true,
            seed,
        };
        assert_heading_found(
            &format!("turned {yaw_deg}° (> 0 left), default noise, seed {seed}"),
            w,
            NOISY_RANSAC_BOUND_DEG,
            NOISY_THESIS_BOUND_DEG,
        );
    }
}

#[test]
fn walks_that_curve_put_the_estimate_on_the_side_of_the_curve() {
    let run = |turn: f32| {
        let (frames, params) = walk(Walk {
            yaw_deg: 0.0,
            y_m: 0.0,
            pan_deg: 0.0,
            turn,
            noise: false,
            seed: 0,
        });
        estimates(&frames, &params)
    };
    let (r_straight, t_straight) = run(0.0);
    let (r_left, t_left) = run(0.04);
    let (r_right, t_right) = run(-0.04);
    for (name, straight, left, right) in [
        ("RANSAC", &r_straight, &r_left, &r_right),
        ("thesis", &t_straight, &t_left, &t_right),
    ] {
        println!(
            "{name}: straight {}; curving left {}; curving right {}",
            straight.summary(),
            left.summary(),
            right.summary()
        );
        // Left of centre is ex < 0 (CONVENTIONS.md): the truth says so, and so must the estimate.
        assert!(left.median_truth_deg() < 0.0 && right.median_truth_deg() > 0.0);
        assert!(
            left.median_ex_deg() < straight.median_ex_deg() - 3.0 && left.median_ex_deg() < -3.0,
            "{name}: curving left: {}; straight: {}",
            left.summary(),
            straight.summary()
        );
        assert!(
            right.median_ex_deg() > straight.median_ex_deg() + 3.0 && right.median_ex_deg() > 3.0,
            "{name}: curving right: {}; straight: {}",
            right.summary(),
            straight.summary()
        );
    }
}
