//! Guards `aibo-nav act`: the files of `drive` with `outcome` in the summary, byte-identical for
//! the same seed (closed loop included, which renders and runs the vision), different for
//! another seed; the open loop; the extent written as given; clear errors for a bad action or extent, and for `--backend aibo`
//! without `--addr` or with `--frames`.

use std::path::Path;
use std::process::{Command, Output};

fn act(args: &[&str], out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aibo-nav"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .arg("act")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

fn files(dir: &Path) -> (Vec<u8>, String) {
    (
        std::fs::read(dir.join("trajectory.csv")).unwrap(),
        std::fs::read_to_string(dir.join("summary.json")).unwrap(),
    )
}

#[test]
fn the_same_seed_gives_identical_files_and_another_seed_differs() {
    let dirs: Vec<tempfile::TempDir> = (0..3).map(|_| tempfile::tempdir().unwrap()).collect();
    for (dir, seed) in dirs.iter().zip(["4", "4", "5"]) {
        let out = act(&["FORWARD", "--seed", seed], dir.path());
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(String::from_utf8_lossy(&out.stdout).contains("completed"));
    }
    let (a, b, c) = (
        files(dirs[0].path()),
        files(dirs[1].path()),
        files(dirs[2].path()),
    );
    assert_eq!(a, b);
    assert_ne!(a.0, c.0);
    let summary: serde_json::Value = serde_json::from_str(&a.1).unwrap();
    assert_eq!(summary["outcome"], "completed");
    assert_eq!(summary["seed"], 4);
    // 0.3 m by odometry: the true distance differs by the walk's speed gain only.
    let x = summary["final_pose"]["x_m"].as_f64().unwrap();
    assert!((x - (-1.2 + 0.3)).abs() < 0.05, "{x}");
    let csv = String::from_utf8(a.0).unwrap();
    assert!(csv.lines().next().unwrap().ends_with(",phase"));
    assert!(
        csv.lines()
            .skip(1)
            .all(|l| l.ends_with(",walk") || l.ends_with(",stopping"))
    );
}

#[test]
fn the_open_loop_holds_the_nominal_command() {
    let dir = tempfile::tempdir().unwrap();
    let out = act(
        &["2", "--extent", "45", "--open-loop", "--no-noise", "--json"],
        dir.path(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["outcome"], "completed");
    // Without noise the nominal hold lands on the angle.
    let yaw = summary["final_pose"]["yaw_deg"].as_f64().unwrap();
    assert!((yaw - 45.0).abs() < 0.5, "{yaw}");
    let csv = std::fs::read_to_string(dir.path().join("trajectory.csv")).unwrap();
    let turns: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap())
        .collect();
    assert!(
        turns.iter().all(|p| *p == "turn" || *p == "stopping"),
        "{turns:?}"
    );
}

#[test]
fn the_extent_is_recorded_as_the_user_gave_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = act(&["RIGHT", "--extent", "60", "--open-loop"], dir.path());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.starts_with("RIGHT 60° (open loop)"), "{text}");
    let summary: serde_json::Value =
        serde_json::from_str(&files(dir.path()).1).expect("summary.json");
    assert_eq!(summary["script"], "act RIGHT --extent 60 --open-loop");
}

#[test]
fn bad_actions_and_extents_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = act(&["JUMP"], dir.path());
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("FORWARD, BACKWARD, LEFT or RIGHT"));
    let out = act(&["LEFT", "--extent", "400", "--open-loop"], dir.path());
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("at most 360°"));
    let out = act(&["FORWARD", "--extent", "-0.2", "--open-loop"], dir.path());
    assert!(!out.status.success());
}

#[test]
fn the_aibo_backend_needs_an_address_and_takes_no_frames() {
    let dir = tempfile::tempdir().unwrap();
    let out = act(&["FORWARD", "--backend", "aibo"], dir.path());
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--addr"));
    let out = act(
        &[
            "FORWARD",
            "--backend",
            "aibo",
            "--addr",
            "127.0.0.1",
            "--frames",
        ],
        dir.path(),
    );
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--backend sim"));
}
