//! Guards determinism of rendered drives: the same world, seed and script render byte-identical
//! robot frames, zenith frames and GIF on the same machine (in process and through
//! `aibo-nav drive --frames`), and rendering does not change the physics (the trajectory is the
//! same with and without `--frames`).

mod common;

use std::path::Path;
use std::process::Command;

use aibo_nav::render::Renderer;
use aibo_nav::robot::{HeadCommand, Robot, WalkCommand};
use aibo_nav::sim::Simulator;
use aibo_nav::sim_robot::SimRobot;

const SCRIPT: &str = "walk 1,0,0 for 1s; head pan=30 tilt=-10; walk 0.5,0,0.6 for 0.5s";

/// Every observation's image and every 10th zenith view of a short drive, with a fresh
/// renderer (so that texture generation is covered too).
fn drive_images(seed: u64) -> (Vec<Vec<u8>>, Vec<Vec<u8>>) {
    let world = common::render::world_file("worlds/tmaze.ron");
    let g = common::render::gpu();
    let renderer = Renderer::new(
        &g.device,
        &g.queue,
        &world,
        &common::render::repo().join("worlds"),
    )
    .unwrap();
    let mut robot = SimRobot::with_renderer(Simulator::new(&world, seed).unwrap(), renderer);
    let (mut robot_frames, mut zenith_frames) = (Vec::new(), Vec::new());
    for k in 0..45 {
        let observation = robot.next_observation().unwrap();
        robot_frames.push(observation.image.unwrap().into_pixels());
        if k % 10 == 0 {
            zenith_frames.push(robot.render_zenith().unwrap().unwrap().into_raw());
        }
        robot
            .send_walk(WalkCommand::new(1.0, 0.0, if k > 20 { 0.6 } else { 0.0 }))
            .unwrap();
        if k == 25 {
            robot
                .send_head(HeadCommand::from_angles_rad(-0.2, 0.5, 0.1))
                .unwrap();
        }
    }
    (robot_frames, zenith_frames)
}

#[test]
fn the_same_drive_renders_byte_identical_frames_in_process() {
    let (a_robot, a_zenith) = drive_images(3);
    let (b_robot, b_zenith) = drive_images(3);
    assert_eq!(a_robot.len(), 45);
    for (k, (a, b)) in a_robot.iter().zip(&b_robot).enumerate() {
        assert!(a == b, "robot frame {k} differs");
    }
    assert!(a_zenith == b_zenith, "zenith frames differ");
    // A different seed perturbs the start pose, and the frames with it.
    let (c_robot, _) = drive_images(4);
    assert!(
        a_robot[0] != c_robot[0],
        "seed 4 starts elsewhere than seed 3"
    );
}

fn drive_cli(out: &Path, frames: bool) {
    let mut c = Command::new(env!("CARGO_BIN_EXE_aibo-nav"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["drive", "--seed", "5", "--cmd", SCRIPT, "--out"])
        .arg(out);
    if frames {
        c.arg("--frames");
    }
    let output = c.output().unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

fn files_under(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    files.sort();
    files
}

#[test]
fn drive_frames_are_byte_identical_and_leave_the_trajectory_alone() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, plain) = (
        dir.path().join("a"),
        dir.path().join("b"),
        dir.path().join("plain"),
    );
    drive_cli(&a, true);
    drive_cli(&b, true);
    drive_cli(&plain, false);
    let rows = std::fs::read_to_string(a.join("trajectory.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    let frames = files_under(&a.join("frames"));
    assert_eq!(
        frames.len(),
        2 * rows,
        "a robot and a zenith frame per trajectory row"
    );
    assert_eq!(frames[0].0, "robot_00000.png");
    assert_eq!(
        frames.last().unwrap().0,
        format!("zenith_{:05}.png", rows - 1)
    );
    assert!(
        frames == files_under(&b.join("frames")),
        "frames differ between identical drives"
    );
    let gif = std::fs::read(a.join("zenith.gif")).unwrap();
    assert!(gif.starts_with(b"GIF89a") && gif == std::fs::read(b.join("zenith.gif")).unwrap());
    let trajectory = std::fs::read(a.join("trajectory.csv")).unwrap();
    assert_eq!(
        trajectory,
        std::fs::read(plain.join("trajectory.csv")).unwrap(),
        "--frames changed the physics"
    );
}
