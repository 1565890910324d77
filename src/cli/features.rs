//! `aibo-nav features IMG`: the SURF keypoints of an image (the thesis's setting).

use std::path::PathBuf;
use std::process::ExitCode;

use serde::Serialize;

use crate::vision::{Surf, SurfParams};

use super::gray_image::load_gray;

/// Arguments of `features`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The image (any format the `image` crate reads; colour becomes luminance).
    pub image: PathBuf,
    /// Print `{"width", "height", "keypoints": [...]}` as JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct KeypointJson {
    x: f32,
    y: f32,
    scale: f32,
    orientation_deg: f32,
    response: f32,
    laplacian_sign: i8,
}

#[derive(Serialize)]
struct FeaturesJson {
    width: u32,
    height: u32,
    keypoints: Vec<KeypointJson>,
}

/// Runs `features`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let frame = load_gray(&args.image)?;
    let mut surf = Surf::new(SurfParams::default())?;
    let features = surf.extract(&frame);
    if args.json {
        let out = FeaturesJson {
            width: frame.width(),
            height: frame.height(),
            keypoints: features
                .keypoints
                .iter()
                .map(|k| KeypointJson {
                    x: k.x,
                    y: k.y,
                    scale: k.scale,
                    orientation_deg: k.orientation_rad.to_degrees(),
                    response: k.response,
                    laplacian_sign: k.laplacian_sign,
                })
                .collect(),
        };
        super::print_stdout(&format!("{}\n", serde_json::to_string(&out)?))?;
    } else {
        let (mut lo, mut hi) = (f32::INFINITY, 0.0f32);
        for k in &features.keypoints {
            lo = lo.min(k.scale);
            hi = hi.max(k.scale);
        }
        let scales = if features.is_empty() {
            String::new()
        } else {
            format!(", scales {lo:.2}–{hi:.2} px")
        };
        super::print_stdout(&format!(
            "{}: {}×{}, {} SURF keypoints{scales}\n",
            args.image.display(),
            frame.width(),
            frame.height(),
            features.len()
        ))?;
    }
    Ok(ExitCode::SUCCESS)
}
