//! Guards the look of rendered views at fixed poses against references under `snapshots/`
//! (robot camera at the start, facing the junction and 30 cm from a wall; zenith camera at the
//! start), within `RENDER_TOLERANCE`. Regenerate with `AIBO_NAV_UPDATE_SNAPSHOTS=1`.

mod common;

use aibo_nav::render::SceneState;
use common::snapshot::{RENDER_TOLERANCE, assert_snapshot};
use image::DynamicImage;

const WORLD: &str = "worlds/tmaze.ron";

fn robot_view(x: f64, y: f64, yaw_deg: f64) -> DynamicImage {
    let world = common::render::world_file(WORLD);
    let camera = common::render::camera_at(&world, x, y, yaw_deg, Default::default());
    let state = SceneState {
        world_from_body: common::render::body_at(&world, x, y, yaw_deg),
        time_s: 0.0,
    };
    let frame = common::render::renderer(WORLD)
        .render_robot_image(&camera, &state)
        .unwrap();
    DynamicImage::ImageLuma8(
        image::GrayImage::from_raw(frame.width(), frame.height(), frame.into_pixels()).unwrap(),
    )
}

#[test]
fn robot_camera_at_the_start_matches_its_snapshot() {
    let world = common::render::world_file(WORLD);
    assert_snapshot(
        "render_robot_start",
        &robot_view(
            world.start.x_m,
            world.start.y_m,
            world.start.yaw_rad.to_degrees(),
        ),
        RENDER_TOLERANCE,
    );
}

#[test]
fn robot_camera_facing_the_junction_matches_its_snapshot() {
    assert_snapshot(
        "render_robot_junction",
        &robot_view(0.3, 0.0, 0.0),
        RENDER_TOLERANCE,
    );
}

#[test]
fn robot_camera_30_cm_from_a_wall_matches_its_snapshot() {
    // Facing the stem's left wall (centre line y = 0.3, 2 cm thick: its face at y = 0.29) with
    // the camera 30 cm from the face.
    let world = common::render::world_file(WORLD);
    let offset = common::render::camera_at(&world, 0.0, 0.0, 90.0, Default::default())
        .translation
        .y;
    let y = 0.29 - 0.30 - offset;
    assert_snapshot(
        "render_robot_wall_30cm",
        &robot_view(-0.3, y, 90.0),
        RENDER_TOLERANCE,
    );
}

#[test]
fn zenith_camera_at_the_start_matches_its_snapshot() {
    let world = common::render::world_file(WORLD);
    let state = SceneState {
        world_from_body: common::render::body_at(
            &world,
            world.start.x_m,
            world.start.y_m,
            world.start.yaw_rad.to_degrees(),
        ),
        time_s: 0.0,
    };
    let img = common::render::renderer(WORLD)
        .render_zenith(&state)
        .unwrap();
    assert_snapshot(
        "render_zenith_start",
        &DynamicImage::ImageRgb8(img),
        RENDER_TOLERANCE,
    );
}
