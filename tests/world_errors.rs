//! Guards the world loader's refusals: each kind of malformed world gives its own error, naming
//! the file and, for syntax, type, missing and unknown fields, the line and column; for semantic
//! errors the field path (`walls[3].end`). `check-world` prints it and exits with status 1.

use std::process::Command;

use aibo_nav::world::{World, WorldError};

mod common;

/// The T-maze with one exact, unique piece of text replaced.
fn tmaze_with(from: &str, to: &str) -> String {
    let text = common::world_text("tmaze");
    assert_eq!(text.matches(from).count(), 1, "{from:?} is not unique");
    text.replace(from, to)
}

/// Line and column (1-based) of the first occurrence of `needle`.
fn position_of(text: &str, needle: &str) -> (usize, usize) {
    let offset = text.find(needle).expect("needle");
    let line = text[..offset].matches('\n').count() + 1;
    let column = offset - text[..offset].rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, column)
}

fn parse_error(text: &str) -> (usize, usize, String) {
    match common::parse(text) {
        Err(WorldError::Parse {
            line,
            column,
            message,
            path,
        }) => {
            assert_eq!(path.to_str(), Some("test.ron"));
            (line, column, message)
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

fn invalid_field(text: &str) -> (String, String) {
    match common::parse(text) {
        Err(err @ WorldError::Invalid { .. }) => {
            let shown = err.to_string();
            let WorldError::Invalid { field, message, .. } = err else {
                unreachable!()
            };
            assert!(
                shown.starts_with("test.ron: ") && shown.contains(&field),
                "{shown}"
            );
            (field, message)
        }
        other => panic!("expected a semantic error, got {other:?}"),
    }
}

#[test]
fn the_committed_worlds_load() {
    for name in ["tmaze", "tmaze-mirrored", "empty"] {
        let w = common::world(name);
        assert_eq!(w.name, name);
    }
}

#[test]
fn syntax_error_names_line_and_column() {
    let text = tmaze_with("goal: (x_m: 1.2,", "goal: (x_m: 1.2 ;");
    let (line, column, message) = parse_error(&text);
    let (l, c) = position_of(&text, ";");
    assert_eq!((line, column), (l, c), "{message}");
}

#[test]
fn type_error_names_line_and_column() {
    let text = tmaze_with("seed: 7,", "seed: \"seven\",");
    let (line, column, message) = parse_error(&text);
    let (l, _) = position_of(&text, "\"seven\"");
    assert_eq!(line, l, "{message}");
    assert!(column > 1, "{message}");
}

#[test]
fn missing_top_level_section_is_refused_with_its_name_and_position() {
    let text = tmaze_with("    physics: (),\n", "");
    let (line, column, message) = parse_error(&text);
    assert!(message.contains("physics"), "{message}");
    assert!(line > 1 && column >= 1);
}

#[test]
fn unknown_field_names_line_and_column() {
    let text = tmaze_with("plot: (length_m: 3.4,", "plot: (lenght_m: 3.4,");
    let (line, column, message) = parse_error(&text);
    assert_eq!((line, column), position_of(&text, "lenght_m"), "{message}");
    assert!(message.contains("lenght_m"), "{message}");
}

#[test]
fn missing_file_names_the_file_the_folder_and_the_built_in_worlds() {
    let err = World::load("worlds/no-such-world.ron").unwrap_err();
    assert!(matches!(err, WorldError::NotFound { .. }));
    let text = err.to_string();
    let here = std::env::current_dir().unwrap();
    assert!(text.contains("worlds/no-such-world.ron"), "{text}");
    assert!(text.contains(&here.display().to_string()), "{text}");
    assert!(text.contains("tmaze, tmaze-mirrored, empty"), "{text}");
}

#[test]
fn negative_size_names_its_field() {
    let text = tmaze_with(
        "(start: (1.5, -1.15), end: (1.5, 1.15), texture: Posters)",
        "(start: (1.5, -1.15), end: (1.5, 1.15), thickness_m: -0.02, texture: Posters)",
    );
    assert_eq!(invalid_field(&text).0, "walls[3].thickness_m");
    let text = tmaze_with("length_m: 3.4", "length_m: -3.4");
    assert_eq!(invalid_field(&text).0, "plot.length_m");
}

#[test]
fn wall_outside_the_plot_names_its_end() {
    let text = tmaze_with(
        "(start: (1.5, -1.15), end: (1.5, 1.15)",
        "(start: (1.5, -1.15), end: (1.5, 1.40)",
    );
    let (field, message) = invalid_field(&text);
    assert_eq!(field, "walls[3].end");
    assert!(message.contains("outside the plot"), "{message}");
}

#[test]
fn wall_with_equal_ends_is_refused() {
    let text = tmaze_with(
        "(start: (-1.5, -0.3), end: (-1.5, 0.3)",
        "(start: (-1.5, -0.3), end: (-1.5, -0.3)",
    );
    assert_eq!(invalid_field(&text).0, "walls[2].end");
}

#[test]
fn start_pose_inside_a_wall_is_refused() {
    let text = tmaze_with(
        "start: (x_m: -1.2, y_m: 0.0,",
        "start: (x_m: -1.2, y_m: 0.3,",
    );
    let (field, message) = invalid_field(&text);
    assert_eq!(field, "start");
    assert!(message.contains("overlaps walls[0]"), "{message}");
}

#[test]
fn start_pose_within_its_perturbation_of_a_wall_is_refused() {
    // The footprint's half width is 90 mm: 3 mm from the wall's face, ±2 cm can reach it.
    let text = tmaze_with(
        "start: (x_m: -1.2, y_m: 0.0,",
        "start: (x_m: -1.2, y_m: 0.197,",
    );
    let (field, message) = invalid_field(&text);
    assert_eq!(field, "start");
    assert!(message.contains("perturbation"), "{message}");
}

#[test]
fn bad_camera_values_name_their_field() {
    let text = tmaze_with("robot_camera: (),", "robot_camera: (fx: 0.0),");
    assert_eq!(invalid_field(&text).0, "robot_camera.fx");
    let text = tmaze_with("robot_camera: (),", "robot_camera: (cx: 300.0),");
    assert_eq!(invalid_field(&text).0, "robot_camera.cx");
    let text = tmaze_with("zenith_camera: (),", "zenith_camera: (height_m: 0.2),");
    assert_eq!(invalid_field(&text).0, "zenith_camera.height_m");
    let text = tmaze_with("zenith_camera: (),", "zenith_camera: (hfov_deg: 190.0),");
    assert_eq!(invalid_field(&text).0, "zenith_camera.hfov_deg");
}

#[test]
fn bad_physics_values_name_their_field() {
    let text = tmaze_with("physics: (),", "physics: (timestep_s: -0.004),");
    assert_eq!(invalid_field(&text).0, "physics.timestep_s");
    let text = tmaze_with("physics: (),", "physics: (steps_per_frame: 7),");
    let (field, message) = invalid_field(&text);
    assert_eq!(field, "physics.steps_per_frame");
    assert!(message.contains("1/30"), "{message}");
    let text = tmaze_with("physics: (),", "physics: (steps_per_frame: 0),");
    assert_eq!(invalid_field(&text).0, "physics.steps_per_frame");
}

#[test]
fn negative_noise_names_its_field() {
    let text = tmaze_with("walk_noise: (),", "walk_noise: (turn_gain: -0.1),");
    assert_eq!(invalid_field(&text).0, "walk_noise.turn_gain");
}

#[test]
fn non_finite_number_names_its_field() {
    let text = tmaze_with("goal: (x_m: 1.2,", "goal: (x_m: NaN,");
    assert_eq!(invalid_field(&text).0, "goal.x_m");
}

#[test]
fn inverted_head_range_names_its_field() {
    let text = tmaze_with("head: (),", "head: (pan_range_deg: (30.0, -30.0)),");
    assert_eq!(invalid_field(&text).0, "head.pan_range_deg");
}

#[test]
fn sensor_range_must_be_ordered() {
    let text = tmaze_with(
        "sensors: (),",
        "sensors: (near: (min_mm: 500.0, max_mm: 50.0, period_s: 0.05)),",
    );
    assert_eq!(invalid_field(&text).0, "sensors.near.max_mm");
}

#[test]
fn check_world_prints_a_summary_or_the_error_with_exit_status_one() {
    let exe = env!("CARGO_BIN_EXE_aibo-nav");
    let ok = Command::new(exe)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["check-world", "worlds/tmaze.ron"])
        .output()
        .unwrap();
    assert!(ok.status.success());
    let text = String::from_utf8(ok.stdout).unwrap();
    assert!(
        text.contains("8 walls") && text.lines().count() == 1,
        "{text}"
    );

    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.ron");
    std::fs::write(
        &bad,
        tmaze_with(
            "(start: (1.5, -1.15), end: (1.5, 1.15)",
            "(start: (1.5, -1.15), end: (1.5, 1.40)",
        ),
    )
    .unwrap();
    let out = Command::new(exe)
        .args(["check-world"])
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("bad.ron") && err.contains("walls[3].end"),
        "{err}"
    );
}
