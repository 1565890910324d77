//! `act FORWARD --backend aibo` against a free-running `fake-aibo` (real time, gamma-coded
//! frames, no ground truth on the link) ends by the robot's clock as the runner decides, and its
//! pose columns stay empty.
//!
//! Real time on a loaded machine: nothing here reads the wall clock. The fake robot slows its
//! simulated time when it cannot keep up, and the PC skips frames when it falls behind, so the
//! log's `t_s` (the robot's frames) is the clock every bound is on. The action ends by itself
//! (at the latest one processed frame after the runner's own timeout, then its settling), and
//! walks, then stops. It ends `completed` or `vetoed` whenever the PC saw a frame at least every
//! `lost_lock_s` of robot time; a PC starved for longer than that (a gap in the log) may
//! legitimately end `lost_lock` or `timed_out`, and the test then says so instead of failing.

mod common;

use aibo_nav::control::{Action, ActionRunner, LoopMode};
use aibo_nav::experiments::action_params_for_world;
use common::fake_aibo::{FakeAiboProcess, aibo_nav, assert_success, csv_rows};

/// The port offset of this file's fake robot (ARCHITECTURE.md lists the tests' offsets).
const PORT_OFFSET: &str = "10600";

/// The camera period of the robot's clock (s).
const FRAME_S: f64 = 1.0 / 30.0;

#[test]
fn a_free_running_closed_loop_forward_ends_by_the_robots_clock_without_poses() {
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
    assert_eq!(summary["backend"], "aibo");
    assert!(summary["final_pose"].is_null(), "{text}");

    let csv = std::fs::read_to_string(dir.path().join("trajectory.csv")).unwrap();
    let rows = csv_rows(&csv);
    assert!(rows.len() > 2, "{csv}");
    let mut last_t = -1.0;
    let mut largest_gap_s = 0.0f64;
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
        if last_t >= 0.0 {
            largest_gap_s = largest_gap_s.max(t - last_t);
        }
        last_t = t;
    }
    let world = aibo_nav::world::World::load(common::repo_path("worlds/tmaze.ron")).unwrap();
    let params = action_params_for_world(&world);
    let nominal_s = ActionRunner::new(
        Action::Forward,
        Action::Forward.default_extent(),
        LoopMode::Closed,
        params.clone(),
    )
    .unwrap()
    .nominal_s();
    // The runner's own bound, by the robot's clock: its timeout, then one processed frame
    // (however far apart the PC's frames are), the walk's ramp down and the settling.
    let timeout_s = params.timeout_base_s + params.timeout_factor * nominal_s;
    let ramp_down_s = params.odometry.max_forward_m_per_s / params.odometry.accel_m_per_s2;
    let bound_s = timeout_s + largest_gap_s + ramp_down_s + params.settle_s + 2.0 * FRAME_S;
    assert!(
        last_t <= bound_s,
        "FORWARD ran {last_t} s of robot time, beyond the runner's bound {bound_s} s \
         (timeout {timeout_s} s, largest gap between the PC's frames {largest_gap_s} s)"
    );
    let starved = largest_gap_s > params.lost_lock_s;
    let expected: &[&str] = if starved {
        &["completed", "vetoed", "lost_lock", "timed_out"]
    } else {
        &["completed", "vetoed"]
    };
    assert!(
        expected.contains(&outcome),
        "{outcome} (largest gap between the PC's frames {largest_gap_s} s): {text}"
    );
    if starved && !["completed", "vetoed"].contains(&outcome) {
        eprintln!(
            "the PC fell {largest_gap_s} s of robot time behind (more than lost_lock_s = {} s): \
             {outcome} is the runner's answer to that, not a failure",
            params.lost_lock_s
        );
    }
    // The walk's phases only, ending in the outcome's.
    let phases: Vec<&str> = rows.iter().map(|r| r[18]).collect();
    let final_phase = match outcome {
        "completed" => "stopping",
        other => other,
    };
    assert!(
        phases
            .iter()
            .all(|p| ["walk", "stopping", final_phase].contains(p)),
        "{phases:?}"
    );
    assert_eq!(*phases.last().unwrap(), final_phase, "{phases:?}");
    // It walked forward, and ended stopped.
    let forward: Vec<f64> = rows.iter().map(|r| r[10].parse().unwrap()).collect();
    assert!(forward.iter().any(|&f| f > 0.0), "{forward:?}");
    assert_eq!(*forward.last().unwrap(), 0.0, "{forward:?}");
}
