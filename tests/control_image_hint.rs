//! Guards the camera hint (`CommandSource::needs_image` → `Robot::hint_image_needed`): the
//! closed-loop actions tell the simulator which frames nobody will look at (a walk's ramp-up
//! before its vision starts, every action's stopping and settling), and skipping their
//! rendering changes nothing: each action, driven once on a robot that takes the hint and once
//! on one that renders every frame, walks the same path with the same decisions, estimates and
//! refusals, and the hinted one renders fewer frames.

mod common;

use aibo_nav::control::{Action, ActionReport, ActionRunner, LoopMode};
use aibo_nav::experiments::action_params_for_world;
use aibo_nav::recording::{DriveLimits, TrajectoryRow, TrajectorySink, drive};
use aibo_nav::render::Renderer;
use aibo_nav::robot::{GroundTruth, HeadCommand, Observation, Robot, RobotError, WalkCommand};
use aibo_nav::sim::Simulator;
use aibo_nav::sim_robot::SimRobot;

/// A simulated robot that counts the images its observations carry, and passes the source's
/// hint on or not.
struct Counting {
    robot: SimRobot,
    pass_hint: bool,
    observations: u32,
    images: u32,
}

impl Robot for Counting {
    fn send_walk(&mut self, command: WalkCommand) -> Result<(), RobotError> {
        self.robot.send_walk(command)
    }
    fn send_head(&mut self, command: HeadCommand) -> Result<(), RobotError> {
        self.robot.send_head(command)
    }
    fn next_observation(&mut self) -> Result<Observation, RobotError> {
        let o = self.robot.next_observation()?;
        self.observations += 1;
        self.images += o.image.is_some() as u32;
        Ok(o)
    }
    fn ground_truth(&self) -> Option<GroundTruth> {
        self.robot.ground_truth()
    }
    fn hint_image_needed(&mut self, needed: bool) {
        if self.pass_hint {
            self.robot.hint_image_needed(needed);
        }
    }
}

struct Path(Vec<GroundTruth>);

impl TrajectorySink for Path {
    fn write_row_with(&mut self, row: &TrajectoryRow<'_>, _extra: &[&str]) -> std::io::Result<()> {
        self.0.extend(row.ground_truth);
        Ok(())
    }
}

struct Run {
    path: Vec<GroundTruth>,
    report: ActionReport,
    observations: u32,
    images: u32,
}

fn run(action: Action, seed: u64, pass_hint: bool, renderer: Renderer) -> (Run, Renderer) {
    let world = common::world("tmaze");
    let sim = Simulator::new(&world, seed).unwrap();
    let mut robot = Counting {
        robot: SimRobot::with_renderer(sim, renderer),
        pass_hint,
        observations: 0,
        images: 0,
    };
    let mut runner = ActionRunner::new(
        action,
        action.default_extent(),
        LoopMode::Closed,
        action_params_for_world(&world),
    )
    .unwrap();
    let mut path = Path(Vec::new());
    drive(&mut robot, &mut runner, &mut path, DriveLimits::default()).unwrap();
    let renderer = robot.robot.take_renderer().unwrap();
    (
        Run {
            path: path.0,
            report: runner.report(),
            observations: robot.observations,
            images: robot.images,
        },
        renderer,
    )
}

#[test]
fn skipping_the_frames_nobody_looks_at_changes_nothing() {
    let world = common::world("tmaze");
    let g = common::render::gpu();
    let mut renderer =
        Renderer::new(&g.device, &g.queue, &world, &common::repo_path("worlds")).unwrap();
    for (action, seed) in [
        (Action::Forward, 3),
        (Action::Backward, 4),
        (Action::Left, 5),
        (Action::Right, 6),
    ] {
        let (every, r) = run(action, seed, false, renderer);
        let (hinted, r) = run(action, seed, true, r);
        renderer = r;
        assert_eq!(
            every.images, every.observations,
            "{action}: every frame rendered"
        );
        assert_eq!(hinted.path, every.path, "{action}: the same path");
        assert_eq!(hinted.report, every.report, "{action}: the same decisions");
        assert!(
            every.report.outcome.is_some(),
            "{action}: {:?}",
            every.report
        );
        assert!(
            every.report.estimates > 0,
            "{action}: the vision saw: {:?}",
            every.report
        );
        // The final phase (stopping, settling) is at least a frame, and a walk ramps up first.
        assert!(
            hinted.images < hinted.observations,
            "{action}: {} images of {} frames",
            hinted.images,
            hinted.observations
        );
        // Every frame the vision looked at was rendered.
        let looked = hinted.report.estimates + hinted.report.refusals;
        assert!(
            hinted.images >= looked,
            "{action}: {} images for {looked} looks",
            hinted.images
        );
    }
}
