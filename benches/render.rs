//! Rendering speed (render + readback), frames per second = 1 / time per iteration:
//! `render_robot_frame` (208×160 linear grey with the depth readback), `render_robot_image`
//! (the grey image only, what `SimRobot` asks for), `render_zenith_frame` (480×360 sRGB with the
//! robot drawn). The adapter is whatever `request_device` picks (`WGPU_ADAPTER_NAME=llvmpipe` for
//! lavapipe).

use std::path::Path;

use aibo_nav::render::{Renderer, SceneState, request_device};
use aibo_nav::sim::{body_from_camera, world_from_body};
use aibo_nav::world::World;
use criterion::{Criterion, criterion_group, criterion_main};

fn benches(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let world = World::load(root.join("worlds/tmaze.ron")).expect("world");
    let gpu = request_device().expect("adapter");
    eprintln!("adapter: {} ({:?})", gpu.info.name, gpu.info.backend);
    let mut renderer =
        Renderer::new(&gpu.device, &gpu.queue, &world, &root.join("worlds")).expect("renderer");
    // Walk down the stem, one frame (5.3 mm) per iteration, wrapping around.
    let mut k = 0u32;
    let mut next_state = move || {
        k = (k + 1) % 300;
        let t = k as f64 / 30.0;
        let body = world_from_body(
            -1.2 + 0.16 * t,
            0.0,
            0.105,
            0.0,
            world.robot.body_pitch_rad,
            0.0,
        );
        (
            body,
            SceneState {
                world_from_body: body,
                time_s: t,
            },
        )
    };
    c.bench_function("render_robot_frame", |b| {
        b.iter(|| {
            let (body, state) = next_state();
            renderer
                .render_robot(&(body * body_from_camera(Default::default())), &state)
                .expect("frame")
        })
    });
    c.bench_function("render_robot_image", |b| {
        b.iter(|| {
            let (body, state) = next_state();
            renderer
                .render_robot_image(&(body * body_from_camera(Default::default())), &state)
                .expect("frame")
        })
    });
    c.bench_function("render_zenith_frame", |b| {
        b.iter(|| {
            let (_, state) = next_state();
            renderer.render_zenith(&state).expect("frame")
        })
    });
}

criterion_group!(render, benches);
criterion_main!(render);
