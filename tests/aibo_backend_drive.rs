//! `drive --backend aibo` over loopback TCP against `fake-aibo --lockstep` gives a
//! `trajectory.csv` byte-identical to `drive --backend sim` with the same world and seed; against
//! a free-running `fake-aibo` it drives in real time with empty pose columns.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_aibo-nav");

/// A `fake-aibo` process, killed when dropped.
struct FakeAibo(Child);

impl FakeAibo {
    /// Starts `fake-aibo` and waits for its "listening" line (it prints it once bound).
    fn start(args: &[&str]) -> Self {
        let mut child = Command::new(BIN)
            .arg("fake-aibo")
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        assert!(line.contains("listening on"), "fake-aibo said {line:?}");
        FakeAibo(child)
    }
}

impl Drop for FakeAibo {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn drive(args: &[&str], out: &Path) {
    let result = Command::new(BIN)
        .arg("drive")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(
        result.status.success(),
        "drive {args:?} failed: {}",
        String::from_utf8_lossy(&result.stderr)
    );
}

fn same_trajectory_over_the_bridge(seed: &str, script: &str, offset: &str) {
    let fake = FakeAibo::start(&["--lockstep", "--seed", seed, "--port-offset", offset]);
    let dir = tempfile::tempdir().unwrap();
    let (sim, aibo) = (dir.path().join("sim"), dir.path().join("aibo"));
    drive(&["--seed", seed, "--cmd", script], &sim);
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
        "30100",
    );
}

#[test]
fn a_drive_into_a_wall_over_the_bridge_is_byte_identical_to_the_simulator() {
    same_trajectory_over_the_bridge("11", "walk 0,0,1 for 800ms; walk 1,0,0 for 3s", "30200");
}

#[test]
fn a_free_running_drive_over_the_bridge_runs_with_empty_pose_columns() {
    let _fake = FakeAibo::start(&["--port-offset", "30300"]);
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
            "30300",
        ],
        dir.path(),
    );
    let text = std::fs::read_to_string(dir.path().join("trajectory.csv")).unwrap();
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert!(rows.len() >= 31, "{} rows", rows.len());
    let mut last_t = -1.0;
    for row in &rows {
        let cols: Vec<&str> = row.split(',').collect();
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
