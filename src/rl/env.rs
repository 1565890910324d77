//! The learning's environment, with Gymnasium's semantics in Rust types (thesis §2.6; STYLE.md,
//! "Learning code"): [`Env::reset`] → (state, info), [`Env::step`] → [`Step`] { state, reward,
//! terminated, truncated, info }.
//!
//! ```text
//!   reset(seed, experiment): backend.reset ─▶ stand ─▶ state x₀ (robot camera) ; tracker (zenith)
//!   step(a):  ActionRunner(a) on the robot (closed loop by vision; open loop in tests only)
//!             ─▶ head back to the walking pose, stand `settle_frames` ─▶ state x' from that frame
//!             ─▶ zenith frame of the live robot ─▶ Tracker ─▶ reward(track before, after, γ)
//!   terminated: goal reached or workspace left (both from the tracker)
//!   truncated:  the tracker lost for `lost_limit` actions in a row (the time limit of 100
//!               actions is the [`TimeLimit`] wrapper's, not the environment's)
//! ```
//!
//! The environment knows the robot only through [`EnvBackend`]: a robot and its zenith source
//! that reset together. The simulated backend (`experiments::learning_env::SimBackend`) and the
//! robot's (`experiments::aibo_env::AiboBackend`) live above this module; the state and the
//! reward never see ground truth, which only `info` carries (in simulation and against the
//! lockstep fake robot) for logs and evaluation.

use std::time::Instant;

use image::RgbImage;

use crate::bovw::StateEncoder;
use crate::control::{Action, ActionParams, ActionRunner, LoopMode, Outcome};
use crate::recording::{DriveError, DriveLimits, TrajectoryRow, TrajectorySink, drive};
use crate::reward::{RewardParams, reward};
use crate::robot::{GroundTruth, HeadCommand, Observation, Robot, RobotError, WalkCommand};
use crate::tracking::{Track, TrackStatus, Tracker};
use crate::vision::VisionError;

/// A robot and its overhead camera, reset together: what the environment runs on.
pub trait EnvBackend {
    /// Puts the robot at the start for experiment `experiment` of the run of `seed` (in
    /// simulation: a new episode whose start perturbation and walk errors are drawn from both,
    /// simulated time from 0; on a real robot: the operator puts it there).
    fn reset(&mut self, seed: u64, experiment: u32) -> Result<(), EnvError>;
    /// The robot.
    fn robot(&mut self) -> &mut dyn Robot;
    /// The overhead camera's frame of the robot now (480×360 sRGB).
    fn zenith_frame(&mut self) -> Result<RgbImage, EnvError>;
    /// What the backend is, for outputs (`sim`, `aibo HOST`).
    fn describe(&self) -> String;
    /// Whether the next observations need the camera image (a hint: the open-loop actions of
    /// tests look at no image, and a simulator then skips rendering; a real robot ignores it).
    fn camera_needed(&mut self, _needed: bool) {}
    /// Wall-clock seconds the backend has spent in physics and rendering since it was made (a
    /// profile; zero where the backend cannot tell, as on a real robot).
    fn timing(&self) -> BackendTiming {
        BackendTiming::default()
    }
}

/// The backend's part of [`EnvTiming`] (seconds of wall clock; not a result).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BackendTiming {
    /// The simulator's physics and sensors.
    pub physics_s: f64,
    /// Rendering: the robot camera's frames and the zenith frames.
    pub render_s: f64,
}

/// Why the environment could not go on.
#[derive(Debug, thiserror::Error)]
pub enum EnvError {
    /// The robot failed.
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// The action's drive failed.
    #[error(transparent)]
    Drive(#[from] DriveError),
    /// The vision could not be set up.
    #[error(transparent)]
    Vision(#[from] VisionError),
    /// The overhead camera failed.
    #[error("zenith camera: {0}")]
    Zenith(String),
    /// The backend failed for another reason.
    #[error("{0}")]
    Backend(String),
    /// `step` before `reset`, or after the episode ended.
    #[error("step called {0}")]
    NotRunning(&'static str),
}

/// How the environment runs.
#[derive(Debug, Clone)]
pub struct EnvConfig {
    /// Closed loop by vision (the learning) or open loop (tests and smoke runs only).
    pub mode: LoopMode,
    /// The actions' parameters.
    pub action_params: ActionParams,
    /// Frames the robot stands, head in the walking pose, before the frame that gives the state
    /// (default: 6, 0.2 s: the head's move back and the walk's ramp-down settle).
    pub settle_frames: u32,
    /// The reward's weights and goal radius (the world's `reward` section).
    pub reward: RewardParams,
    /// γ of the learner, for the reward's potential-based shaping.
    pub gamma: f64,
    /// Truncate after this many `lost` actions in a row (default: 3).
    pub lost_limit: u32,
}

/// What an observation step says beside the state (Gymnasium's `info`).
#[derive(Debug, Clone)]
pub struct Info {
    /// The tracker's output after the step (or at reset).
    pub track: Track,
    /// How the action ended (`None` at reset).
    pub outcome: Option<Outcome>,
    /// Ground truth after the step, in simulation only (never fed to the learner).
    pub ground_truth: Option<GroundTruth>,
    /// The ground-truth path of the action, every frame (simulation only; empty otherwise).
    pub path: Vec<GroundTruth>,
    /// The tracker says the goal was reached (terminated).
    pub goal_reached: bool,
    /// The tracker says the workspace was left (terminated).
    pub left_workspace: bool,
    /// The zenith frame the tracker saw (for pictures).
    pub zenith: Option<RgbImage>,
}

/// One step's result.
#[derive(Debug, Clone)]
pub struct Step {
    /// The state after the action.
    pub state: Vec<f32>,
    /// The reward of the action, in [−1, 1].
    pub reward: f64,
    /// The goal was reached or the workspace left.
    pub terminated: bool,
    /// The tracker was lost for `lost_limit` actions in a row.
    pub truncated: bool,
    /// The rest.
    pub info: Info,
}

/// Wall-clock time spent in each part (seconds; not a result).
///
/// The first four are the phases of a step, which add up to the environment's time; the rest
/// split that time by component, across the phases: `physics_s` and `render_s` (the backend's,
/// robot camera and zenith frames both), `vision_s` (the closed-loop actions' vision step:
/// SURF, matching, the estimators), `encoding_s` (the state's SURF and histogram) and
/// `tracker_s` (the tracker on a frame already rendered).
#[derive(Debug, Clone, Copy, Default, serde::Serialize, serde::Deserialize)]
pub struct EnvTiming {
    /// Running the actions: physics, rendering of the robot camera, vision, control.
    pub actions_s: f64,
    /// Standing before a state, and the state (SURF and histogram).
    pub state_s: f64,
    /// The zenith frame and the tracker.
    pub tracking_s: f64,
    /// Resets.
    pub reset_s: f64,
    /// Physics, in every phase.
    #[serde(default)]
    pub physics_s: f64,
    /// Rendering, in every phase.
    #[serde(default)]
    pub render_s: f64,
    /// The vision step of the closed-loop actions.
    #[serde(default)]
    pub vision_s: f64,
    /// The state's SURF and histogram.
    #[serde(default)]
    pub encoding_s: f64,
    /// The tracker (not the zenith frame's rendering).
    #[serde(default)]
    pub tracker_s: f64,
}

impl EnvTiming {
    /// The time from `earlier` to `self` (both of one environment).
    pub fn since(&self, earlier: &EnvTiming) -> EnvTiming {
        EnvTiming {
            actions_s: self.actions_s - earlier.actions_s,
            state_s: self.state_s - earlier.state_s,
            tracking_s: self.tracking_s - earlier.tracking_s,
            reset_s: self.reset_s - earlier.reset_s,
            physics_s: self.physics_s - earlier.physics_s,
            render_s: self.render_s - earlier.render_s,
            vision_s: self.vision_s - earlier.vision_s,
            encoding_s: self.encoding_s - earlier.encoding_s,
            tracker_s: self.tracker_s - earlier.tracker_s,
        }
    }
}

/// The environment (see the module docs).
pub struct Env<B: EnvBackend> {
    backend: B,
    encoder: StateEncoder,
    tracker: Tracker,
    config: EnvConfig,
    last_track: Option<Track>,
    lost_streak: u32,
    running: bool,
    timing: EnvTiming,
    last_zenith: Option<RgbImage>,
    last_observation: Option<Observation>,
}

impl<B: EnvBackend> std::fmt::Debug for Env<B> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Env({}, running: {})",
            self.backend.describe(),
            self.running
        )
    }
}

/// Keeps the ground truth of every row of an action.
struct PathSink(Vec<GroundTruth>);

impl TrajectorySink for PathSink {
    fn write_row_with(&mut self, row: &TrajectoryRow<'_>, _extra: &[&str]) -> std::io::Result<()> {
        if let Some(t) = row.ground_truth {
            self.0.push(t);
        }
        Ok(())
    }
}

impl<B: EnvBackend> Env<B> {
    /// An environment on `backend`, seeing through `encoder`, rewarded through `tracker`.
    pub fn new(backend: B, encoder: StateEncoder, tracker: Tracker, config: EnvConfig) -> Self {
        Self {
            backend,
            encoder,
            tracker,
            config,
            last_track: None,
            lost_streak: 0,
            running: false,
            timing: EnvTiming::default(),
            last_zenith: None,
            last_observation: None,
        }
    }

    /// The state's length (words + 3).
    pub fn state_len(&self) -> usize {
        self.encoder.state_len()
    }

    /// The configuration.
    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    /// The backend.
    pub fn backend(&self) -> &B {
        &self.backend
    }

    /// The backend, given back (e.g. to shut a robot down).
    pub fn into_backend(self) -> B {
        self.backend
    }

    /// The backend, mutably (e.g. to render a frame for a picture).
    pub fn backend_mut(&mut self) -> &mut B {
        &mut self.backend
    }

    /// The zenith frame of the last reset or step (for pictures).
    pub fn last_zenith(&self) -> Option<&RgbImage> {
        self.last_zenith.as_ref()
    }

    /// The observation the last reset's or step's state was computed from (its camera frame
    /// and IR readings: what an agent learning from pixels sees).
    pub fn last_observation(&self) -> Option<&Observation> {
        self.last_observation.as_ref()
    }

    /// Time spent so far (the backend's physics and rendering included).
    pub fn timing(&self) -> EnvTiming {
        let backend = self.backend.timing();
        EnvTiming {
            physics_s: backend.physics_s,
            render_s: backend.render_s,
            ..self.timing
        }
    }

    /// Starts experiment `experiment` of the run of `seed`: the robot at the start, the tracker
    /// reset (the goal is found again), the first state.
    pub fn reset(&mut self, seed: u64, experiment: u32) -> Result<(Vec<f32>, Info), EnvError> {
        let started = Instant::now();
        self.backend.reset(seed, experiment)?;
        self.tracker.reset();
        self.lost_streak = 0;
        self.timing.reset_s += started.elapsed().as_secs_f64();
        let state = self.observe_state()?;
        let track = self.track()?;
        self.last_track = Some(track);
        self.running = true;
        let info = Info {
            track,
            outcome: None,
            ground_truth: self.backend.robot().ground_truth(),
            path: Vec::new(),
            goal_reached: false,
            left_workspace: false,
            zenith: self.last_zenith.clone(),
        };
        Ok((state, info))
    }

    /// Runs `action` and observes its result.
    pub fn step(&mut self, action: Action) -> Result<Step, EnvError> {
        if !self.running {
            return Err(EnvError::NotRunning(
                "before reset or after the episode ended: call reset first",
            ));
        }
        let started = Instant::now();
        let closed = self.config.mode == LoopMode::Closed;
        self.backend.camera_needed(closed);
        let mut runner = ActionRunner::new(
            action,
            action.default_extent(),
            self.config.mode,
            self.config.action_params.clone(),
        )?;
        let mut path = PathSink(Vec::new());
        drive(
            self.backend.robot(),
            &mut runner,
            &mut path,
            DriveLimits::default(),
        )?;
        let outcome = runner.outcome();
        self.timing.vision_s += runner.vision_seconds();
        self.timing.actions_s += started.elapsed().as_secs_f64();
        let state = self.observe_state()?;
        let track = self.track()?;
        let before = self.last_track.take().unwrap_or(track);
        let r = reward(&self.config.reward, &before, &track, self.config.gamma);
        self.lost_streak = if track.status == TrackStatus::Lost {
            self.lost_streak + 1
        } else {
            0
        };
        let terminated = r.goal_reached || r.left_workspace;
        let truncated = !terminated && self.lost_streak >= self.config.lost_limit;
        self.running = !(terminated || truncated);
        self.last_track = Some(track);
        Ok(Step {
            state,
            reward: r.value,
            terminated,
            truncated,
            info: Info {
                track,
                outcome,
                ground_truth: self.backend.robot().ground_truth(),
                path: path.0,
                goal_reached: r.goal_reached,
                left_workspace: r.left_workspace && !r.goal_reached,
                zenith: self.last_zenith.clone(),
            },
        })
    }

    /// Marks the episode as ended from outside (the time limit).
    pub fn end_episode(&mut self) {
        self.running = false;
    }

    /// Head back to the walking pose, stand, and the state of the last frame.
    fn observe_state(&mut self) -> Result<Vec<f32>, EnvError> {
        let started = Instant::now();
        let settle = self.config.settle_frames.max(1);
        self.backend.camera_needed(settle == 1);
        let robot = self.backend.robot();
        robot.send_walk(WalkCommand::STOP)?;
        robot.send_head(HeadCommand::from_angles_rad(0.0, 0.0, 0.0))?;
        let mut observation: Observation = robot.next_observation()?;
        for k in 1..settle {
            if k + 1 == settle {
                self.backend.camera_needed(true);
            }
            observation = self.backend.robot().next_observation()?;
        }
        let encoding = Instant::now();
        let state = self.encoder.encode(&observation);
        self.timing.encoding_s += encoding.elapsed().as_secs_f64();
        self.last_observation = Some(observation);
        self.timing.state_s += started.elapsed().as_secs_f64();
        Ok(state)
    }

    fn track(&mut self) -> Result<Track, EnvError> {
        let started = Instant::now();
        let frame = self.backend.zenith_frame()?;
        let tracker = Instant::now();
        let track = self.tracker.track(&frame);
        self.timing.tracker_s += tracker.elapsed().as_secs_f64();
        self.last_zenith = Some(frame);
        self.timing.tracking_s += started.elapsed().as_secs_f64();
        Ok(track)
    }
}

/// Gymnasium's `TimeLimit`: truncates an episode after `max_steps` actions (the thesis's
/// maxIterations = 100).
#[derive(Debug)]
pub struct TimeLimit {
    /// The limit.
    pub max_steps: u32,
    steps: u32,
}

impl TimeLimit {
    /// A limit of `max_steps` actions.
    pub fn new(max_steps: u32) -> Self {
        Self {
            max_steps,
            steps: 0,
        }
    }

    /// A new episode.
    pub fn reset(&mut self) {
        self.steps = 0;
    }

    /// Counts a step; sets `truncated` when the limit is reached and the step did not
    /// terminate.
    pub fn apply(&mut self, step: &mut Step) {
        self.steps += 1;
        if self.steps >= self.max_steps && !step.terminated {
            step.truncated = true;
        }
    }

    /// Steps so far in this episode.
    pub fn steps(&self) -> u32 {
        self.steps
    }
}
