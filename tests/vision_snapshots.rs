//! Guards the vision results on a committed sequence of rendered frames
//! (`snapshots/vision/frames/`: ten frames of a walk down the stem at 10 Hz, eight of a turn in
//! place at 30 Hz): the vanishing points of both estimators and the steering estimates, rounded
//! to 0.01 px, against insta snapshots in `snapshots/vision/`. The frames come from the
//! simulator with the noise off; `AIBO_NAV_UPDATE_SNAPSHOTS=1 cargo test --test vision_snapshots`
//! renders them again (look at them, and at the snapshot changes, before committing); any other
//! value (`0` included) leaves the committed frames alone, as the render snapshots do.

mod common;

use std::ffi::OsStr;
use std::path::{Path, PathBuf};

use aibo_nav::robot::{GrayFrame, Observation, WalkCommand};
use aibo_nav::vision::{Estimate, EstimatorKind, Motion, VisionModule, VisionParams};
use serde_json::{Value, json};

const FORWARD: usize = 10;
const TURN: usize = 8;

fn frames_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("snapshots/vision/frames")
}

/// Renders the committed frames again (only when asked).
fn regenerate() {
    use aibo_nav::experiments::sim_run::{record, rendering_robot};
    use aibo_nav::world::World;
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let world = World::load(repo.join("worlds/tmaze.ron"))
        .unwrap()
        .without_noise();
    let dir = frames_dir();
    std::fs::create_dir_all(&dir).unwrap();
    let save = |name: String, obs: &Observation| {
        let img = obs.image.as_ref().unwrap();
        image::GrayImage::from_raw(img.width(), img.height(), img.pixels().to_vec())
            .unwrap()
            .save(dir.join(name))
            .unwrap();
    };
    let mut robot = rendering_robot(&world, &repo.join("worlds"), 0).unwrap();
    let walk = record(&mut robot, 30 + 3 * FORWARD, false, |_| {
        WalkCommand::new(1.0, 0.0, 0.0)
    })
    .unwrap();
    for i in 0..FORWARD {
        save(format!("forward_{i:03}.png"), &walk[30 + 3 * i].observation);
    }
    let mut robot = rendering_robot(&world, &repo.join("worlds"), 0).unwrap();
    let turn = record(&mut robot, 20 + TURN, false, |_| {
        WalkCommand::new(0.0, 0.0, 0.25)
    })
    .unwrap();
    for i in 0..TURN {
        save(format!("turn_{i:03}.png"), &turn[20 + i].observation);
    }
}

fn load(name: &str, frame: u32) -> Observation {
    let path = frames_dir().join(name);
    let img = image::open(&path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .into_luma8();
    Observation {
        frame,
        timestamp_ms: frame * 33,
        head: Default::default(),
        ir: Default::default(),
        accel_m_per_s2: [2.04, 0.0, -9.6],
        image: Some(GrayFrame::new(img.width(), img.height(), img.into_raw()).unwrap()),
    }
}

fn r2(x: f32) -> f64 {
    (f64::from(x) * 100.0).round() / 100.0
}

fn estimates(motion: Motion, estimator: EstimatorKind, names: &[String]) -> Value {
    let mut params = VisionParams {
        estimator,
        ..Default::default()
    };
    // The sequence is at 10 Hz: one gait period is about 7 of its frames.
    params.ransac.baseline_frames = 6;
    let mut module = VisionModule::new(params).unwrap();
    let mut out = Vec::new();
    for (i, name) in names.iter().enumerate() {
        let step = module.step(&load(name, i as u32), motion).unwrap();
        let Some(pair) = step.pair else { continue };
        let value = match &step.estimate {
            Estimate::Heading {
                point, averaged, ..
            } => json!({
                "pair": [pair.frame_a, pair.frame_b],
                "correspondences": pair.correspondences.len(),
                "inliers": pair.inliers.len(),
                "vanishing_point": [r2(point[0]), r2(point[1])],
                "averaged": [r2(averaged[0]), r2(averaged[1])],
            }),
            Estimate::Steering(s) => json!({
                "pair": [pair.frame_a, pair.frame_b],
                "correspondences": pair.correspondences.len(),
                "inliers": pair.inliers.len(),
                "dx_px": r2(s.dx_px),
                "dy_px": r2(s.dy_px),
                "angle_deg": r2(s.angle_rad.to_degrees()),
                "magnitude_px": r2(s.magnitude_px),
            }),
            Estimate::Refused(reason) => {
                json!({ "pair": [pair.frame_a, pair.frame_b], "refused": reason.to_string() })
            }
            Estimate::NotRequested => continue,
        };
        out.push(value);
    }
    Value::Array(out)
}

#[test]
fn vanishing_points_and_steering_on_committed_frames_match_their_snapshots() {
    if common::snapshot::update_requested() {
        regenerate();
    }
    let forward: Vec<String> = (0..FORWARD)
        .map(|i| format!("forward_{i:03}.png"))
        .collect();
    let turn: Vec<String> = (0..TURN).map(|i| format!("turn_{i:03}.png")).collect();
    let mut settings = insta::Settings::clone_current();
    settings.set_snapshot_path(Path::new(env!("CARGO_MANIFEST_DIR")).join("snapshots/vision"));
    settings.set_prepend_module_to_snapshot(false);
    settings.bind(|| {
        insta::assert_json_snapshot!(
            "vision_forward_thesis",
            estimates(Motion::Forward, EstimatorKind::Thesis, &forward)
        );
        insta::assert_json_snapshot!(
            "vision_forward_ransac",
            estimates(Motion::Forward, EstimatorKind::Ransac, &forward)
        );
        insta::assert_json_snapshot!(
            "vision_turn_steering",
            estimates(Motion::Turn, EstimatorKind::Thesis, &turn)
        );
    });
}

#[test]
fn only_update_snapshots_1_regenerates_the_committed_frames() {
    use common::snapshot::update_requested_by;
    assert!(update_requested_by(Some(OsStr::new("1"))));
    for value in ["0", "", "true", "yes", " 1", "1 ", "01", "2"] {
        assert!(
            !update_requested_by(Some(OsStr::new(value))),
            "AIBO_NAV_UPDATE_SNAPSHOTS={value:?} must not regenerate"
        );
    }
    assert!(!update_requested_by(None));
}

#[test]
fn a_run_with_update_snapshots_0_leaves_the_committed_frames_untouched() {
    // The snapshot test itself, run again by this test binary with the variable set to 0: it
    // must compare, not render (a regeneration rewrites every frame, which moves its mtime).
    let frames: Vec<PathBuf> = std::fs::read_dir(frames_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension() == Some(OsStr::new("png")))
        .collect();
    assert_eq!(frames.len(), FORWARD + TURN, "{frames:?}");
    let stamps = || -> Vec<std::time::SystemTime> {
        frames
            .iter()
            .map(|p| std::fs::metadata(p).unwrap().modified().unwrap())
            .collect()
    };
    let before = stamps();
    let output = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "vanishing_points_and_steering_on_committed_frames_match_their_snapshots",
        ])
        .env(common::snapshot::UPDATE_VAR, "0")
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    // The filter matched the test (a renamed test would otherwise pass vacuously).
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("1 passed"), "{stdout}");
    assert_eq!(
        stamps(),
        before,
        "AIBO_NAV_UPDATE_SNAPSHOTS=0 rewrote the frames"
    );
}
