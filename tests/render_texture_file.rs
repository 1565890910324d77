//! Guards `Texture::File`: an image next to the world file is loaded (as sRGB), stretched over
//! a wall face so that it reads left to right from in front; a missing file is refused with an
//! error naming it, an image over the decoder's memory limit with the size it claims and the
//! limit.

mod common;

use aibo_nav::render::{RenderError, Renderer, SceneState};
use aibo_nav::world::World;
use nalgebra::Isometry3;

fn world_with_wall_texture(dir: &std::path::Path, file: &str) -> World {
    let text = std::fs::read_to_string(common::render::repo().join("tests/worlds/geometry.ron"))
        .unwrap()
        .replace("texture: Flat(0.35)", &format!("texture: File({file:?})"));
    let path = dir.join("world.ron");
    std::fs::write(&path, &text).unwrap();
    World::load(&path).unwrap()
}

#[test]
fn a_wall_image_is_loaded_beside_the_world_and_reads_left_to_right() {
    let dir = tempfile::tempdir().unwrap();
    // Left half white, right half black.
    let image = image::RgbImage::from_fn(64, 16, |x, _| {
        if x < 32 {
            image::Rgb([255; 3])
        } else {
            image::Rgb([0; 3])
        }
    });
    image.save(dir.path().join("wall.png")).unwrap();
    let world = world_with_wall_texture(dir.path(), "wall.png");
    let g = common::render::gpu();
    let mut renderer = Renderer::new(&g.device, &g.queue, &world, dir.path()).unwrap();
    // Facing the wall (x = 0.99) from 0.55 m: its left half (y > 0) is on the image's left.
    let camera = common::render::camera_at(
        &world,
        0.45,
        0.0,
        0.0,
        common::render::head_deg(0.0, 0.0, 15.0),
    );
    let state = SceneState {
        world_from_body: Isometry3::identity(),
        time_s: 0.0,
    };
    let frame = renderer.render_robot_image(&camera, &state).unwrap();
    let (left, right) = (frame.get(40, 30), frame.get(170, 30));
    assert!(left > 100 && right < 5, "left {left}, right {right}");
}

#[test]
fn a_missing_wall_image_is_refused_with_its_path() {
    let dir = tempfile::tempdir().unwrap();
    let world = world_with_wall_texture(dir.path(), "missing.png");
    let g = common::render::gpu();
    match Renderer::new(&g.device, &g.queue, &world, dir.path()) {
        Err(e @ RenderError::TextureFile { .. }) => {
            assert!(
                e.to_string()
                    .contains(&dir.path().join("missing.png").display().to_string()),
                "{e}"
            );
        }
        other => panic!("expected a texture-file error, got {other:?}"),
    }
}

#[test]
fn a_wall_image_over_the_decoders_memory_limit_names_its_size_and_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    // A PNM header claiming 20000 × 20000 RGB pixels (1.1 GiB decoded), no pixels.
    std::fs::write(dir.path().join("huge.ppm"), b"P6\n20000 20000\n255\n").unwrap();
    let world = world_with_wall_texture(dir.path(), "huge.ppm");
    let g = common::render::gpu();
    match Renderer::new(&g.device, &g.queue, &world, dir.path()) {
        Err(e @ RenderError::TextureFile { .. }) => {
            let text = e.to_string();
            assert!(text.contains("huge.ppm"), "{text}");
            assert!(text.contains("20000×20000"), "{text}");
            assert!(text.contains("memory limit of 512 MiB"), "{text}");
        }
        other => panic!("expected a texture-file error, got {other:?}"),
    }
}
