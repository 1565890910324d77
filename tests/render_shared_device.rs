//! Guards renderers that share one `wgpu::Device` and `Queue` (what `Renderer::new(&device,
//! &queue, ..)` promises users who choose their adapter): several renderers, each on its own
//! thread, rendering and reading back at the same time, every frame (robot image, robot image
//! with depth, zenith view) byte-identical to the same frame rendered by a renderer alone.

mod common;

use std::sync::Barrier;

use aibo_nav::render::{Renderer, SceneState};
use aibo_nav::sim::body_from_camera;
use aibo_nav::world::World;
use nalgebra::Isometry3;

/// Distinct frames (poses and kinds) of each renderer.
const FRAMES: usize = 48;
/// Times each thread renders all of them concurrently: the race this guards against lost one
/// readback in a few hundred on the 2-core machine, so each thread does a few hundred.
const PASSES: usize = 8;
/// Threads, each with a renderer of its own on the binary's one device.
const THREADS: usize = 4;

/// What one frame asks for.
#[derive(Debug, Clone, Copy)]
enum Kind {
    /// The robot camera's image only (one staging buffer).
    Image,
    /// The robot camera's image and depth (two staging buffers in one readback).
    ImageAndDepth,
    /// The zenith view (the larger buffer).
    Zenith,
}

/// The frame's pose and kind: a walk down the stem with the head panning, cycling through
/// the kinds.
fn frame(world: &World, k: usize) -> (Kind, Isometry3<f64>, SceneState) {
    let t = k as f64 / 30.0;
    let body = common::render::body_at(world, -1.2 + 0.02 * k as f64, 0.0, 4.0 * t);
    let head = common::render::head_deg(-30.0 + 1.25 * k as f64, -5.0, 10.0);
    let kind = [Kind::Image, Kind::ImageAndDepth, Kind::Zenith][k % 3];
    let state = SceneState {
        world_from_body: body,
        time_s: t,
    };
    (kind, body * body_from_camera(head), state)
}

/// The bytes of frame `k` (image, then the depth's bits when asked for).
fn render(renderer: &mut Renderer, world: &World, k: usize) -> Result<Vec<u8>, String> {
    let (kind, camera, state) = frame(world, k);
    let bytes = match kind {
        Kind::Image => renderer
            .render_robot_image(&camera, &state)
            .map(|i| i.into_pixels()),
        Kind::ImageAndDepth => renderer.render_robot(&camera, &state).map(|v| {
            let mut bytes = v.image.into_pixels();
            bytes.extend(v.depth_m.iter().flat_map(|d| d.to_bits().to_le_bytes()));
            bytes
        }),
        Kind::Zenith => renderer.render_zenith(&state).map(|i| i.into_raw()),
    };
    bytes.map_err(|e| format!("frame {k} ({kind:?}): {e}"))
}

/// The worlds the threads draw: the T-maze twice (two renderers of one world, at different
/// frames), its mirror image, and the T-maze seen through a lens (whose remap pass reads back
/// from textures of its own).
fn worlds() -> Vec<World> {
    let mut lens = common::render::world_file("worlds/tmaze.ron");
    lens.robot_camera.distortion = Some([-0.3, 0.12, 0.002, -0.001, 0.0]);
    vec![
        common::render::world_file("worlds/tmaze.ron"),
        common::render::world_file("worlds/tmaze-mirrored.ron"),
        common::render::world_file("worlds/tmaze.ron"),
        lens,
    ]
}

fn new_renderer(world: &World) -> Renderer {
    let g = common::render::gpu();
    Renderer::new(
        &g.device,
        &g.queue,
        world,
        &common::render::repo().join("worlds"),
    )
    .expect("renderer builds")
}

#[test]
fn renderers_on_one_device_read_back_from_several_threads_at_once_the_frames_they_render_alone() {
    let worlds = worlds();
    assert_eq!(worlds.len(), THREADS);
    let mut renderers: Vec<Renderer> = worlds.iter().map(new_renderer).collect();
    // Each renderer alone, one after the other: the reference frames.
    let alone: Vec<Vec<Vec<u8>>> = renderers
        .iter_mut()
        .zip(&worlds)
        .map(|(r, w)| {
            (0..FRAMES)
                .map(|k| render(r, w, k).expect("a frame renders alone"))
                .collect()
        })
        .collect();
    // All at once, each thread starting at a different frame so that the readbacks that race
    // are of different kinds and sizes.
    let barrier = Barrier::new(THREADS);
    let outcomes: Vec<Vec<String>> = std::thread::scope(|s| {
        let handles: Vec<_> = renderers
            .iter_mut()
            .zip(&worlds)
            .zip(&alone)
            .enumerate()
            .map(|(t, ((renderer, world), alone))| {
                let barrier = &barrier;
                s.spawn(move || {
                    barrier.wait();
                    let mut problems = Vec::new();
                    for i in 0..FRAMES * PASSES {
                        let k = (i + t * FRAMES / THREADS + t) % FRAMES;
                        match render(renderer, world, k) {
                            Ok(bytes) if bytes == alone[k] => {}
                            Ok(_) => problems.push(format!(
                                "thread {t}: frame {k} differs from the frame rendered alone"
                            )),
                            Err(e) => problems.push(format!("thread {t}: {e}")),
                        }
                    }
                    problems
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a render thread panicked"))
            .collect()
    });
    let problems: Vec<String> = outcomes.into_iter().flatten().collect();
    assert!(
        problems.is_empty(),
        "{} of {} concurrent frames went wrong:\n{}",
        problems.len(),
        THREADS * FRAMES * PASSES,
        problems.join("\n")
    );
}

#[test]
fn a_renderer_reads_back_its_own_frames_while_another_renders_on_the_same_device() {
    // The situation of the control tests that once needed a lock: one renderer built and used
    // on one thread while another thread's renderer reads back continuously.
    let world = common::render::world_file("worlds/tmaze.ron");
    let mut busy = new_renderer(&world);
    let mut probe = new_renderer(&world);
    let alone: Vec<Vec<u8>> = (0..FRAMES)
        .map(|k| render(&mut probe, &world, k).expect("a frame renders alone"))
        .collect();
    let stop = std::sync::atomic::AtomicBool::new(false);
    let problems = std::thread::scope(|s| {
        let background = s.spawn(|| {
            let mut rendered = 0usize;
            // A few frames at least, then on until the probe is done.
            while rendered < 8 || !stop.load(std::sync::atomic::Ordering::Relaxed) {
                render(&mut busy, &world, rendered % FRAMES)?;
                rendered += 1;
            }
            Ok::<usize, String>(rendered)
        });
        let mut problems = Vec::new();
        for k in (0..FRAMES * PASSES).rev().map(|i| i % FRAMES) {
            match render(&mut probe, &world, k) {
                Ok(bytes) if bytes == alone[k] => {}
                Ok(_) => problems.push(format!("frame {k} differs from the frame rendered alone")),
                Err(e) => problems.push(e),
            }
        }
        // A renderer built while the other one renders works too.
        let mut late = new_renderer(&world);
        for (k, expected) in alone.iter().enumerate().take(6) {
            match render(&mut late, &world, k) {
                Ok(bytes) if bytes == *expected => {}
                Ok(_) => problems.push(format!("late renderer: frame {k} differs")),
                Err(e) => problems.push(format!("late renderer: {e}")),
            }
        }
        stop.store(true, std::sync::atomic::Ordering::Relaxed);
        match background.join().expect("the background thread panicked") {
            Ok(rendered) => eprintln!("the background renderer drew {rendered} frames"),
            Err(e) => problems.push(format!("background renderer: {e}")),
        }
        problems
    });
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
