//! Guards `SimRobot` as a `Robot`: the first observation is frame 0 at t = 0 without stepping,
//! each later one advances one camera frame; ground truth is always there; the walk's dead-man
//! stop fires 3 s after the last command sent through the interface.

use aibo_nav::robot::{HeadCommand, Robot, WalkCommand};
use aibo_nav::sim::Simulator;
use aibo_nav::sim_robot::SimRobot;

mod common;

#[test]
fn observations_start_at_frame_zero_and_advance_one_frame_each() {
    let sim = Simulator::new(&common::world("tmaze"), 0).unwrap();
    let start = sim.ground_truth();
    let mut robot = SimRobot::new(sim);
    let o0 = robot.next_observation().unwrap();
    assert_eq!((o0.frame, o0.timestamp_ms), (0, 0));
    assert!(o0.image.is_none());
    assert_eq!(robot.ground_truth(), Some(start));
    assert_eq!(robot.simulator().time_s(), 0.0);
    let o1 = robot.next_observation().unwrap();
    assert_eq!((o1.frame, o1.timestamp_ms), (1, 33));
    let o2 = robot.next_observation().unwrap();
    assert_eq!((o2.frame, o2.timestamp_ms), (2, 67));
    for _ in 0..28 {
        robot.next_observation().unwrap();
    }
    let o30 = robot.next_observation().unwrap();
    assert_eq!((o30.frame, o30.timestamp_ms), (31, 1033));
}

#[test]
fn commands_go_through_the_wire_mapping() {
    let mut robot = SimRobot::new(Simulator::new(&common::world("empty"), 0).unwrap());
    robot.next_observation().unwrap();
    robot
        .send_head(HeadCommand {
            tilt: -0.5,
            pan: 0.25,
            nod: 1.0,
        })
        .unwrap();
    robot.send_walk(WalkCommand::new(1.0, 0.0, 0.0)).unwrap();
    let mut o = robot.next_observation().unwrap();
    for _ in 0..30 {
        o = robot.next_observation().unwrap();
    }
    assert!((o.head.tilt_rad.to_degrees() + 37.5).abs() < 1e-3);
    assert!((o.head.pan_rad.to_degrees() - 22.0).abs() < 1e-3);
    assert!((o.head.nod_rad.to_degrees() - 45.0).abs() < 1e-3);
    let t = robot.ground_truth().unwrap();
    assert!(t.x_m > robot.simulator().start_pose().0 + 0.1);
}

#[test]
fn the_walk_stops_three_seconds_after_the_last_command() {
    let world = common::world("empty").without_noise();
    let mut robot = SimRobot::new(Simulator::new(&world, 0).unwrap());
    robot.next_observation().unwrap();
    robot.send_walk(WalkCommand::new(1.0, 0.0, 0.0)).unwrap();
    let x_at = |robot: &mut SimRobot, frames: u32| {
        for _ in 0..frames {
            robot.next_observation().unwrap();
        }
        robot.ground_truth().unwrap().x_m
    };
    let x1 = x_at(&mut robot, 60); // 2 s: walking
    let x2 = x_at(&mut robot, 15); // 2.5 s: still walking
    assert!(x2 - x1 > 0.07, "{x1} → {x2}");
    let x3 = x_at(&mut robot, 30); // 3.5 s: stopped (0.32 s to decelerate)
    let x4 = x_at(&mut robot, 30); // 4.5 s
    assert_eq!(x3, x4, "still moving after the dead-man stop");
    // Walked about 3 s at 160 mm/s.
    let walked = x4 - world.start.x_m;
    assert!((walked - 0.48).abs() < 0.01, "{walked}");
}
