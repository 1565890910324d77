//! Pictures for `aibo-nav reproduce`'s report that no experiment makes on its own.
//!
//! - [`vanishing_point_overlay`]: like the thesis's Figure 3.4, a robot frame walking down the
//!   T-maze's stem with the pair's motion vectors (A's keypoint to B's, green), this pair's
//!   vanishing point (red cross), the average over the last h pairs the controller steers by
//!   (yellow cross) and the true heading over that pair (blue vertical line at
//!   u = cx + fx·tan(heading); ground truth).

use std::sync::Arc;

use crate::robot::WalkCommand;
use crate::sim_robot::draw_path;
use crate::vision::{Estimate, FrameFeatures, Motion, VisionModule, VisionParams};

use super::ground_truth::true_heading_rad;
use super::sim_run::{intrinsics, record, rendering_robot};
use super::{ExperimentError, ExperimentOptions, load_world};

/// Frames between the two of a pair (10 Hz, as Table 4.2).
const STRIDE: usize = 3;
/// Frames before the first pair (the walk reaches its speed).
const WARM_UP: usize = 30;
/// Pairs before the one drawn (the average over h fills).
const PAIRS: usize = 8;
/// The picture is the 208×160 frame scaled by this.
const SCALE: u32 = 3;

/// Motion vectors (sRGB).
pub const MOTION_COLOUR: [u8; 3] = [0, 230, 0];
/// This pair's vanishing point.
pub const VANISHING_POINT_COLOUR: [u8; 3] = [255, 40, 40];
/// The average over the last h pairs.
pub const AVERAGED_COLOUR: [u8; 3] = [255, 220, 0];
/// The true heading.
pub const TRUE_HEADING_COLOUR: [u8; 3] = [60, 140, 255];

/// The vanishing-point overlay (module docs) of a walk in `options`' world with its seed, as a
/// PNG.
pub fn vanishing_point_overlay(options: &ExperimentOptions) -> Result<Vec<u8>, ExperimentError> {
    let (world, assets) = load_world(options)?;
    let camera = intrinsics(&world);
    let mut robot = rendering_robot(&world, &assets, options.seed)?;
    let frames = record(&mut robot, WARM_UP + PAIRS * STRIDE + 1, false, |_| {
        WalkCommand::new(1.0, 0.0, 0.0)
    })?;
    let mut module = VisionModule::new(VisionParams {
        camera,
        ..Default::default()
    })?;
    let mut previous: Option<Arc<FrameFeatures>> = None;
    let mut drawn = None;
    for k in (WARM_UP..frames.len()).step_by(STRIDE) {
        let step = module.step(&frames[k].observation, Motion::Forward)?;
        let fa = previous.replace(step.frame.clone());
        if let (
            Some(pair),
            Some(fa),
            Estimate::Heading {
                point, averaged, ..
            },
        ) = (&step.pair, fa, &step.estimate)
        {
            let a = pair.frame_a as usize;
            let truth =
                true_heading_rad(&frames[a].world_from_camera, &frames[k].world_from_camera);
            let vectors: Vec<([f32; 2], [f32; 2])> = pair
                .inliers
                .iter()
                .map(|c| {
                    let (ka, kb) = (
                        &fa.features.keypoints[c.a as usize],
                        &step.frame.features.keypoints[c.b as usize],
                    );
                    ([ka.x, ka.y], [kb.x, kb.y])
                })
                .collect();
            drawn = Some((k, vectors, *point, *averaged, truth));
        }
    }
    let shown = drawn.as_ref().map_or(frames.len() - 1, |d| d.0);
    let gray = frames[shown]
        .observation
        .image
        .as_ref()
        .expect("a rendering robot's frames have images");
    let (w, h) = (gray.width(), gray.height());
    let pixels = gray.pixels();
    let mut image = image::RgbImage::new(w * SCALE, h * SCALE);
    for (x, y, p) in image.enumerate_pixels_mut() {
        let v = pixels[((y / SCALE) * w + x / SCALE) as usize];
        *p = image::Rgb([v, v, v]);
    }
    if let Some((_, vectors, point, averaged, truth)) = drawn {
        let s = f64::from(SCALE);
        let at = |p: [f32; 2]| (f64::from(p[0]) * s, f64::from(p[1]) * s);
        for (a, b) in &vectors {
            draw_path(&mut image, &[at(*a), at(*b)], MOTION_COLOUR);
        }
        let u = (f64::from(camera.cx) + f64::from(camera.fx) * libm::tan(truth)) * s;
        draw_path(
            &mut image,
            &[(u, 0.0), (u, f64::from(h * SCALE))],
            TRUE_HEADING_COLOUR,
        );
        for (p, colour) in [(averaged, AVERAGED_COLOUR), (point, VANISHING_POINT_COLOUR)] {
            let (x, y) = at(p);
            draw_path(&mut image, &[(x - 9.0, y), (x + 9.0, y)], colour);
            draw_path(&mut image, &[(x, y - 9.0), (x, y + 9.0)], colour);
        }
    }
    let mut png = Vec::new();
    image.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)?;
    Ok(png)
}
