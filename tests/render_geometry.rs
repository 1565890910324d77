//! Guards the cameras' geometry independently of the renderer's own matrices: patches at known
//! world points land, by their image centroid, within 1 px of where a separate pinhole formula
//! (the world file's intrinsics and the head's kinematic chain) puts them; the zenith camera
//! likewise, the robot's marker included; the depth at known wall points is right within 1 %;
//! through a lens too, where the image without depth is the image with it.

mod common;

use aibo_nav::render::{Patch, SceneState, marker_centres_in_body};
use aibo_nav::robot::GrayFrame;
use aibo_nav::world::World;
use nalgebra::{Isometry3, Point3, Vector3};

const WORLD: &str = "tests/worlds/geometry.ron";

/// The test's own pinhole: u = cx + fx·x/z, v = cy + fy·y/z (CONVENTIONS.md), in the camera
/// frame (+z forward, +x right, +y down).
fn pinhole_from_world(
    world: &World,
    world_from_camera: &Isometry3<f64>,
    p: &Point3<f64>,
) -> (f64, f64) {
    let c = &world.robot_camera;
    let q = world_from_camera.inverse_transform_point(p);
    (c.cx + c.fx * q.x / q.z, c.cy + c.fy * q.y / q.z)
}

/// The world point seen at pixel (u, v) at depth z along the optical axis.
fn back_project(
    world: &World,
    world_from_camera: &Isometry3<f64>,
    u: f64,
    v: f64,
    z: f64,
) -> Point3<f64> {
    let c = &world.robot_camera;
    world_from_camera * Point3::new((u - c.cx) / c.fx * z, (v - c.cy) / c.fy * z, z)
}

/// A white patch facing the camera, centred on the ray through pixel (u, v) at depth `z` along
/// the optical axis (or nearer, where that ray would meet the floor first), `width_px` pixels
/// wide at any depth.
fn facing_patch(
    world: &World,
    camera: &Isometry3<f64>,
    (u, v, z): (f64, f64, f64),
    width_px: f64,
) -> Patch {
    let mut depth = z;
    let mut centre = back_project(world, camera, u, v, depth);
    while centre.z < 0.05 {
        depth *= 0.8;
        centre = back_project(world, camera, u, v, depth);
    }
    Patch {
        centre_m: centre,
        normal: camera.translation.vector - centre.coords,
        size_m: width_px * depth / world.robot_camera.fx,
        colour: [1.0; 3],
    }
}

/// The centroid of a white patch in a robot-camera frame near where it is expected, and its
/// distance from there: (u, v, pixel count, error in pixels).
fn grey_centroid(img: &GrayFrame, expected: (f64, f64)) -> (f64, f64, usize, f64) {
    let (u, v, n) = centroid(
        |i, j| img.get(i, j) as f64,
        (img.width(), img.height()),
        expected,
        10.0,
        70.0,
    );
    let err = ((u - expected.0).powi(2) + (v - expected.1).powi(2)).sqrt();
    (u, v, n, err)
}

/// Centroid of the pixels brighter than `threshold` within `radius` of (u, v): (u, v, count).
fn centroid(
    pixel: impl Fn(u32, u32) -> f64,
    size: (u32, u32),
    near: (f64, f64),
    radius: f64,
    threshold: f64,
) -> (f64, f64, usize) {
    let (mut su, mut sv, mut n) = (0.0, 0.0, 0usize);
    for j in 0..size.1 {
        for i in 0..size.0 {
            let (pu, pv) = (i as f64 + 0.5, j as f64 + 0.5);
            if (pu - near.0).abs() <= radius
                && (pv - near.1).abs() <= radius
                && pixel(i, j) > threshold
            {
                su += pu;
                sv += pv;
                n += 1;
            }
        }
    }
    (su / n as f64, sv / n as f64, n)
}

#[test]
fn robot_camera_patches_land_where_the_pinhole_and_head_chain_put_them() {
    let world = common::render::world_file(WORLD);
    let mut renderer = common::render::renderer(WORLD);
    // Body poses and head angles (pan, tilt, nod in degrees), panned ±30° and nodded.
    let cases = [
        ((-0.6, 0.1, 5.0), (0.0, 0.0, 0.0)),
        ((-0.6, 0.1, 5.0), (30.0, 0.0, 0.0)),
        ((-0.4, -0.2, -20.0), (-30.0, -10.0, 0.0)),
        ((-0.5, 0.3, 10.0), (0.0, -20.0, 25.0)),
        ((-0.3, 0.0, 0.0), (-30.0, 0.0, -12.0)),
    ];
    // Off-centre targets: (u, v) in pixels and the depth along the optical axis.
    let targets = [
        (40.3, 30.7, 0.6),
        (172.6, 41.2, 0.8),
        (101.0, 88.0, 0.7),
        (55.5, 128.4, 0.5),
        (181.2, 131.9, 0.9),
    ];
    let mut report = String::new();
    let mut worst: f64 = 0.0;
    let (mut sum, mut count) = (0.0, 0);
    for ((x, y, yaw), (pan, tilt, nod)) in cases {
        let camera =
            common::render::camera_at(&world, x, y, yaw, common::render::head_deg(pan, tilt, nod));
        let patches: Vec<Patch> = targets
            .iter()
            .map(|&target| facing_patch(&world, &camera, target, 12.0))
            .collect();
        renderer.set_patches(&patches);
        let state = SceneState {
            world_from_body: Isometry3::identity(),
            time_s: 0.0,
        };
        let view = renderer.render_robot(&camera, &state).unwrap();
        let img = &view.image;
        for p in &patches {
            let expected = pinhole_from_world(&world, &camera, &p.centre_m);
            let (u, v, n, err) = grey_centroid(img, expected);
            report += &format!(
                "pose ({x}, {y}, {yaw}°) head ({pan}, {tilt}, {nod})°: expected ({:.2}, {:.2}), centroid ({u:.2}, {v:.2}) of {n} px, error {err:.2} px\n",
                expected.0, expected.1
            );
            assert!(n >= 100, "patch not seen\n{report}");
            worst = worst.max(err);
            sum += err;
            count += 1;
        }
    }
    eprintln!("{report}");
    assert!(worst <= 1.0, "worst error {worst:.2} px\n{report}");
    // A half-pixel slip in the pixel-centre convention would show as a mean error near 0.5.
    assert!(
        sum / count as f64 <= 0.35,
        "mean error {:.2} px\n{report}",
        sum / count as f64
    );
    renderer.set_patches(&[]);
}

#[test]
fn robot_camera_depth_at_known_wall_points_is_right_within_one_percent() {
    let world = common::render::world_file(WORLD);
    let mut renderer = common::render::renderer(WORLD);
    renderer.set_patches(&[]);
    let wall_face_x = 0.99;
    let wall_top = 0.4;
    let mut checked = 0;
    for ((x, y, yaw), (pan, tilt, nod)) in [
        ((0.5, 0.0, 0.0), (0.0, 0.0, 0.0)),
        ((0.3, 0.2, 20.0), (-30.0, -5.0, 10.0)),
        ((0.7, -0.3, -10.0), (30.0, 0.0, 20.0)),
    ] {
        let camera =
            common::render::camera_at(&world, x, y, yaw, common::render::head_deg(pan, tilt, nod));
        let state = SceneState {
            world_from_body: Isometry3::identity(),
            time_s: 0.0,
        };
        let view = renderer.render_robot(&camera, &state).unwrap();
        let c = &world.robot_camera;
        for (i, j) in [(20u32, 20u32), (104, 40), (190, 30), (60, 70), (150, 60)] {
            // The ray through the centre of pixel (i, j), in the world.
            let dir_cam = Vector3::new(
                (i as f64 + 0.5 - c.cx) / c.fx,
                (j as f64 + 0.5 - c.cy) / c.fy,
                1.0,
            );
            let dir = camera.rotation * dir_cam;
            let origin = camera.translation.vector;
            if dir.x <= 1e-6 {
                continue;
            }
            let s = (wall_face_x - origin.x) / dir.x;
            let hit = origin + dir * s;
            if hit.z < 0.02 || hit.z > wall_top - 0.02 || hit.y.abs() > 0.95 {
                continue; // the floor or the lab, not the wall
            }
            let expected = s; // dir_cam.z = 1: the ray parameter is the depth along the axis
            let got = view.depth_m[(j * c.width + i) as usize] as f64;
            assert!(
                ((got - expected) / expected).abs() < 0.01,
                "pixel ({i}, {j}) from ({x}, {y}, {yaw}°): depth {got:.4} m, expected {expected:.4} m"
            );
            checked += 1;
        }
    }
    assert!(checked >= 8, "only {checked} wall pixels checked");
}

#[test]
fn zenith_patches_and_the_robot_marker_land_where_the_pinhole_puts_them() {
    let world = common::render::world_file(WORLD);
    let mut renderer = common::render::renderer(WORLD);
    let z = &world.zenith_camera;
    // The test's own zenith pinhole: straight down from height_m, u along +x, v along −y.
    let f = z.width as f64 / 2.0 / (z.hfov_rad / 2.0).tan();
    let project = |p: &Point3<f64>| {
        let depth = z.height_m - p.z;
        (
            z.width as f64 / 2.0 + f * p.x / depth,
            z.height as f64 / 2.0 - f * p.y / depth,
        )
    };
    let points = [
        (-1.45, 1.0),
        (1.3, -1.05),
        (0.55, 0.35),
        (-0.25, -0.75),
        (0.0, 0.0),
    ];
    let patches: Vec<Patch> = points
        .iter()
        .map(|&(x, y)| Patch {
            centre_m: Point3::new(x, y, 0.005),
            normal: Vector3::z(),
            size_m: 0.05,
            colour: [1.0; 3],
        })
        .collect();
    renderer.set_patches(&patches);
    let body = common::render::body_at(&world, 0.4, -0.5, 30.0);
    let img = renderer
        .render_zenith(&SceneState {
            world_from_body: body,
            time_s: 0.0,
        })
        .unwrap();
    renderer.set_patches(&[]);
    let size = img.dimensions();
    let mut report = String::new();
    let mut worst: f64 = 0.0;
    let white = |i: u32, j: u32| {
        let p = img.get_pixel(i, j).0;
        p[0].min(p[1]).min(p[2]) as f64
    };
    for p in &patches {
        let expected = project(&p.centre_m);
        let (u, v, n) = centroid(white, size, expected, 12.0, 200.0);
        let err = ((u - expected.0).powi(2) + (v - expected.1).powi(2)).sqrt();
        report += &format!(
            "patch at {:?}: expected ({:.2}, {:.2}), centroid ({u:.2}, {v:.2}) of {n} px\n",
            p.centre_m, expected.0, expected.1
        );
        assert!(n >= 20, "patch not seen\n{report}");
        worst = worst.max(err);
    }
    // The marker: red at the rear, blue near the head, on the trunk's top.
    let (red_in_body, blue_in_body) = marker_centres_in_body(&world.robot);
    for (name, centre, is_colour) in [
        (
            "red",
            body * red_in_body,
            Box::new(|p: [u8; 3]| p[0] > 150 && p[1] < 60 && p[2] < 60)
                as Box<dyn Fn([u8; 3]) -> bool>,
        ),
        (
            "blue",
            body * blue_in_body,
            Box::new(|p: [u8; 3]| p[2] > 150 && p[0] < 60 && p[1] < 60),
        ),
    ] {
        let expected = project(&centre);
        let (u, v, n) = centroid(
            |i, j| {
                if is_colour(img.get_pixel(i, j).0) {
                    1.0
                } else {
                    0.0
                }
            },
            size,
            expected,
            12.0,
            0.5,
        );
        let err = ((u - expected.0).powi(2) + (v - expected.1).powi(2)).sqrt();
        report += &format!(
            "{name} marker: expected ({:.2}, {:.2}), centroid ({u:.2}, {v:.2}) of {n} px\n",
            expected.0, expected.1
        );
        assert!(n >= 20, "{name} marker not seen\n{report}");
        worst = worst.max(err);
    }
    eprintln!("{report}");
    assert!(worst <= 1.0, "worst error {worst:.2} px\n{report}");
}

#[test]
fn with_a_lens_patches_land_where_the_distorted_pinhole_puts_them() {
    let mut world = common::render::world_file(WORLD);
    // A stronger barrel than Tekkotsu's calibration (−0.147, 0.385, −0.0035, 0.00013, 0), whose
    // terms nearly cancel at the corners: here the corners move by several pixels.
    let k = [-0.3, 0.12, 0.002, -0.001, 0.0];
    world.robot_camera.distortion = Some(k);
    let g = common::render::gpu();
    let mut renderer =
        aibo_nav::render::Renderer::new(&g.device, &g.queue, &world, common::render::repo())
            .unwrap();
    // The test's own lens: OpenCV's Brown–Conrady with (k1, k2, p1, p2, k3).
    let c = world.robot_camera.clone();
    let project = |camera: &Isometry3<f64>, p: &Point3<f64>| {
        let q = camera.inverse_transform_point(p);
        let (x, y) = (q.x / q.z, q.y / q.z);
        let r2 = x * x + y * y;
        let radial = 1.0 + k[0] * r2 + k[1] * r2 * r2 + k[4] * r2 * r2 * r2;
        let xd = x * radial + 2.0 * k[2] * x * y + k[3] * (r2 + 2.0 * x * x);
        let yd = y * radial + k[2] * (r2 + 2.0 * y * y) + 2.0 * k[3] * x * y;
        (c.cx + c.fx * xd, c.cy + c.fy * yd)
    };
    let mut report = String::new();
    let (mut worst, mut max_bend): (f64, f64) = (0.0, 0.0);
    for ((x, y, yaw), (pan, tilt, nod)) in [
        ((-0.6, 0.1, 5.0), (30.0, 0.0, 0.0)),
        ((-0.5, 0.3, 10.0), (-30.0, -20.0, 25.0)),
    ] {
        let camera =
            common::render::camera_at(&world, x, y, yaw, common::render::head_deg(pan, tilt, nod));
        // Ideal-pinhole targets, the corners included, where the lens bends most.
        let patches: Vec<Patch> = [
            (14.0, 12.0, 0.6),
            (195.0, 15.0, 0.7),
            (104.0, 84.0, 0.6),
            (16.0, 146.0, 0.3),
            (192.0, 148.0, 0.3),
        ]
        .iter()
        .map(|&target| facing_patch(&world, &camera, target, 10.0))
        .collect();
        renderer.set_patches(&patches);
        let state = SceneState {
            world_from_body: Isometry3::identity(),
            time_s: 0.0,
        };
        let view = renderer.render_robot(&camera, &state).unwrap();
        let img = &view.image;
        // The image alone (no depth drawn) is the same image.
        let image_only = renderer.render_robot_image(&camera, &state).unwrap();
        assert!(&image_only == img, "the image differs without depth");
        for p in &patches {
            let expected = project(&camera, &p.centre_m);
            let ideal = pinhole_from_world(&world, &camera, &p.centre_m);
            let bend = ((ideal.0 - expected.0).powi(2) + (ideal.1 - expected.1).powi(2)).sqrt();
            let (u, v, n, err) = grey_centroid(img, expected);
            report += &format!(
                "head ({pan}, {tilt}, {nod})°: expected ({:.2}, {:.2}) (the lens moved it {bend:.1} px), centroid ({u:.2}, {v:.2}) of {n} px\n",
                expected.0, expected.1
            );
            assert!(n >= 50, "patch not seen\n{report}");
            worst = worst.max(err);
            max_bend = max_bend.max(bend);
            // The depth travels with the lens: the patch's centre pixel has its depth.
            let (i, j) = (expected.0 as u32, expected.1 as u32);
            let q = camera.inverse_transform_point(&p.centre_m);
            let got = view.depth_m[(j * img.width() + i) as usize] as f64;
            assert!(
                ((got - q.z) / q.z).abs() < 0.01,
                "depth {got:.4} at ({i}, {j}), expected {:.4}",
                q.z
            );
        }
    }
    eprintln!("{report}");
    assert!(worst <= 1.0, "worst error {worst:.2} px\n{report}");
    assert!(
        max_bend >= 5.0,
        "the lens must matter: {max_bend:.1} px\n{report}"
    );
}
