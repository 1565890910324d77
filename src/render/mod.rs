//! Headless wgpu rendering of the robot camera and the zenith camera.
//!
//! No window, no surface: each camera draws into a texture (`RENDER_ATTACHMENT | COPY_SRC`) that
//! is copied into a staging buffer (`COPY_DST | MAP_READ`) and read back ([`readback`]). The
//! same code runs on a GPU and on the CPU through Mesa's lavapipe.
//!
//! ```text
//!   request_device() ──▶ Gpu { device, queue, info }        (the one place that picks an adapter:
//!                              │                              WGPU_BACKEND, WGPU_ADAPTER_NAME)
//!   World ─▶ Renderer::new(&device, &queue, &world, dir)    (once: textures, meshes, pipelines)
//!                              │
//!      render_robot(world_from_camera, state) ─▶ RobotView { 208×160 linear grey, depth in m }
//!      render_zenith(state)                   ─▶ 480×360 sRGB image
//! ```
//!
//! - Robot camera: the world file's pinhole (CONVENTIONS.md), 8-bit *linear* luminance
//!   (`R8Unorm`, Rec. 709 weights), depth in metres along the optical axis; with
//!   `robot_camera.distortion`, the image is bent by that Brown–Conrady lens
//!   ([`BrownConrady`]). It never draws the robot's own body, nor the occluders (which hang
//!   over the zenith view).
//! - Zenith camera: 8-bit sRGB (`Rgba8UnormSrgb`), straight down from above the plot centre; it
//!   shows the robot (a box with the red marker patch at the rear and the blue one near the head,
//!   thesis Figure 3.6), the goal landmark's red/blue squares, the lights of the schedule and the
//!   occluders.
//! - Lighting: ambient plus one directional light, scaled by the world's light schedule; no
//!   shadows.
//! - Textures: painted from the world's seed (`render::texture`): posters, bricks, graffiti, grass and
//!   the lab; or image files; or flat grey. Mipmapped, trilinear.
//!
//! This module uses `world` and `robot` types only; composing a camera pose from the head
//! chain is the caller's business (`sim::world_from_body` ∘ `sim::body_from_camera`).
//!
//! Errors: a missing adapter, a refused device, an unusable texture file or a world the renderer
//! cannot draw (a lens that bends too much to invert) are [`RenderError`]s; device errors while building the scene are
//! caught in error scopes and returned too. A device error while drawing a frame would be a bug
//! in this module, and wgpu's default handler panics on it.

mod camera;
mod depth;
mod device;
mod error;
mod lens;
pub mod readback;
mod renderer;
mod scene;
mod schedule;
mod texture;

pub use camera::{Pinhole, world_from_zenith_camera};
pub use depth::depth_to_mm_image;
pub use device::{Gpu, quiet_device_selection_layer, request_device};
pub use error::{NO_ADAPTER_MESSAGE, RenderError};
pub use lens::BrownConrady;
pub use renderer::{
    DEPTH_FORMAT, METRIC_DEPTH_FORMAT, ROBOT_FORMAT, ROBOT_NEAR_M, Renderer, RobotView, SceneState,
    ZENITH_FORMAT, ZENITH_NEAR_M,
};
pub use scene::{
    GOAL_HEIGHT_M, MARKER_BLUE, MARKER_RED, Patch, TRUNK_TOP_IN_BODY_M, marker_centres_in_body,
};
pub use schedule::{light_scale_at, occluder_position_at};
