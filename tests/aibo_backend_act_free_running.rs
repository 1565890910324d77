//! `act FORWARD --backend aibo` against a free-running `fake-aibo` (real time, gamma-coded
//! frames, no ground truth on the link) ends `completed` or `vetoed` within three times the
//! action's nominal duration by the robot's clock, and its pose columns stay empty.

mod common;

use aibo_nav::control::{Action, ActionRunner, LoopMode};
use aibo_nav::experiments::action_params_for_world;
use common::fake_aibo::{FakeAiboProcess, aibo_nav, assert_success, csv_rows};

/// The port offset of this file's fake robot (ARCHITECTURE.md lists the tests' offsets).
const PORT_OFFSET: &str = "30600";

#[test]
fn a_free_running_closed_loop_forward_ends_within_three_nominal_durations_without_poses() {
    let fake = FakeAiboProcess::start(&["--seed", "2", "--port-offset", PORT_OFFSET]);
    let dir = tempfile::tempdir().unwrap();
    let out = aibo_nav(
        &[
            "act",
            "FORWARD",
            "--backend",
            "aibo",
            "--addr",
            "127.0.0.1",
            "--port-offset",
            PORT_OFFSET,
        ],
        dir.path(),
    );
    assert_success(&out, "act --backend aibo", Some(&fake));
    drop(fake);

    let text = std::fs::read_to_string(dir.path().join("summary.json")).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&text).unwrap();
    let outcome = summary["outcome"].as_str().unwrap_or_default();
    assert!(
        outcome == "completed" || outcome == "vetoed",
        "{outcome}: {text}"
    );
    assert_eq!(summary["backend"], "aibo");
    assert!(summary["final_pose"].is_null(), "{text}");

    let csv = std::fs::read_to_string(dir.path().join("trajectory.csv")).unwrap();
    let rows = csv_rows(&csv);
    assert!(rows.len() > 2, "{csv}");
    let mut last_t = -1.0;
    for row in &rows {
        // No ground truth from a free-running link: pose and contact columns empty.
        assert_eq!(
            (row[1], row[2], row[3], row[13]),
            ("", "", "", ""),
            "{row:?}"
        );
        // t_s counts the robot's camera frames (30 a second of its clock); frames may be
        // skipped when the PC falls behind, never repeated.
        let t: f64 = row[0].parse().unwrap();
        assert!(t > last_t, "{row:?}");
        last_t = t;
    }
    let world = aibo_nav::world::World::load(common::repo_path("worlds/tmaze.ron")).unwrap();
    let nominal_s = ActionRunner::new(
        Action::Forward,
        Action::Forward.default_extent(),
        LoopMode::Closed,
        action_params_for_world(&world),
    )
    .unwrap()
    .nominal_s();
    assert!(
        last_t <= 3.0 * nominal_s,
        "FORWARD took {last_t} s of robot time, nominal {nominal_s} s"
    );
    // The walk's phases only, ending in the outcome's.
    let phases: Vec<&str> = rows.iter().map(|r| r[18]).collect();
    assert!(
        phases
            .iter()
            .all(|p| ["walk", "stopping", "vetoed"].contains(p)),
        "{phases:?}"
    );
    let last = *phases.last().unwrap();
    assert_eq!(
        last,
        if outcome == "completed" {
            "stopping"
        } else {
            "vetoed"
        }
    );
}
