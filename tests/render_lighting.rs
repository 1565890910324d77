//! Guards the renderer's radiometry and its time-dependent scene: the robot camera's grey is
//! linear luminance and the zenith camera's colour is sRGB (flat surfaces match ambient +
//! directional shading exactly), flat textures are flat, the scripted light schedule scales the
//! light, and occluders cross the zenith view, not the robot's.

mod common;

use aibo_nav::render::{Renderer, SceneState};
use aibo_nav::world::{LightChange, Occluder, World};
use nalgebra::{Isometry3, Vector3};

fn renderer_for(world: &World) -> Renderer {
    let g = common::render::gpu();
    Renderer::new(&g.device, &g.queue, world, common::render::repo()).unwrap()
}

/// Ambient + directional shading of a flat reflectance on a surface with normal `n`.
fn shaded(world: &World, reflectance: f64, n: Vector3<f64>, scale: f64) -> f64 {
    let (x, y, z) = world.lighting.direction;
    let to_light = -Vector3::new(x, y, z).normalize();
    reflectance
        * scale
        * (world.lighting.ambient + world.lighting.directional * n.dot(&to_light).max(0.0))
}

fn srgb_encode(l: f64) -> f64 {
    if l <= 0.0031308 {
        12.92 * l
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    }
}

#[test]
fn robot_grey_is_linear_luminance_and_zenith_colour_is_srgb() {
    let world = common::render::world_file("tests/worlds/geometry.ron");
    let mut renderer = common::render::renderer("tests/worlds/geometry.ron");
    renderer.set_patches(&[]);
    // Facing the flat wall (reflectance 0.35, face normal −x) from 0.5 m.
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
    let view = renderer.render_robot(&camera, &state).unwrap();
    let expected = 255.0 * shaded(&world, 0.35, -Vector3::x(), 1.0);
    // The wall fills the upper middle of the image; every pixel there is the same grey.
    let mut values = Vec::new();
    for j in 10..50 {
        for i in 40..170 {
            values.push(view.image.get(i, j));
        }
    }
    let (min, max) = (*values.iter().min().unwrap(), *values.iter().max().unwrap());
    assert_eq!(min, max, "a flat texture is flat");
    assert!(
        (min as f64 - expected).abs() <= 1.0,
        "grey {min}, linear luminance predicts {expected:.1}"
    );

    // The floor (reflectance 0.25) seen from above, sRGB-encoded.
    let body = common::render::body_at(&world, -1.0, 0.5, 0.0);
    let top = renderer
        .render_zenith(&SceneState {
            world_from_body: body,
            time_s: 0.0,
        })
        .unwrap();
    let expected = 255.0 * srgb_encode(shaded(&world, 0.25, Vector3::z(), 1.0));
    let p = top.get_pixel(240, 300).0;
    for c in p {
        assert!(
            (c as f64 - expected).abs() <= 1.0,
            "zenith floor {p:?}, sRGB predicts {expected:.1}"
        );
    }
}

#[test]
fn the_light_schedule_scales_both_cameras() {
    let mut world = common::render::world_file("tests/worlds/geometry.ron");
    world.lighting.schedule = vec![
        LightChange {
            t_s: 2.0,
            scale: 0.5,
        },
        LightChange {
            t_s: 4.0,
            scale: 1.2,
        },
    ];
    let mut renderer = renderer_for(&world);
    let camera = common::render::camera_at(
        &world,
        0.45,
        0.0,
        0.0,
        common::render::head_deg(0.0, 0.0, 15.0),
    );
    let body = common::render::body_at(&world, -1.0, 0.5, 0.0);
    for (t, scale) in [(0.0, 1.0), (2.5, 0.5), (5.0, 1.2)] {
        let state = SceneState {
            world_from_body: body,
            time_s: t,
        };
        let grey = renderer
            .render_robot_image(&camera, &state)
            .unwrap()
            .get(104, 30) as f64;
        let expected = 255.0 * shaded(&world, 0.35, -Vector3::x(), scale);
        assert!(
            (grey - expected).abs() <= 1.0,
            "t = {t} s: grey {grey}, expected {expected:.1}"
        );
        let top = renderer
            .render_zenith(&state)
            .unwrap()
            .get_pixel(240, 300)
            .0[1] as f64;
        let expected = 255.0 * srgb_encode(shaded(&world, 0.25, Vector3::z(), scale));
        assert!(
            (top - expected).abs() <= 1.0,
            "t = {t} s: zenith {top}, expected {expected:.1}"
        );
    }
}

#[test]
fn occluders_cross_the_zenith_view_and_not_the_robots() {
    let mut world = common::render::world_file("tests/worlds/geometry.ron");
    world.occluders = vec![Occluder {
        size_m: (0.4, 0.3),
        height_m: 1.6,
        grey: 0.02,
        path: vec![(1.0, -1.5, 0.0), (3.0, 1.5, 0.0)],
    }];
    let mut renderer = renderer_for(&world);
    let zc = &world.zenith_camera;
    let f = zc.focal_px();
    let body = common::render::body_at(&world, -1.2, 0.8, 0.0);
    // A robot camera looking at the wall, right under where the occluder passes.
    let camera = common::render::camera_at(&world, 0.0, 0.0, 0.0, Default::default());
    let mut robot_frames = Vec::new();
    for (t, x) in [
        (0.5, None),
        (2.0, Some(0.0)),
        (2.25, Some(0.375)),
        (3.5, None),
    ] {
        let state = SceneState {
            world_from_body: body,
            time_s: t,
        };
        let top = renderer.render_zenith(&state).unwrap();
        // Dark pixels: the occluder (reflectance 0.02, the only such dark thing).
        let dark: Vec<(u32, u32)> = top
            .enumerate_pixels()
            .filter(|(_, _, p)| p.0.iter().all(|&c| c < 60))
            .map(|(i, j, _)| (i, j))
            .collect();
        match x {
            None => assert!(
                dark.is_empty(),
                "t = {t} s: the occluder is gone, {} dark pixels",
                dark.len()
            ),
            Some(x) => {
                let n = dark.len() as f64;
                let u = dark.iter().map(|p| p.0 as f64 + 0.5).sum::<f64>() / n;
                let v = dark.iter().map(|p| p.1 as f64 + 0.5).sum::<f64>() / n;
                let depth = zc.height_m - 1.6;
                let (eu, ev) = (
                    zc.width as f64 / 2.0 + f * x / depth,
                    zc.height as f64 / 2.0,
                );
                assert!(
                    (u - eu).abs() < 1.0 && (v - ev).abs() < 1.0,
                    "t = {t} s: occluder at ({u:.1}, {v:.1}), expected ({eu:.1}, {ev:.1})"
                );
                let expected_area = (0.4 * f / depth) * (0.3 * f / depth);
                assert!(
                    (n - expected_area).abs() / expected_area < 0.05,
                    "area {n} px, expected {expected_area:.0}"
                );
            }
        }
        robot_frames.push(renderer.render_robot_image(&camera, &state).unwrap());
    }
    assert!(
        robot_frames.windows(2).all(|w| w[0] == w[1]),
        "the robot camera never sees the occluder"
    );
}
