//! Guards that the walls, floor and lab give a feature detector something to work with at the
//! scales SURF looks at, along a drive down the T-maze's stem (issue 3, "Texture"), and that a
//! plot far larger than the thesis's still gets (coarser) grass within the texture-size cap.

mod common;

use aibo_nav::render::{Renderer, SceneState};
use aibo_nav::robot::{GrayFrame, Robot, WalkCommand};
use aibo_nav::sim::Simulator;
use aibo_nav::sim_robot::SimRobot;

const WORLD: &str = "worlds/tmaze.ron";

/// The image blurred by a 4 × 4 box ("valid" part only: (w − 3) × (h − 3)).
fn box_blur_4(frame: &GrayFrame) -> (usize, usize, Vec<f64>) {
    let (w, h) = (frame.width() as usize, frame.height() as usize);
    let p = frame.pixels();
    let (bw, bh) = (w - 3, h - 3);
    let mut out = Vec::with_capacity(bw * bh);
    for y in 0..bh {
        for x in 0..bw {
            let mut s = 0.0;
            for dy in 0..4 {
                for dx in 0..4 {
                    s += p[(y + dy) * w + x + dx] as f64;
                }
            }
            out.push(s / 16.0);
        }
    }
    (bw, bh, out)
}

fn variance(v: impl Iterator<Item = f64> + Clone) -> f64 {
    let n = v.clone().count() as f64;
    let mean = v.clone().sum::<f64>() / n;
    v.map(|x| (x - mean).powi(2)).sum::<f64>() / n
}

/// (fraction of 16 × 16 blocks of the blurred image with σ ≥ 8 grey levels, share of the
/// variance that survives the blur).
fn texture_stats(frame: &GrayFrame) -> (f64, f64) {
    let (bw, bh, blurred) = box_blur_4(frame);
    let (mut textured, mut blocks) = (0, 0);
    for by in 0..bh / 16 {
        for bx in 0..bw / 16 {
            let block = (0..256).map(|i| blurred[(by * 16 + i / 16) * bw + bx * 16 + i % 16]);
            blocks += 1;
            if variance(block).sqrt() >= 8.0 {
                textured += 1;
            }
        }
    }
    let original = variance(frame.pixels().iter().map(|&p| p as f64));
    let kept = variance(blurred.iter().copied());
    (textured as f64 / blocks as f64, kept / original)
}

fn mean_abs_diff(a: &GrayFrame, b: &GrayFrame) -> f64 {
    a.pixels()
        .iter()
        .zip(b.pixels())
        .map(|(&x, &y)| (x as f64 - y as f64).abs())
        .sum::<f64>()
        / a.pixels().len() as f64
}

/// Frames of the simulated robot walking down the stem at full speed (no noise, so that it stays
/// in the corridor), every `step` frames from frame 0: the renderer is posed by the simulator's
/// head chain and gait.
fn stem_drive_frames(frames: u32, step: usize) -> Vec<(u32, GrayFrame)> {
    let world = common::render::world_file(WORLD).without_noise();
    let g = common::render::gpu();
    let renderer = Renderer::new(
        &g.device,
        &g.queue,
        &world,
        &common::render::repo().join("worlds"),
    )
    .unwrap();
    let mut robot = SimRobot::with_renderer(Simulator::new(&world, 0).unwrap(), renderer);
    let mut out = Vec::new();
    for k in 0..=frames {
        let observation = robot.next_observation().unwrap();
        assert_eq!(observation.frame, k);
        if (k as usize).is_multiple_of(step) {
            out.push((k, observation.image.unwrap()));
        }
        robot.send_walk(WalkCommand::new(1.0, 0.0, 0.0)).unwrap();
    }
    let truth = robot.ground_truth().unwrap();
    assert!(
        truth.x_m > 0.3 && !truth.in_contact && truth.contact_onsets == 0,
        "walked down the stem: {truth}"
    );
    out
}

#[test]
fn frames_down_the_stem_are_textured_at_surf_scales_and_change_while_walking() {
    // 10.5 s of walking covers 1.68 m: from the start to 0.3 m before the crossbar wall.
    let frames = stem_drive_frames(315, 10);
    let mut report = String::new();
    let mut failures = Vec::new();
    for (k, frame) in &frames {
        let (textured, kept) = texture_stats(frame);
        report += &format!(
            "frame {k:3}: textured blocks {:.0} %, variance kept {:.0} %\n",
            textured * 100.0,
            kept * 100.0
        );
        if textured < 0.8 || kept < 0.3 {
            failures.push(*k);
        }
    }
    for pair in frames.windows(2) {
        let mad = mean_abs_diff(&pair[0].1, &pair[1].1);
        report += &format!("frames {:3} → {:3}: MAD {mad:.1}\n", pair[0].0, pair[1].0);
        if mad < 2.0 {
            failures.push(pair[1].0);
        }
    }
    eprintln!("{report}");
    assert!(
        failures.is_empty(),
        "frames failing: {failures:?}\n{report}"
    );
}

#[test]
fn a_sixty_metre_plot_renders_grass_within_the_texture_cap() {
    // Uncapped, 2.5 mm grass texels would need a 24 000-texel-wide texture: beyond the device's
    // limit, and about half a gigabyte painted.
    let mut world = common::render::world_file(WORLD);
    world.plot.length_m = 60.0;
    let g = common::render::gpu();
    let mut renderer = Renderer::new(
        &g.device,
        &g.queue,
        &world,
        &common::render::repo().join("worlds"),
    )
    .expect("the plot's texture is capped");
    let camera = common::render::camera_at(
        &world,
        world.start.x_m,
        world.start.y_m,
        0.0,
        common::render::head_deg(0.0, -30.0, -20.0),
    );
    let frame = renderer
        .render_robot_image(
            &camera,
            &SceneState {
                world_from_body: nalgebra::Isometry3::identity(),
                time_s: 0.0,
            },
        )
        .unwrap();
    // The bottom rows see the grass just ahead: textured, not one flat grey.
    let rows = frame.height() - 40..frame.height();
    let floor: Vec<f64> = rows
        .flat_map(|j| (0..frame.width()).map(move |i| (i, j)))
        .map(|(i, j)| frame.get(i, j) as f64)
        .collect();
    let spread = variance(floor.iter().copied());
    assert!(spread > 4.0, "grass variance {spread:.1}");
}
