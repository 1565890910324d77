//! Guards the keep-alive: command sources (a script, an action) send each command once, and the
//! drive loop sends an unchanged walk, and an unchanged head, again every second of observation
//! timestamps (30 frames), so the walk's 3 s dead-man stop never fires and a head that something
//! moved away (5.x's head motion does not hold its target) goes back.

use aibo_nav::control::{Action, ActionParams, ActionRunner, LoopMode};
use aibo_nav::recording::{CommandSource, DriveLimits, Script, TrajectoryWriter, drive};
use aibo_nav::robot::{GroundTruth, HeadCommand, Observation, Robot, RobotError, WalkCommand};
use aibo_nav::sim::Simulator;
use aibo_nav::sim_robot::SimRobot;

mod common;

/// The simulator, noting after which observation (0 = row 0) each command went out.
struct Sent {
    robot: SimRobot,
    observations: u32,
    walks: Vec<u32>,
    heads: Vec<u32>,
}

impl Robot for Sent {
    fn send_walk(&mut self, command: WalkCommand) -> Result<(), RobotError> {
        self.walks.push(self.observations - 1);
        self.robot.send_walk(command)
    }
    fn send_head(&mut self, command: HeadCommand) -> Result<(), RobotError> {
        self.heads.push(self.observations - 1);
        self.robot.send_head(command)
    }
    fn next_observation(&mut self) -> Result<Observation, RobotError> {
        self.observations += 1;
        self.robot.next_observation()
    }
    fn ground_truth(&self) -> Option<GroundTruth> {
        self.robot.ground_truth()
    }
}

fn drive_empty_world(source: &mut dyn CommandSource, max_frames: Option<u32>) -> Sent {
    let world = common::world("empty");
    let mut robot = Sent {
        robot: SimRobot::new(Simulator::new(&world, 0).expect("simulator")),
        observations: 0,
        walks: Vec::new(),
        heads: Vec::new(),
    };
    let mut writer = TrajectoryWriter::with_extra_columns(std::io::sink(), source.extra_columns())
        .expect("header");
    drive(&mut robot, source, &mut writer, DriveLimits { max_frames }).expect("drive");
    robot
}

#[test]
fn a_held_script_walk_is_sent_again_every_second() {
    let script = Script::parse("walk 1,0,0 for 2.5s; head pan=10; wait 100ms").unwrap();
    let sent = drive_empty_world(&mut script.player(), None);
    assert_eq!(sent.observations, 79, "78 decisions, then the last row");
    assert_eq!(sent.walks, vec![0, 30, 60]);
    assert_eq!(sent.heads, vec![75]);
}

#[test]
fn a_held_script_head_is_sent_again_every_second() {
    let script = Script::parse("head pan=10; wait 2.5s").unwrap();
    let sent = drive_empty_world(&mut script.player(), None);
    assert_eq!(sent.heads, vec![0, 30, 60]);
}

#[test]
fn an_actions_unchanged_walk_is_sent_again_every_thirty_frames() {
    // 2 m open loop: the same command for ≈ 12 s.
    let mut runner = ActionRunner::new(
        Action::Forward,
        2.0,
        LoopMode::Open,
        ActionParams::default(),
    )
    .unwrap();
    let sent = drive_empty_world(&mut runner, Some(200));
    let expected: Vec<u32> = (0..200).step_by(30).collect();
    assert_eq!(sent.walks, expected);
}
