//! Ground-truth paths drawn over the zenith view: the picture of an experiment's runs.
//!
//! The background is the zenith camera's view of the world with the robot at the world's
//! (unperturbed) start pose; each path is the body origin's ground-truth track projected on the
//! floor through the zenith pinhole. Open-loop paths are drawn first (orange), closed-loop ones
//! over them (white).

use crate::control::LoopMode;
use crate::render::{RenderError, Renderer, SceneState};
use crate::robot::GroundTruth;
use crate::sim::world_from_body;
use crate::sim_robot::draw_path;
use crate::world::World;

/// Colour of closed-loop paths (sRGB).
pub const CLOSED_LOOP_COLOUR: [u8; 3] = [255, 255, 255];
/// Colour of open-loop paths (sRGB).
pub const OPEN_LOOP_COLOUR: [u8; 3] = [255, 150, 0];

/// The zenith view of `world` with every path of `paths` drawn on it.
pub fn draw_paths_over_zenith(
    renderer: &mut Renderer,
    world: &World,
    paths: &[(LoopMode, &[GroundTruth])],
) -> Result<image::RgbImage, RenderError> {
    let s = &world.start;
    let body = world_from_body(
        s.x_m,
        s.y_m,
        world.robot.body_height_m,
        s.yaw_rad,
        world.robot.body_pitch_rad,
        0.0,
    );
    let mut image = renderer.render_zenith(&SceneState {
        world_from_body: body,
        time_s: 0.0,
    })?;
    for wanted in [LoopMode::Open, LoopMode::Closed] {
        let colour = match wanted {
            LoopMode::Closed => CLOSED_LOOP_COLOUR,
            LoopMode::Open => OPEN_LOOP_COLOUR,
        };
        for (mode, path) in paths {
            if *mode != wanted {
                continue;
            }
            let pixels: Vec<(f64, f64)> = path
                .iter()
                .map(|t| world.zenith_camera.project(t.x_m, t.y_m, 0.0))
                .collect();
            draw_path(&mut image, &pixels, colour);
        }
    }
    Ok(image)
}
