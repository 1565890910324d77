//! Helpers shared by the integration tests: world files, drives into memory.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use aibo_nav::recording::{DriveLimits, DriveOutcome, Script, TrajectoryWriter, drive};
use aibo_nav::sim::Simulator;
use aibo_nav::sim_robot::SimRobot;
use aibo_nav::world::World;

pub mod fake_aibo;
pub mod render;
pub mod snapshot;

/// A file of the repository.
pub fn repo_path(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(relative)
}

/// Loads `worlds/NAME.ron`.
pub fn world(name: &str) -> World {
    World::load(repo_path(&format!("worlds/{name}.ron"))).expect("committed world loads")
}

/// The text of `worlds/NAME.ron`.
pub fn world_text(name: &str) -> String {
    std::fs::read_to_string(repo_path(&format!("worlds/{name}.ron"))).expect("world file")
}

/// Parses world text as if it were `name`.
pub fn parse(text: &str) -> Result<World, aibo_nav::world::WorldError> {
    World::from_ron_str(text, Path::new("test.ron"))
}

/// Drives the simulator with a script; returns the CSV bytes, the outcome and the simulator.
pub fn drive_script(world: &World, seed: u64, script: &str) -> (Vec<u8>, DriveOutcome, Simulator) {
    let script = Script::parse(script).expect("script parses");
    let mut robot = SimRobot::new(Simulator::new(world, seed).expect("simulator"));
    let mut writer = TrajectoryWriter::new(Vec::new()).expect("header");
    let outcome = drive(
        &mut robot,
        &mut script.player(),
        &mut writer,
        DriveLimits::default(),
    )
    .expect("drive");
    let (bytes, _) = writer.finish().expect("finish");
    (bytes, outcome, robot.into_simulator())
}

/// Signed lateral offset of (x, y) from the line through (x0, y0) with heading `yaw0`.
pub fn lateral_offset_m(start: (f64, f64, f64), x: f64, y: f64) -> f64 {
    let (x0, y0, yaw0) = start;
    -(x - x0) * yaw0.sin() + (y - y0) * yaw0.cos()
}

/// Angle difference a − b wrapped to (−π, π].
pub fn angle_diff(a: f64, b: f64) -> f64 {
    aibo_nav::sim::wrap_angle(a - b)
}
