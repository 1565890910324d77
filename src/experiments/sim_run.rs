//! Rendered simulated runs for the experiments: the robot walks or turns by a schedule of walk
//! commands, and every camera frame is kept with its ground truth (the camera's pose, and, when
//! asked, the depth along the optical axis).

use nalgebra::Isometry3;

use crate::robot::{GroundTruth, HeadCommand, Observation, Robot, WalkCommand};
use crate::sim_robot::{SimRobot, SimRobotError};
use crate::vision::CameraIntrinsics;
use crate::world::{Assets, World};

use super::ExperimentError;

/// One camera frame of a run.
#[derive(Debug, Clone)]
pub struct SimFrame {
    /// What the robot's link carries (image included).
    pub observation: Observation,
    /// The camera's true pose (computer-vision frame; the gait's motion included).
    pub world_from_camera: Isometry3<f64>,
    /// The body's true pose.
    pub ground_truth: GroundTruth,
    /// Depth along the optical axis (metres, row-major; infinite where nothing was drawn), when
    /// the run keeps it.
    pub depth_m: Option<Vec<f32>>,
}

/// A simulated robot with a renderer attached ([`SimRobot::rendering`]).
pub fn rendering_robot(
    world: &World,
    assets: impl Into<Assets>,
    seed: u64,
) -> Result<SimRobot, ExperimentError> {
    SimRobot::rendering(world, assets, seed).map_err(|e| match e {
        SimRobotError::Sim(e) => ExperimentError::Sim(e),
        SimRobotError::Render(e) => ExperimentError::Render(e),
    })
}

/// The vision module's intrinsics from the world's robot camera.
pub fn intrinsics(world: &World) -> CameraIntrinsics {
    let c = &world.robot_camera;
    CameraIntrinsics {
        fx: c.fx as f32,
        fy: c.fy as f32,
        cx: c.cx as f32,
        cy: c.cy as f32,
    }
}

/// Runs `frames` camera frames, sending `command(k)` after frame k, and keeps every frame (with
/// its depth when `with_depth`). Frame 0 is the start, before any command.
pub fn record(
    robot: &mut SimRobot,
    frames: usize,
    with_depth: bool,
    mut command: impl FnMut(usize) -> WalkCommand,
) -> Result<Vec<SimFrame>, ExperimentError> {
    record_with_head(robot, frames, with_depth, |k, _| (command(k), None))
}

/// As [`record`], with a head command too: `command(k, frame k)` gives the walk command and,
/// where `Some`, a head command to send after frame k.
pub fn record_with_head(
    robot: &mut SimRobot,
    frames: usize,
    with_depth: bool,
    mut command: impl FnMut(usize, &SimFrame) -> (WalkCommand, Option<HeadCommand>),
) -> Result<Vec<SimFrame>, ExperimentError> {
    let mut out: Vec<SimFrame> = Vec::with_capacity(frames);
    for k in 0..frames {
        let observation = robot.next_observation()?;
        let depth_m = if with_depth {
            robot.render_robot_view()?.map(|view| view.depth_m)
        } else {
            None
        };
        out.push(SimFrame {
            observation,
            world_from_camera: robot.simulator().world_from_camera(),
            ground_truth: robot.simulator().ground_truth(),
            depth_m,
        });
        let (walk, head) = command(k, &out[k]);
        robot.send_walk(walk)?;
        if let Some(head) = head {
            robot.send_head(head)?;
        }
    }
    Ok(out)
}
