//! `act --backend aibo` over loopback TCP against `fake-aibo --lockstep` (the closed loop whole:
//! the fake robot renders, the frames cross the bridge, the vision and the controllers run on
//! them) writes a `trajectory.csv` byte-identical to `act --backend sim` with the same world and
//! seed, and the same `summary.json` (outcome included) but for `backend`: FORWARD, LEFT (head
//! commands, the turn's phases), and an open-loop FORWARD that holds one command past the walk's
//! 3 s dead-man (the runner re-sends it every 30 frames, as the bridge's lockstep heartbeat does).

mod common;

use std::path::Path;

use common::fake_aibo::{FakeAiboProcess, aibo_nav, assert_success, csv_rows};

fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// Runs `act ACTION --seed SEED` in process and over the bridge (fake robot at `port_offset`,
/// one of the offsets ARCHITECTURE.md lists) and compares the files; returns the CSV rows.
fn same_files_over_the_bridge(action: &[&str], seed: &str, port_offset: &str) -> Vec<String> {
    // The fake robot builds its renderer while the in-process run goes.
    let fake =
        FakeAiboProcess::start(&["--lockstep", "--seed", seed, "--port-offset", port_offset]);
    let dir = tempfile::tempdir().unwrap();
    let (sim, aibo) = (dir.path().join("sim"), dir.path().join("aibo"));
    let args = [&["act"], action, &["--seed", seed]].concat();
    let out = aibo_nav(&args, &sim);
    assert_success(&out, "act --backend sim", None);
    let out = aibo_nav(
        &[
            &args[..],
            &[
                "--backend",
                "aibo",
                "--addr",
                "127.0.0.1",
                "--port-offset",
                port_offset,
            ],
        ]
        .concat(),
        &aibo,
    );
    assert_success(&out, "act --backend aibo", Some(&fake));
    drop(fake);

    let a = std::fs::read_to_string(sim.join("trajectory.csv")).unwrap();
    let b = std::fs::read_to_string(aibo.join("trajectory.csv")).unwrap();
    // Ground truth on every row over the link, as in process.
    assert!(
        csv_rows(&b)
            .iter()
            .all(|r| !r[1].is_empty() && !r[13].is_empty())
    );
    assert!(a == b, "trajectories differ:\n{a}\n---\n{b}");

    let (mut sim_summary, mut aibo_summary) = (summary(&sim), summary(&aibo));
    assert_eq!(sim_summary["outcome"], "completed");
    assert_eq!(aibo_summary["outcome"], sim_summary["outcome"]);
    assert_eq!(
        (&sim_summary["backend"], &aibo_summary["backend"]),
        (&"sim".into(), &"aibo".into())
    );
    for s in [&mut sim_summary, &mut aibo_summary] {
        s.as_object_mut().unwrap().remove("backend");
    }
    assert_eq!(sim_summary, aibo_summary);
    b.lines().skip(1).map(str::to_owned).collect()
}

#[test]
fn a_closed_loop_forward_over_the_bridge_is_byte_identical_to_the_simulator() {
    let rows = same_files_over_the_bridge(&["FORWARD"], "6", "10500");
    // A real walk: ≈ 0.3 m at 0.16 m/s, steered by the vision once it has warmed up.
    assert!(rows.len() > 45, "{} rows", rows.len());
    let commands: Vec<String> = rows
        .iter()
        .map(|r| r.split(',').skip(10).take(3).collect::<Vec<_>>().join(","))
        .collect();
    // Rows 1–31 carry the first command, held past frame 30, where the runner sends it again
    // (on the frame the bridge's lockstep heartbeat would).
    assert!(
        commands[1..=31].iter().all(|c| *c == commands[1]),
        "{commands:?}"
    );
    assert!(
        commands.iter().any(|c| !c.ends_with(",0.000000")),
        "the closed loop never steered"
    );
}

#[test]
fn a_closed_loop_left_turn_over_the_bridge_is_byte_identical_to_the_simulator() {
    let rows = same_files_over_the_bridge(&["LEFT"], "6", "10700");
    let phases: Vec<&str> = rows.iter().map(|r| r.rsplit(',').next().unwrap()).collect();
    let first = |name: &str| phases.iter().position(|p| *p == name);
    let (lead, follow, aligned) = (first("head_lead"), first("body_follow"), first("aligned"));
    assert!(
        lead == Some(0) && lead < follow && follow < aligned,
        "{phases:?}"
    );
    assert_eq!(phases.last(), Some(&"aligned"));
}

#[test]
fn an_open_loop_walk_held_past_the_dead_man_over_the_bridge_is_byte_identical_to_the_simulator() {
    // 1 m on the nominal command: one walk command held ≈ 6.3 s. Without the runner's re-send
    // the simulator in process would stop after 3 s and the fake robot (kept walking by the
    // bridge's heartbeat) would not.
    let rows =
        same_files_over_the_bridge(&["FORWARD", "--open-loop", "--extent", "1.0"], "9", "10800");
    assert!(rows.len() > 3 * 30 + 60, "{} rows", rows.len());
    let forward: Vec<&str> = rows.iter().map(|r| r.split(',').nth(10).unwrap()).collect();
    assert!(
        forward[1] != "0.000000" && forward[1..=150].iter().all(|f| *f == forward[1]),
        "{forward:?}"
    );
}
