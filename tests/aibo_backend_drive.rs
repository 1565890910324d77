//! `drive --backend aibo` over loopback TCP against `fake-aibo --lockstep` gives a
//! `trajectory.csv` byte-identical to `drive --backend sim` with the same world and seed; against
//! a free-running `fake-aibo` it drives in real time with empty pose columns.

use std::path::Path;
use std::process::Command;

mod common;

use common::fake_aibo::{BIN, FakeAiboProcess, aibo_nav, assert_success, csv_rows};

/// Runs `aibo-nav drive ARGS --out OUT` and checks that it succeeded.
fn drive(args: &[&str], out: &Path, fake: &FakeAiboProcess) {
    let mut full = vec!["drive"];
    full.extend_from_slice(args);
    assert_success(
        &aibo_nav(&full, out),
        &format!("drive {args:?}"),
        Some(fake),
    );
}

fn same_trajectory_over_the_bridge(seed: &str, script: &str, offset: &str) {
    let fake = FakeAiboProcess::start(&["--lockstep", "--seed", seed, "--port-offset", offset]);
    let dir = tempfile::tempdir().unwrap();
    let (sim, aibo) = (dir.path().join("sim"), dir.path().join("aibo"));
    drive(&["--seed", seed, "--cmd", script], &sim, &fake);
    drive(
        &[
            "--seed",
            seed,
            "--cmd",
            script,
            "--backend",
            "aibo",
            "--addr",
            "127.0.0.1",
            "--port-offset",
            offset,
        ],
        &aibo,
        &fake,
    );
    drop(fake);
    let a = std::fs::read(sim.join("trajectory.csv")).unwrap();
    let b = std::fs::read(aibo.join("trajectory.csv")).unwrap();
    let text = String::from_utf8_lossy(&b);
    let first_row = text.lines().nth(1).unwrap();
    assert!(
        !first_row.contains(",,"),
        "lockstep rows carry ground truth: {first_row}"
    );
    assert!(text.lines().count() > 60);
    assert!(
        a == b,
        "trajectories differ:\n{}\n---\n{}",
        String::from_utf8_lossy(&a),
        text
    );
}

#[test]
fn a_scripted_drive_over_the_bridge_is_byte_identical_to_the_simulator() {
    same_trajectory_over_the_bridge(
        "3",
        "walk 1,0,0 for 2s; walk 0,0,0.5 for 1s; head pan=30 tilt=-20; walk 0.5,0.2,0 for 1s; wait 500ms",
        "10100",
    );
}

#[test]
fn a_drive_into_a_wall_over_the_bridge_is_byte_identical_to_the_simulator() {
    same_trajectory_over_the_bridge("11", "walk 0,0,1 for 800ms; walk 1,0,0 for 3s", "10200");
}

#[test]
fn a_free_running_drive_over_the_bridge_runs_with_empty_pose_columns() {
    let fake = FakeAiboProcess::start(&["--port-offset", "10300"]);
    let dir = tempfile::tempdir().unwrap();
    drive(
        &[
            "--cmd",
            "walk 1,0,0 for 1s",
            "--backend",
            "aibo",
            "--addr",
            "127.0.0.1",
            "--port-offset",
            "10300",
        ],
        dir.path(),
        &fake,
    );
    let text = std::fs::read_to_string(dir.path().join("trajectory.csv")).unwrap();
    let rows = csv_rows(&text);
    assert!(rows.len() >= 31, "{} rows", rows.len());
    let mut last_t = -1.0;
    for cols in &rows {
        let row = cols.join(",");
        assert_eq!((cols[1], cols[2], cols[3]), ("", "", ""), "{row}");
        let t: f64 = cols[0].parse().unwrap();
        assert!(t > last_t, "{row}");
        last_t = t;
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["backend"], "aibo");
    assert!(summary["final_pose"].is_null());
}

#[test]
fn the_aibo_backend_requires_an_address() {
    let result = Command::new(BIN)
        .args([
            "drive",
            "--cmd",
            "wait 1s",
            "--out",
            "x",
            "--backend",
            "aibo",
        ])
        .output()
        .unwrap();
    assert!(!result.status.success());
    assert!(String::from_utf8_lossy(&result.stderr).contains("--addr"));
}
