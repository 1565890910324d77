//! Guards the `lost_lock` outcome: a closed-loop turn in a world with no texture anywhere
//! (walls, floor and the lab around: `tests/worlds/flat.ron`) ends as `lost_lock` within a
//! timeout, with the body held still, instead of spinning forever.

use std::process::Command;

#[test]
fn a_turn_without_texture_ends_as_lost_lock_without_spinning() {
    let dir = tempfile::tempdir().unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_aibo-nav"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "act",
            "LEFT",
            "--world",
            "tests/worlds/flat.ron",
            "--json",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(summary["outcome"], "lost_lock");
    // The head lead (a quarter second) and one second without an estimate, then the stop.
    let t = summary["sim_time_s"].as_f64().unwrap();
    assert!(t < 2.5, "ended after {t} s");
    let csv = std::fs::read_to_string(dir.path().join("trajectory.csv")).unwrap();
    let yaw: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap().parse().unwrap())
        .collect();
    let turned = yaw.last().unwrap() - yaw[0];
    assert!(turned.abs() < 3.0, "the body turned {turned}° blind");
    assert!(csv.lines().last().unwrap().ends_with(",lost_lock"));
}
