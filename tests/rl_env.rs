//! The learning's environment keeps Gymnasium's semantics: `terminated` at the goal (from the
//! tracker), `truncated` by the time limit (a wrapper) or after three `lost` actions in a row,
//! never `step` before `reset`; closed-loop actions run through it; and `episode` reaches the
//! goal of the T-maze along the route a learner must find (open loop, seed 0).

use std::path::PathBuf;
use std::process::Command;

use aibo_nav::bovw::Dictionary;
use aibo_nav::bovw::StateEncoder;
use aibo_nav::control::{Action, LoopMode};
use aibo_nav::experiments::action_params_for_world;
use aibo_nav::experiments::dictionary::{DictionaryBuild, build_dictionary};
use aibo_nav::experiments::learning_env::{SimBackend, env_config, sim_env};
use aibo_nav::rl::{Env, EnvBackend, EnvError, TimeLimit};
use aibo_nav::robot::Robot;
use aibo_nav::tracking::{TrackStatus, Tracker};
use aibo_nav::world::World;

fn dictionary(dir: &std::path::Path) -> Dictionary {
    let world = aibo_nav::world::resolve("tmaze").unwrap().world;
    let build = DictionaryBuild {
        words: 25,
        images: 12,
        ..DictionaryBuild::default()
    };
    let (d, _) =
        build_dictionary(&world, std::path::Path::new("tmaze"), &build, |_, _| {}).unwrap();
    let path = dir.join("d.bovw");
    d.save(&path).unwrap();
    Dictionary::load(&path).unwrap()
}

/// The open-loop environment of `world` as `sim_env` assembles it, with another `backend` and
/// the tracker of `tracker_world`.
fn open_loop_env<B: EnvBackend>(
    backend: B,
    world: &World,
    tracker_world: &World,
    dir: &std::path::Path,
) -> Env<B> {
    let params = action_params_for_world(world);
    let encoder = StateEncoder::new(dictionary(dir), params.vision.surf.clone()).unwrap();
    let tracker = Tracker::new(tracker_world).unwrap();
    Env::new(
        backend,
        encoder,
        tracker,
        env_config(world, params, LoopMode::Open, 0.95),
    )
}

/// The simulator whose overhead camera goes dark after `dark_after` frames: the tracker loses
/// the robot (a camera failure, as in the lab).
struct DarkZenith {
    inner: SimBackend,
    frames: u32,
    dark_after: u32,
}

impl EnvBackend for DarkZenith {
    fn reset(&mut self, seed: u64, experiment: u32) -> Result<(), EnvError> {
        self.frames = 0;
        self.inner.reset(seed, experiment)
    }
    fn robot(&mut self) -> &mut dyn Robot {
        self.inner.robot()
    }
    fn zenith_frame(&mut self) -> Result<image::RgbImage, EnvError> {
        self.frames += 1;
        let frame = self.inner.zenith_frame()?;
        if self.frames > self.dark_after {
            Ok(image::RgbImage::new(frame.width(), frame.height()))
        } else {
            Ok(frame)
        }
    }
    fn describe(&self) -> String {
        "sim, dark zenith".into()
    }
    fn camera_needed(&mut self, needed: bool) {
        self.inner.camera_needed(needed);
    }
}

#[test]
fn three_lost_actions_truncate_and_step_needs_a_reset() {
    let tmp = tempfile::tempdir().unwrap();
    let resolved = aibo_nav::world::resolve("tmaze").unwrap();
    let gpu = aibo_nav::render::request_device().unwrap();
    let backend = DarkZenith {
        inner: SimBackend::new(&resolved.world, &resolved.assets, &gpu).unwrap(),
        frames: 0,
        dark_after: 2,
    };
    let mut env = open_loop_env(backend, &resolved.world, &resolved.world, tmp.path());
    assert!(matches!(
        env.step(Action::Forward),
        Err(EnvError::NotRunning(_))
    ));
    let (state, info) = env.reset(7, 0).unwrap();
    assert_eq!(state.len(), 28);
    assert!(info.track.status.is_detection());
    let first = env.step(Action::Left).unwrap();
    assert!(first.info.track.status.is_detection());
    assert!(!first.truncated && !first.terminated);
    let mut statuses = Vec::new();
    let mut last = None;
    for _ in 0..20 {
        let s = env.step(Action::Left).unwrap();
        statuses.push(s.info.track.status);
        assert!(!s.terminated);
        if s.info.track.status == TrackStatus::Lost {
            assert_eq!(s.reward, 0.0, "no reward while lost");
        }
        let ended = s.truncated;
        last = Some(s);
        if ended {
            break;
        }
    }
    let last = last.unwrap();
    assert!(
        last.truncated,
        "the dark camera ends the episode: {statuses:?}"
    );
    assert!(
        statuses.iter().all(|s| *s != TrackStatus::Found),
        "never a detection in the dark: {statuses:?}"
    );
    let n = statuses.len();
    assert!(
        n >= 3 && statuses[n - 3..].iter().all(|s| *s == TrackStatus::Lost),
        "{statuses:?}"
    );
    assert!(
        !statuses[..n - 1]
            .windows(3)
            .any(|w| w.iter().all(|s| *s == TrackStatus::Lost)),
        "truncated at the third lost action in a row: {statuses:?}"
    );
    assert!(last.state.iter().all(|v| v.is_finite()));
    assert!(matches!(
        env.step(Action::Forward),
        Err(EnvError::NotRunning(_))
    ));
}

#[test]
fn closed_loop_actions_run_through_the_environment_and_the_time_limit_truncates() {
    let tmp = tempfile::tempdir().unwrap();
    let resolved = aibo_nav::world::resolve("tmaze").unwrap();
    let gpu = aibo_nav::render::request_device().unwrap();
    let mut env = sim_env(
        &resolved.world,
        &resolved.assets,
        dictionary(tmp.path()),
        LoopMode::Closed,
        0.95,
        &gpu,
    )
    .unwrap();
    let (s0, _) = env.reset(0, 0).unwrap();
    let norm: f32 = s0.iter().map(|v| v * v).sum::<f32>().sqrt();
    assert!((norm - 1.0).abs() < 1e-4);
    // What pictures and pixel learners read beside the state: its length, the zenith frame the
    // tracker saw and the robot camera's observation it came from.
    assert_eq!(env.state_len(), s0.len());
    assert!(s0.len() > 3, "words and the three IR readings");
    let zenith = env.last_zenith().expect("a zenith frame after reset");
    assert_eq!(zenith.dimensions(), (480, 360));
    let seen = env
        .last_observation()
        .expect("the observation of the state");
    assert_eq!(
        seen.image.as_ref().map(|i| (i.width(), i.height())),
        Some((208, 160))
    );
    assert!(format!("{env:?}").contains("running: true"), "{env:?}");
    let mut limit = TimeLimit::new(2);
    let mut a = env.step(Action::Forward).unwrap();
    limit.apply(&mut a);
    assert!(!a.truncated);
    // The state after an action is the last standing frame's too, rendered although the
    // frames before it were not (`observe_state`'s camera hints).
    assert_eq!(
        env.last_observation()
            .and_then(|o| o.image.as_ref())
            .map(|i| (i.width(), i.height())),
        Some((208, 160)),
        "the state's frame after a step has its image"
    );
    assert_eq!(a.info.outcome.map(|o| o.as_str()), Some("completed"));
    let truth = a.info.ground_truth.unwrap();
    assert!(truth.x_m > -1.2 + 0.2, "FORWARD walked: {truth:?}");
    // The action's ground-truth path, every frame, ends where the robot stands.
    assert!(
        a.info.path.len() > 10,
        "{} frames of path",
        a.info.path.len()
    );
    let last = a.info.path.last().unwrap();
    assert!(
        (last.x_m - truth.x_m).abs() < 0.05,
        "{last:?} against {truth:?}"
    );
    let mut b = env.step(Action::Left).unwrap();
    limit.apply(&mut b);
    assert!(b.truncated, "the wrapper's limit truncates");
    assert!(!b.terminated);
    for s in [&a, &b] {
        assert!(
            !s.info.left_workspace && !s.info.goal_reached,
            "inside, not at the goal"
        );
    }
    let turned = b.info.ground_truth.unwrap().yaw_rad - truth.yaw_rad;
    assert!(
        (turned.to_degrees() - 90.0).abs() < 20.0,
        "LEFT turned {}°",
        turned.to_degrees()
    );
    // The profile splits the phases' time by component: every phase and component ran, and
    // together the components are no more than the phases they ran in (no wall-time bound).
    let t = env.timing();
    for (name, v) in [
        ("actions", t.actions_s),
        ("state", t.state_s),
        ("tracking", t.tracking_s),
        ("reset", t.reset_s),
        ("physics", t.physics_s),
        ("render", t.render_s),
        ("vision", t.vision_s),
        ("encoding", t.encoding_s),
        ("tracker", t.tracker_s),
    ] {
        assert!(v > 0.0, "{name} took no time: {t:?}");
    }
    let phases = t.actions_s + t.state_s + t.tracking_s + t.reset_s;
    let parts = t.physics_s + t.render_s + t.vision_s + t.encoding_s + t.tracker_s;
    assert!(
        parts <= phases * 1.001,
        "{parts} s of parts in {phases} s: {t:?}"
    );
    // The wrapper's limit ends the episode from outside: no step after it without a reset.
    env.end_episode();
    assert!(
        env.step(Action::Forward).is_err(),
        "a step after the episode ended"
    );
}

#[test]
fn the_goal_terminates_an_episode_along_the_route_a_learner_must_find() {
    let tmp = tempfile::tempdir().unwrap();
    let cache = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("rl-dictionary-cache");
    let out = Command::new(env!("CARGO_BIN_EXE_aibo-nav"))
        .args([
            "episode",
            "--open-loop",
            "--seed",
            "0",
            "--json",
            "--actions",
            "0,0,0,0,0,0,0,0,2,0,0,0",
            "--out",
        ])
        .arg(tmp.path())
        .env("XDG_CACHE_HOME", cache)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["goal_reached"], true, "{summary}");
    assert_eq!(summary["terminated"], true);
    assert_eq!(summary["goal_reached_by_ground_truth"], true);
    assert_eq!(
        summary["actions"].as_array().unwrap().len(),
        11,
        "the episode ends at the goal"
    );
    let log = std::fs::read_to_string(tmp.path().join("log.csv")).unwrap();
    let last = log.lines().last().unwrap();
    let cols: Vec<&str> = last.split(',').collect();
    assert_eq!(cols[3], "1.000000", "the goal's reward: {last}");
    assert_eq!(cols[12], "1", "terminated: {last}");
    assert!(
        image::open(tmp.path().join("episode.gif")).is_ok(),
        "episode.gif is an image"
    );
}

/// A workspace that ends 0.2 m ahead of the start (the tracker's world only; the simulated
/// maze is the T-maze's): walking on leaves it, and the environment says so.
#[test]
fn leaving_the_workspace_terminates_with_its_flag_and_the_penalty() {
    let tmp = tempfile::tempdir().unwrap();
    let resolved = aibo_nav::world::resolve("tmaze").unwrap();
    let gpu = aibo_nav::render::request_device().unwrap();
    let mut small = resolved.world.clone();
    small.workspace.max_x_m = small.start.x_m + 0.2;
    let backend = SimBackend::new(&resolved.world, &resolved.assets, &gpu).unwrap();
    let mut env = open_loop_env(backend, &resolved.world, &small, tmp.path());
    let (_, info) = env.reset(3, 0).unwrap();
    assert_eq!(info.track.in_workspace, Some(true), "{:?}", info.track);
    let mut steps = Vec::new();
    for _ in 0..10 {
        let s = env.step(Action::Forward).unwrap();
        let ended = s.terminated || s.truncated;
        steps.push(s);
        if ended {
            break;
        }
    }
    let last = steps.last().unwrap();
    assert!(last.terminated && !last.truncated, "{:?}", last.info.track);
    assert!(last.info.left_workspace, "the step that left says so");
    assert!(!last.info.goal_reached);
    assert_eq!(last.info.track.in_workspace, Some(false));
    assert_eq!(last.reward, -1.0, "leaving costs the penalty");
    assert!(
        steps[..steps.len() - 1]
            .iter()
            .all(|s| !s.info.left_workspace && !s.terminated)
    );
    assert!(matches!(
        env.step(Action::Forward),
        Err(EnvError::NotRunning(_))
    ));
}
