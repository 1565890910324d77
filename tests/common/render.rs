//! Shared by the render tests: one device per test binary (lavapipe is slow to start), one
//! renderer per world, and the camera pose of a robot standing on the plot.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::{Mutex, MutexGuard, OnceLock};

use aibo_nav::render::{Gpu, Renderer, request_device};
use aibo_nav::sim::{HeadJoints, body_from_camera, world_from_body};
use aibo_nav::world::World;
use nalgebra::Isometry3;

/// The repository root (tests run from it, but be explicit).
pub fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The device of this test binary, shared by all its tests: renderers of their own on it may
/// render and read back from the test threads at once (`tests/render_shared_device.rs`).
pub fn gpu() -> &'static Gpu {
    static GPU: OnceLock<Gpu> = OnceLock::new();
    GPU.get_or_init(|| {
        request_device().expect("a graphics adapter (lavapipe: mesa-vulkan-drivers)")
    })
}

/// A world file relative to the repository root.
pub fn world_file(relative: &str) -> World {
    World::load(repo().join(relative)).expect("world loads")
}

/// The renderer of a world file (relative to the repository root), built once per binary.
pub fn renderer(relative: &str) -> MutexGuard<'static, Renderer> {
    static RENDERERS: OnceLock<Mutex<BTreeMap<String, &'static Mutex<Renderer>>>> = OnceLock::new();
    let map = RENDERERS.get_or_init(|| Mutex::new(BTreeMap::new()));
    let slot = {
        let mut map = map.lock().unwrap_or_else(|e| e.into_inner());
        *map.entry(relative.to_string()).or_insert_with(|| {
            let path = repo().join(relative);
            let world = World::load(&path).expect("world loads");
            let g = gpu();
            let r = Renderer::new(&g.device, &g.queue, &world, path.parent().unwrap())
                .expect("renderer builds");
            Box::leak(Box::new(Mutex::new(r)))
        })
    };
    slot.lock().unwrap_or_else(|e| e.into_inner())
}

/// The body frame of a robot standing at (x, y, yaw) with the walk's height and pitch.
pub fn body_at(world: &World, x_m: f64, y_m: f64, yaw_deg: f64) -> Isometry3<f64> {
    world_from_body(
        x_m,
        y_m,
        world.robot.body_height_m,
        yaw_deg.to_radians(),
        world.robot.body_pitch_rad,
        0.0,
    )
}

/// Head joints from degrees (pan, tilt, nod).
pub fn head_deg(pan: f64, tilt: f64, nod: f64) -> HeadJoints {
    HeadJoints {
        pan_rad: pan.to_radians(),
        tilt_rad: tilt.to_radians(),
        nod_rad: nod.to_radians(),
    }
}

/// The camera of a robot standing at (x, y, yaw) with its head at `head`.
pub fn camera_at(
    world: &World,
    x_m: f64,
    y_m: f64,
    yaw_deg: f64,
    head: HeadJoints,
) -> Isometry3<f64> {
    body_at(world, x_m, y_m, yaw_deg) * body_from_camera(head)
}
