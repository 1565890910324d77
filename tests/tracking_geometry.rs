//! Guards the zenith tracker's geometry on rendered frames with the marker at known poses: the
//! body origin is found within 1 px of where the zenith pinhole puts it and within 3° of its
//! heading, and its plot position matches the renderer's pose within 1 cm at the plot's centre
//! and at its corners (each patch back-projected at its own height on the pitched trunk).

mod common;

use aibo_nav::render::SceneState;
use aibo_nav::tracking::{TrackStatus, Tracker};

const WORLD: &str = "worlds/empty.ron";

#[test]
fn markers_are_found_where_the_renderer_put_them_from_the_centre_to_the_corners() {
    let world = common::render::world_file(WORLD);
    let mut renderer = common::render::renderer(WORLD);
    let mut tracker = Tracker::new(&world).unwrap();
    let mut report = String::new();
    let (mut worst_px, mut worst_cm, mut worst_deg) = (0.0f64, 0.0f64, 0.0f64);
    for (x, y, yaw_deg) in [
        (0.0, 0.0, 0.0),
        (0.013, -0.021, 33.0),
        (0.0, 0.0, -150.0),
        (1.6, 1.15, 45.0),
        (-1.6, 1.15, 135.0),
        (1.6, -1.15, -30.0),
        (-1.6, -1.15, -100.0),
        (-0.7, 0.4, 170.0),
    ] {
        let body = common::render::body_at(&world, x, y, yaw_deg);
        let frame = renderer
            .render_zenith(&SceneState {
                world_from_body: body,
                time_s: 0.0,
            })
            .unwrap();
        tracker.reset();
        let track = tracker.track(&frame);
        let robot = track
            .robot
            .unwrap_or_else(|| panic!("no robot at ({x}, {y}, {yaw_deg}°): {track:?}"));
        assert_eq!(track.status, TrackStatus::Found, "{track:?}");
        let (u, v) = world.zenith_camera.project(x, y, world.robot.body_height_m);
        let px = ((robot.x_px - u).powi(2) + (robot.y_px - v).powi(2)).sqrt();
        let cm = ((robot.x_m - x).powi(2) + (robot.y_m - y).powi(2)).sqrt() * 100.0;
        let deg = (robot.heading_rad.to_degrees() - yaw_deg + 540.0).rem_euclid(360.0) - 180.0;
        report += &format!("({x}, {y}, {yaw_deg}°): {px:.2} px, {cm:.2} cm, {deg:+.2}°\n");
        worst_px = worst_px.max(px);
        worst_cm = worst_cm.max(cm);
        worst_deg = worst_deg.max(deg.abs());
    }
    eprintln!("{report}");
    assert!(worst_px <= 1.0, "{worst_px:.2} px\n{report}");
    assert!(worst_cm <= 1.0, "{worst_cm:.2} cm\n{report}");
    assert!(worst_deg <= 3.0, "{worst_deg:.2}°\n{report}");
}

#[test]
fn the_goal_is_found_at_its_centre() {
    let world = common::render::world_file(WORLD);
    let mut renderer = common::render::renderer(WORLD);
    let frame = renderer
        .render_zenith(&SceneState {
            world_from_body: common::render::body_at(&world, -1.0, 0.0, 0.0),
            time_s: 0.0,
        })
        .unwrap();
    let track = Tracker::new(&world).unwrap().track(&frame);
    let goal = track.goal.expect("the goal is found");
    let cm =
        ((goal.x_m - world.goal.x_m).powi(2) + (goal.y_m - world.goal.y_m).powi(2)).sqrt() * 100.0;
    assert!(cm < 1.0, "{cm:.2} cm: {goal:?}");
    let d = track.distance_m.unwrap();
    assert!(
        (d - (2.2f64.powi(2) + 0.85f64.powi(2)).sqrt()).abs() < 0.01,
        "{d}"
    );
    // Facing +x, the goal lies atan(0.85 / 2.2) to the left.
    assert!((track.phi_rad.unwrap().to_degrees() - 21.1).abs() < 1.0);
    assert_eq!(track.in_workspace, Some(true));
}
