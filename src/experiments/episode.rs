//! One action in the simulator, with its ground-truth path: the unit of the control
//! experiments.
//!
//! ```text
//!   Simulator(world, seed) ─▶ SimRobot (+ Renderer for closed loop) ─▶ drive(ActionRunner)
//!                                                            rows ─▶ PathSink: ground truth of every frame
//! ```
//!
//! Open-loop actions run on the physics alone (no renderer, no vision), so they cost almost
//! nothing; closed-loop ones render every frame. The renderer is passed in and handed back, so
//! an experiment builds it once per world: [`prepare`] loads a [`ControlConfig`]'s world and
//! builds that renderer and the actions' parameters, for both control experiments.

use std::path::PathBuf;
use std::time::Instant;

use super::ExperimentError;
use crate::control::{Action, ActionParams, ActionReport, ActionRunner, LoopMode, ViewingPose};
use crate::recording::{DriveLimits, TrajectoryRow, TrajectorySink, drive};
use crate::render::{Gpu, Renderer};
use crate::robot::GroundTruth;
use crate::sim::Simulator;
use crate::sim_robot::SimRobot;
use crate::vision::CameraIntrinsics;
use crate::world::World;

/// The actions' default parameters with what the world file says about the robot: the camera's
/// intrinsics, the body's pitch (for the turn's geometry and its levelled viewing pose), the walk's maxima and acceleration limits (on a real robot:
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
    params.turn_pose = ViewingPose::level(world.robot.body_pitch_rad);
    let w = &world.walk;
    params.odometry.max_forward_m_per_s = w.max_forward_m_per_s;
    params.odometry.max_backward_m_per_s = w.max_backward_m_per_s;
    params.odometry.max_turn_rad_per_s = w.max_turn_rad_per_s;
    params.odometry.accel_m_per_s2 = w.accel_m_per_s2;
    params.odometry.turn_accel_rad_per_s2 = w.turn_accel_rad_per_s2;
    params
}

/// What a control experiment (`forward-control`, `turn-control`) runs.
#[derive(Debug, Clone)]
pub struct ControlConfig {
    /// The world: a file or a built-in name (default: `tmaze`, [`crate::world::DEFAULT_WORLD`]).
    pub world_file: PathBuf,
    /// Runs per mode (forward-control; the thesis: 50), or per angle and mode (turn-control;
    /// the thesis: 20).
    pub runs: usize,
    /// The first run's seed: run i of forward-control uses `seed + i`, run j of turn-control's
    /// angle i uses `seed + i·runs + j`.
    pub seed: u64,
    /// The actions' parameters (`None`: the defaults, with the world's camera and walk).
    pub params: Option<ActionParams>,
}

/// What a control experiment's episodes share: the world, its renderer, the actions'
/// parameters.
#[derive(Debug)]
pub struct Prepared {
    /// The world of the config's file.
    pub world: World,
    /// The renderer of that world (`Some`; [`run_episode`] takes it and hands it back).
    pub renderer: Option<Renderer>,
    /// The config's parameters, or [`action_params_for_world`].
    pub params: ActionParams,
}

/// Loads the config's world, builds its renderer on `gpu`, and settles the parameters.
pub fn prepare(config: &ControlConfig, gpu: &Gpu) -> Result<Prepared, ExperimentError> {
    let crate::world::ResolvedWorld { world, assets, .. } =
        crate::world::resolve(&config.world_file)?;
    let renderer = Some(Renderer::new(&gpu.device, &gpu.queue, &world, assets)?);
    let params = config
        .params
        .clone()
        .unwrap_or_else(|| action_params_for_world(&world));
    Ok(Prepared {
        world,
        renderer,
        params,
    })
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
        let (c, s) = (libm::cos(yaw0), libm::sin(yaw0));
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

/// Keeps the ground truth of every row, formatting nothing: the episode's path.
struct PathSink(Vec<GroundTruth>);

impl TrajectorySink for PathSink {
    fn write_row_with(&mut self, row: &TrajectoryRow<'_>, _extra: &[&str]) -> std::io::Result<()> {
        if let Some(t) = row.ground_truth {
            self.0.push(t);
        }
        Ok(())
    }
}

/// One action to run: in `world` from its start pose, perturbed by `seed`.
#[derive(Debug, Clone, Copy)]
pub struct EpisodeSpec<'a> {
    /// The world.
    pub world: &'a World,
    /// The episode's seed (start pose, walk errors, sensor noise).
    pub seed: u64,
    /// The action.
    pub action: Action,
    /// Its extent (metres or radians).
    pub extent: f64,
    /// Closed or open loop.
    pub mode: LoopMode,
    /// The actions' parameters.
    pub params: &'a ActionParams,
}

/// Runs the episode of `spec`. Closed loop needs the renderer (`Some`); it is handed back
/// either way (open loop runs on the physics alone and the renderer waits).
pub fn run_episode(
    spec: &EpisodeSpec<'_>,
    renderer: Option<Renderer>,
) -> Result<(Episode, Option<Renderer>), ExperimentError> {
    let started = Instant::now();
    let sim = Simulator::new(spec.world, spec.seed)?;
    let start = sim.start_pose();
    let (mut robot, spare) = match (spec.mode, renderer) {
        (LoopMode::Closed, Some(r)) => (SimRobot::with_renderer(sim, r), None),
        (_, r) => (SimRobot::new(sim), r),
    };
    let mut runner = ActionRunner::new(spec.action, spec.extent, spec.mode, spec.params.clone())?;
    let episode = record(&mut robot, &mut runner, start, spec.seed, started)?;
    Ok((episode, robot.take_renderer().or(spare)))
}

fn record(
    robot: &mut SimRobot,
    runner: &mut ActionRunner,
    start: (f64, f64, f64),
    seed: u64,
    started: Instant,
) -> Result<Episode, ExperimentError> {
    let mut path = PathSink(Vec::new());
    let outcome = drive(robot, runner, &mut path, DriveLimits::default())?;
    Ok(Episode {
        seed,
        start,
        path: path.0,
        report: runner.report(),
        contact_frames: outcome.contact_frames,
        wall_s: started.elapsed().as_secs_f64(),
    })
}
