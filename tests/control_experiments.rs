//! Guards the quick control experiments (thesis Tables 4.3 and 4.5 in simulation): closed loop
//! correct in at least 9 of 10 forward runs and 28 of 30 turns (at least 4 of 5 at every
//! angle), and open loop, which the walk's errors make drift, worse in the forward total and in
//! the ±45° and ±90° rows.

mod common;

use std::path::PathBuf;

use aibo_nav::experiments::{forward_control, turn_control};

fn tmaze() -> PathBuf {
    common::repo_path("worlds/tmaze.ron")
}

#[test]
fn closed_loop_walks_straight_where_open_loop_drifts() {
    let config = forward_control::Config {
        world_file: tmaze(),
        runs: 10,
        seed: 0,
        params: None,
    };
    let gpu = common::render::gpu();
    let result = forward_control::run(&config, gpu, |_, _| {}).unwrap();
    eprintln!("{}", result.markdown());
    let r = &result.report;
    assert_eq!((r.closed_loop.runs, r.open_loop.runs), (10, 10));
    assert!(r.closed_loop.correct >= 9, "{:?}", r.closed_loop);
    assert!(
        r.open_loop.correct < r.closed_loop.correct,
        "open {:?} closed {:?}",
        r.open_loop,
        r.closed_loop
    );
    // Every run is counted once, and the closed loop never touched a wall.
    for m in [&r.closed_loop, &r.open_loop] {
        assert_eq!(m.correct + m.left_deviation + m.right_deviation, m.runs);
    }
    assert!(
        result
            .runs
            .iter()
            .filter(|run| run.mode == aibo_nav::control::LoopMode::Closed)
            .all(|run| !run.wall_contact)
    );
    // The CSV has a row per run and mode.
    assert_eq!(result.csv().lines().count(), 1 + 20);
}

#[test]
fn closed_loop_turns_land_within_five_degrees_where_open_loop_misses() {
    let config = turn_control::Config {
        world_file: tmaze(),
        runs: 5,
        seed: 0,
        params: None,
    };
    let gpu = common::render::gpu();
    let result = turn_control::run(&config, gpu, |_, _| {}).unwrap();
    eprintln!("{}", result.markdown());
    let rows = &result.report.rows;
    assert_eq!(rows.len(), 6);
    let total: usize = rows.iter().map(|r| r.closed_loop.correct).sum();
    assert!(total >= 28, "closed loop correct in {total} of 30");
    for row in rows {
        let (c, o) = (&row.closed_loop, &row.open_loop);
        assert_eq!(c.runs, 5);
        assert_eq!(c.correct + c.understeer + c.oversteer, c.runs);
        assert!(c.correct >= 4, "{}°: {c:?}", row.angle_deg);
        if row.angle_deg.abs() >= 45.0 {
            assert!(
                o.correct < c.correct,
                "{}°: open {o:?} closed {c:?}",
                row.angle_deg
            );
        }
    }
}
