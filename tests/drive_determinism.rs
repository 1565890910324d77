//! Guards the determinism contract of `aibo-nav drive`: the same world, seed and script give
//! byte-identical `trajectory.csv` and `summary.json`; another seed gives another drive.

use std::path::Path;
use std::process::Command;

mod common;

/// A drive that walks, turns, moves the head and meets a wall in the T-maze.
const SCRIPT: &str =
    "walk 1,0,0 for 4s; head pan=40 tilt=-20; walk 0.5,0.2,0.6 for 2s; wait 1s; walk 1,0,-1 for 3s";

fn run_drive(out: &Path, seed: u64) -> (Vec<u8>, Vec<u8>) {
    let status = Command::new(env!("CARGO_BIN_EXE_aibo-nav"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "drive",
            "--seed",
            &seed.to_string(),
            "--cmd",
            SCRIPT,
            "--out",
        ])
        .arg(out)
        .output()
        .expect("aibo-nav runs");
    assert!(
        status.status.success(),
        "drive failed: {}",
        String::from_utf8_lossy(&status.stderr)
    );
    (
        std::fs::read(out.join("trajectory.csv")).expect("trajectory.csv"),
        std::fs::read(out.join("summary.json")).expect("summary.json"),
    )
}

#[test]
fn same_seed_gives_byte_identical_outputs_and_another_seed_differs() {
    let dir = tempfile::tempdir().unwrap();
    let (csv_a, json_a) = run_drive(&dir.path().join("a"), 3);
    let (csv_b, json_b) = run_drive(&dir.path().join("b"), 3);
    assert_eq!(csv_a, csv_b, "trajectory.csv differs between two runs");
    assert_eq!(json_a, json_b, "summary.json differs between two runs");

    let (csv_c, json_c) = run_drive(&dir.path().join("c"), 4);
    assert_ne!(csv_a, csv_c, "seeds 3 and 4 gave the same trajectory");
    assert_ne!(json_a, json_c);

    // The summary names what it hashes.
    let summary: serde_json::Value = serde_json::from_slice(&json_a).unwrap();
    use sha2::Digest;
    let sha: String = sha2::Sha256::digest(&csv_a)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    assert_eq!(summary["trajectory_sha256"], sha.as_str());
    assert_eq!(summary["seed"], 3);
    assert_eq!(summary["world"], "tmaze");
    // The built-in T-maze (no --world): no file, and the hash of the text it was built from.
    assert!(summary["world_file"].is_null());
    let world_sha: String = sha2::Sha256::digest(common::world_text("tmaze"))
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    assert_eq!(summary["world_sha256"], world_sha.as_str());
    // 10 s of script: rows 0 … 300.
    assert_eq!(summary["frames"], 301);
    assert_eq!(summary["sim_time_s"], 10.0);
    for key in ["x_m", "y_m", "yaw_deg"] {
        assert!(summary["final_pose"][key].is_f64(), "final_pose.{key}");
    }
    assert!(summary["collisions"].is_u64());
}

#[test]
fn the_library_drive_is_as_deterministic_as_the_command() {
    let world = common::world("tmaze");
    let (a, _, sim_a) = common::drive_script(&world, 9, SCRIPT);
    let (b, _, sim_b) = common::drive_script(&world, 9, SCRIPT);
    assert_eq!(a, b);
    let (ga, gb) = (sim_a.ground_truth(), sim_b.ground_truth());
    assert_eq!(ga.x_m.to_bits(), gb.x_m.to_bits());
    assert_eq!(ga.y_m.to_bits(), gb.y_m.to_bits());
    assert_eq!(ga.yaw_rad.to_bits(), gb.yaw_rad.to_bits());
    assert_eq!(sim_a.observation(), sim_b.observation());
}
