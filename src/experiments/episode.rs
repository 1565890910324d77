//! One action in the simulator, with its ground-truth path: the unit of the control
//! experiments.
//!
//! ```text
//!   Simulator(world, seed) ─▶ SimRobot (+ Renderer for closed loop) ─▶ PathRecorder ─▶ drive(ActionRunner)
//!                                                                        └─▶ ground truth of every frame
//! ```
//!
//! Open-loop actions run on the physics alone (no renderer, no vision), so they cost almost
//! nothing; closed-loop ones render every frame. The renderer is passed in and handed back, so
//! an experiment builds it once per world.

use std::time::Instant;

use super::ExperimentError;
use crate::control::{Action, ActionParams, ActionReport, ActionRunner, LoopMode};
use crate::recording::{DriveError, DriveLimits, TrajectoryWriter, drive};
use crate::render::Renderer;
use crate::robot::{GroundTruth, HeadCommand, Observation, Robot, RobotError, WalkCommand};
use crate::sim::Simulator;
use crate::sim_robot::SimRobot;
use crate::vision::CameraIntrinsics;
use crate::world::World;

/// The actions' default parameters with what the world file says about the robot: the camera's
/// intrinsics, the body's pitch, the walk's maxima and acceleration limits (on a real robot:
/// Tekkotsu's calibration and walk.prm).
pub fn action_params_for_world(world: &World) -> ActionParams {
    let mut params = ActionParams::default();
    let c = &world.robot_camera;
    params.vision.camera = CameraIntrinsics {
        fx: c.fx as f32,
        fy: c.fy as f32,
        cx: c.cx as f32,
        cy: c.cy as f32,
    };
    params.turn.geometry.body_pitch_rad = world.robot.body_pitch_rad;
    let w = &world.walk;
    params.odometry.max_forward_m_per_s = w.max_forward_m_per_s;
    params.odometry.max_backward_m_per_s = w.max_backward_m_per_s;
    params.odometry.max_turn_rad_per_s = w.max_turn_rad_per_s;
    params.odometry.accel_m_per_s2 = w.accel_m_per_s2;
    params.odometry.turn_accel_rad_per_s2 = w.turn_accel_rad_per_s2;
    params
}

/// What one action did, with ground truth.
#[derive(Debug, Clone, PartialEq)]
pub struct Episode {
    /// The episode's seed.
    pub seed: u64,
    /// The perturbed start pose (x, y, yaw).
    pub start: (f64, f64, f64),
    /// Ground truth at every frame (row 0 first).
    pub path: Vec<GroundTruth>,
    /// The action's own account.
    pub report: ActionReport,
    /// Frames in which the robot touched a wall.
    pub contact_frames: u32,
    /// Wall-clock seconds the episode took (not a result).
    pub wall_s: f64,
}

impl Episode {
    /// The last ground truth.
    pub fn final_truth(&self) -> GroundTruth {
        *self.path.last().expect("an episode has frame 0")
    }

    /// The final pose in the start pose's frame: (along, lateral (+ left), heading change),
    /// metres and radians.
    pub fn final_in_start_frame(&self) -> (f64, f64, f64) {
        let (x0, y0, yaw0) = self.start;
        let t = self.final_truth();
        let (c, s) = (yaw0.cos(), yaw0.sin());
        let (dx, dy) = (t.x_m - x0, t.y_m - y0);
        (
            c * dx + s * dy,
            -s * dx + c * dy,
            crate::sim::wrap_angle(t.yaw_rad - yaw0),
        )
    }

    /// Whether the robot touched a wall at any frame.
    pub fn touched_a_wall(&self) -> bool {
        self.contact_frames > 0 || self.final_truth().contact_onsets > 0
    }
}

/// A robot that keeps the ground truth of every observation it hands out.
struct PathRecorder<'a, R: Robot> {
    robot: &'a mut R,
    path: Vec<GroundTruth>,
}

impl<R: Robot> Robot for PathRecorder<'_, R> {
    fn send_walk(&mut self, command: WalkCommand) -> Result<(), RobotError> {
        self.robot.send_walk(command)
    }
    fn send_head(&mut self, command: HeadCommand) -> Result<(), RobotError> {
        self.robot.send_head(command)
    }
    fn next_observation(&mut self) -> Result<Observation, RobotError> {
        let o = self.robot.next_observation()?;
        if let Some(t) = self.robot.ground_truth() {
            self.path.push(t);
        }
        Ok(o)
    }
    fn ground_truth(&self) -> Option<GroundTruth> {
        self.robot.ground_truth()
    }
}

/// Runs `action` of `extent` in `mode` from the world's (perturbed) start pose with `seed`.
/// Closed loop needs the renderer (`Some`); it is handed back either way.
#[allow(clippy::too_many_arguments)]
pub fn run_episode(
    world: &World,
    seed: u64,
    action: Action,
    extent: f64,
    mode: LoopMode,
    params: &ActionParams,
    renderer: Option<Renderer>,
) -> Result<(Episode, Option<Renderer>), ExperimentError> {
    let started = Instant::now();
    let sim = Simulator::new(world, seed)?;
    let start = sim.start_pose();
    // Open loop needs no images: it runs on the physics alone and the renderer waits.
    let (mut robot, spare) = match (mode, renderer) {
        (LoopMode::Closed, Some(r)) => (SimRobot::with_renderer(sim, r), None),
        (_, r) => (SimRobot::new(sim), r),
    };
    let episode = record(
        &mut robot, start, seed, action, extent, mode, params, started,
    )?;
    Ok((episode, robot.take_renderer().or(spare)))
}

#[allow(clippy::too_many_arguments)]
fn record(
    robot: &mut SimRobot,
    start: (f64, f64, f64),
    seed: u64,
    action: Action,
    extent: f64,
    mode: LoopMode,
    params: &ActionParams,
    started: Instant,
) -> Result<Episode, ExperimentError> {
    let mut runner = ActionRunner::new(action, extent, mode, params.clone())?;
    let mut recorder = PathRecorder {
        robot,
        path: Vec::new(),
    };
    let mut sink = TrajectoryWriter::with_extra_columns(std::io::sink(), &["phase"])
        .map_err(DriveError::Write)?;
    let outcome = drive(
        &mut recorder,
        &mut runner,
        &mut sink,
        DriveLimits::default(),
    )?;
    Ok(Episode {
        seed,
        start,
        path: recorder.path,
        report: runner.report(),
        contact_frames: outcome.contact_frames,
        wall_s: started.elapsed().as_secs_f64(),
    })
}
