//! Zenith tracking speed on a rendered 480×360 frame of the default T-maze (the robot at its
//! start pose): `track_roi`, a frame tracked with the 120×120 region of interest around the last
//! detection (the tracker's steady state), and `track_full`, the same frame searched whole (the
//! ROI off; the goal already found, as after an episode's first frame). Targets ≤ 0.3 ms and
//! ≤ 3 ms on one core.

use std::path::Path;

use aibo_nav::render::{Renderer, SceneState, request_device};
use aibo_nav::sim::world_from_body;
use aibo_nav::tracking::{TrackStatus, Tracker};
use aibo_nav::world::World;
use criterion::{Criterion, criterion_group, criterion_main};

fn benches(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut world = World::load(root.join("worlds/tmaze.ron")).expect("world");
    let gpu = request_device().expect("adapter");
    let mut renderer =
        Renderer::new(&gpu.device, &gpu.queue, &world, &root.join("worlds")).expect("renderer");
    let s = &world.start;
    let body = world_from_body(
        s.x_m,
        s.y_m,
        world.robot.body_height_m,
        s.yaw_rad,
        world.robot.body_pitch_rad,
        0.0,
    );
    let frame = renderer
        .render_zenith(&SceneState {
            world_from_body: body,
            time_s: 0.0,
        })
        .expect("frame");
    let mut roi = Tracker::new(&world).expect("tracker");
    assert_eq!(roi.track(&frame).status, TrackStatus::Found);
    c.bench_function("track_roi", |b| b.iter(|| roi.track(&frame)));
    world.tracker.use_roi = false;
    let mut full = Tracker::new(&world).expect("tracker");
    assert_eq!(full.track(&frame).status, TrackStatus::Found);
    c.bench_function("track_full", |b| b.iter(|| full.track(&frame)));
}

criterion_group!(tracking, benches);
criterion_main!(tracking);
