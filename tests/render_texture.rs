//! Guards that the walls, floor and lab give a feature detector something to work with at the
//! scales SURF looks at, along a drive down the T-maze's stem (issue 3, "Texture").

mod common;

use aibo_nav::render::SceneState;
use aibo_nav::robot::GrayFrame;
use aibo_nav::sim::world_from_body;
use nalgebra::Isometry3;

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

/// The camera along a walk down the stem at full speed (0.16 m/s, 30 frames/s), with the gait's
/// bob, sway and roll at the trot period.
fn stem_walk_camera(world: &aibo_nav::world::World, frame: u32) -> Isometry3<f64> {
    let t = frame as f64 / 30.0;
    let phase = 2.0 * std::f64::consts::PI * t / world.walk.gait_period_s;
    let x = world.start.x_m + 0.16 * t;
    let body = world_from_body(
        x,
        world.walk.sway_m * libm::sin(phase),
        world.robot.body_height_m + world.walk.bob_m * libm::sin(2.0 * phase),
        0.0,
        world.robot.body_pitch_rad,
        world.walk.roll_rad * libm::sin(phase),
    );
    body * aibo_nav::sim::body_from_camera(Default::default())
}

#[test]
fn frames_down_the_stem_are_textured_at_surf_scales_and_change_while_walking() {
    let world = common::render::world_file("worlds/tmaze.ron");
    let mut renderer = common::render::renderer("worlds/tmaze.ron");
    let mut frames = Vec::new();
    // 10.5 s of walking covers 1.68 m: from the start to 0.3 m before the crossbar wall.
    for k in (0..=315).step_by(10) {
        let state = SceneState {
            world_from_body: Isometry3::identity(),
            time_s: k as f64 / 30.0,
        };
        let frame = renderer
            .render_robot_image(&stem_walk_camera(&world, k), &state)
            .unwrap();
        frames.push((k, frame));
    }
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
