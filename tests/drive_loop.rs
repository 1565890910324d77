//! Guards the drive loop's rows: one per frame, row 0 at t = 0 before any command, the `cmd_*`
//! columns holding the walk command the robot executed on the way to the row, pose columns from
//! ground truth, and `max_frames` ending an episode early.

use aibo_nav::recording::{DriveLimits, Script, TRAJECTORY_HEADER, TrajectoryWriter, drive};
use aibo_nav::sim::Simulator;
use aibo_nav::sim_robot::SimRobot;

mod common;

fn rows(csv: &[u8]) -> Vec<Vec<String>> {
    let text = String::from_utf8(csv.to_vec()).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(TRAJECTORY_HEADER));
    lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

#[test]
fn rows_hold_the_command_in_force_on_the_way_to_them() {
    let world = common::world("empty");
    let (csv, outcome, _) =
        common::drive_script(&world, 0, "walk 0.5,0,0 for 100ms; walk 0,0,-1 for 100ms");
    let rows = rows(&csv);
    assert_eq!(rows.len(), 7);
    assert_eq!(outcome.rows, 7);
    let cmd = |r: &Vec<String>| (r[10].clone(), r[11].clone(), r[12].clone());
    let zero = (
        "0.000000".to_string(),
        "0.000000".to_string(),
        "0.000000".to_string(),
    );
    let walk = (
        "0.500000".to_string(),
        "0.000000".to_string(),
        "0.000000".to_string(),
    );
    let turn = (
        "0.000000".to_string(),
        "0.000000".to_string(),
        "-1.000000".to_string(),
    );
    assert_eq!(rows[0][0], "0.000000");
    assert_eq!(cmd(&rows[0]), zero, "row 0 comes before any command");
    for r in &rows[1..4] {
        assert_eq!(cmd(r), walk);
    }
    for r in &rows[4..7] {
        assert_eq!(cmd(r), turn);
    }
    assert_eq!(rows[6][0], "0.200000");
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r[14], k.to_string(), "frame column");
        assert!(
            !r[1].is_empty() && !r[3].is_empty(),
            "pose from ground truth"
        );
        assert_eq!(r[13], "0");
    }
    // The pose moves only after the first command.
    assert_eq!(rows[0][1], format!("{:.5}", start_x(&world)));
    assert_ne!(rows[3][1], rows[0][1]);
}

fn start_x(world: &aibo_nav::world::World) -> f64 {
    Simulator::new(world, 0).unwrap().start_pose().0
}

#[test]
fn max_frames_ends_the_episode_early() {
    let world = common::world("tmaze");
    let script = Script::parse("walk 1,0,0 for 10s").unwrap();
    let mut robot = SimRobot::new(Simulator::new(&world, 0).unwrap());
    let mut writer = TrajectoryWriter::new(Vec::new()).unwrap();
    let outcome = drive(
        &mut robot,
        &mut script.player(),
        &mut writer,
        DriveLimits {
            max_frames: Some(45),
        },
    )
    .unwrap();
    assert_eq!(outcome.rows, 46);
    assert!((outcome.sim_time_s - 1.5).abs() < 1e-12);
    assert_eq!(robot.simulator().frame(), 45);
    let (csv, _) = writer.finish().unwrap();
    assert_eq!(rows(&csv).len(), 46);
    // About 1.5 s of walking, accelerating for the first 0.3 s.
    assert!(
        (0.20..0.25).contains(&outcome.path_length_m),
        "{}",
        outcome.path_length_m
    );
}
