//! `aibo-nav vision A B --motion …`: the vision step of Table 2.2 on one pair of images (A the
//! previous frame, B the current one): SURF, matching, correspondences, and the vanishing point
//! (forward, backward) or the steering angle (turn).
//!
//! The camera is read as the ERS-7's field of view (56.9° × 45.2°) on A's size, principal point
//! at the centre (at 208×160: the default robot camera of CONVENTIONS.md).

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use serde::Serialize;

use crate::robot::{GrayFrame, Observation};
use crate::vision::{
    CameraIntrinsics, Estimate, EstimatorKind, MatcherKind, Motion, PhaseTimings, VisionModule,
    VisionParams,
};

use super::gray_image::load_gray;

/// The motion between A and B.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MotionArg {
    /// Walking forward: vanishing point, vectors based at B.
    Forward,
    /// Walking backward: vanishing point, vectors based at A.
    Backward,
    /// Turning: steering angle.
    Turn,
    /// Matching only.
    None,
}

/// The nearest-neighbour search.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MatcherArg {
    /// Best-bin-first KD-tree, 250 leaves, 5 neighbours (the thesis's).
    Kdtree,
    /// Exhaustive search (the default).
    Exhaustive,
}

/// The heading estimator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum EstimatorArg {
    /// Table 3.1 (intersections, clusters, hypotheses, re-match).
    Thesis,
    /// RANSAC over flow lines with a length-weighted refit.
    Ransac,
}

/// Arguments of `vision`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Image A, the previous frame (any format the `image` crate reads).
    pub a: PathBuf,
    /// Image B, the current frame.
    pub b: PathBuf,
    /// The motion between them.
    #[arg(long, value_enum)]
    pub motion: MotionArg,
    /// The matcher (exhaustive search is exact and faster at a frame's few hundred keypoints).
    #[arg(long, value_enum, default_value = "exhaustive")]
    pub matcher: MatcherArg,
    /// The heading estimator (forward and backward).
    #[arg(long, value_enum, default_value = "thesis")]
    pub estimator: EstimatorArg,
    /// Also list the final pairs [[xa, ya, xb, yb], …] (the correspondences with motion none).
    #[arg(long)]
    pub pairs: bool,
    /// Print one JSON object instead of a summary.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct Point {
    x: f32,
    y: f32,
}

#[derive(Serialize)]
struct SteeringJson {
    angle_deg: f32,
    magnitude_px: f32,
    dx_px: f32,
    dy_px: f32,
}

#[derive(Serialize)]
struct TimingJson {
    surf_ms: f64,
    match_ms: f64,
    refine_ms: f64,
    total_ms: f64,
}

#[derive(Serialize)]
struct VisionJson {
    keypoints: [usize; 2],
    matches: usize,
    correspondences: usize,
    correspondence_ratio: f64,
    inliers: usize,
    vanishing_point: Option<Point>,
    steering: Option<SteeringJson>,
    ex_deg: Option<f32>,
    ey_deg: Option<f32>,
    /// Why the estimator refused the pair, when it did.
    refused: Option<String>,
    timing: TimingJson,
    #[serde(skip_serializing_if = "Option::is_none")]
    pairs: Option<Vec<[f32; 4]>>,
}

fn observation(frame: u32, image: GrayFrame) -> Observation {
    Observation {
        frame,
        timestamp_ms: 0,
        head: Default::default(),
        ir: Default::default(),
        // Level and still: no measured rotation between the two images.
        accel_m_per_s2: [0.0, 0.0, -9.81],
        image: Some(image),
    }
}

/// Runs `vision`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let a = load_gray(&args.a)?;
    let b = load_gray(&args.b)?;
    if (a.width(), a.height()) != (b.width(), b.height()) {
        anyhow::bail!(
            "{}: {}×{} pixels, but {} is {}×{}: a pair must come from one camera",
            args.b.display(),
            b.width(),
            b.height(),
            args.a.display(),
            a.width(),
            a.height()
        );
    }
    let params = VisionParams {
        matcher: match args.matcher {
            MatcherArg::Kdtree => MatcherKind::KdTree,
            MatcherArg::Exhaustive => MatcherKind::Exhaustive,
        },
        estimator: match args.estimator {
            EstimatorArg::Thesis => EstimatorKind::Thesis,
            EstimatorArg::Ransac => EstimatorKind::Ransac,
        },
        camera: CameraIntrinsics::with_ers7_field_of_view(a.width(), a.height()),
        ..Default::default()
    };
    let motion = match args.motion {
        MotionArg::Forward => Motion::Forward,
        MotionArg::Backward => Motion::Backward,
        MotionArg::Turn => Motion::Turn,
        MotionArg::None => Motion::None,
    };
    let started = Instant::now();
    let mut module = VisionModule::new(params)?;
    let first = module.step(&observation(0, a), motion)?;
    let second = module.step(&observation(1, b), motion)?;
    let total_s = started.elapsed().as_secs_f64();
    let timing = PhaseTimings {
        surf_s: first.timing.surf_s + second.timing.surf_s,
        match_s: second.timing.match_s,
        refine_s: second.timing.refine_s,
    };
    let pair = second.pair.expect("the second step has a pair");
    let (fa, fb) = (&first.frame.features, &second.frame.features);
    let (mut vanishing_point, mut steering, mut errors, mut refused) = (None, None, None, None);
    match &second.estimate {
        Estimate::Heading {
            point,
            ex_rad,
            ey_rad,
            ..
        } => {
            vanishing_point = Some(Point {
                x: point[0],
                y: point[1],
            });
            errors = Some((*ex_rad, *ey_rad));
        }
        Estimate::Steering(s) => {
            steering = Some(SteeringJson {
                angle_deg: s.angle_rad.to_degrees(),
                magnitude_px: s.magnitude_px,
                dx_px: s.dx_px,
                dy_px: s.dy_px,
            });
            errors = Some((s.delta_ex_rad, s.delta_ey_rad));
        }
        Estimate::Refused(reason) => refused = Some(reason.to_string()),
        Estimate::NotRequested => {}
    }
    let pairs = args.pairs.then(|| {
        pair.inliers
            .iter()
            .map(|c| {
                let (ka, kb) = (&fa.keypoints[c.a as usize], &fb.keypoints[c.b as usize]);
                [ka.x, ka.y, kb.x, kb.y]
            })
            .collect()
    });
    let out = VisionJson {
        keypoints: pair.keypoints,
        matches: pair.raw_matches,
        correspondences: pair.correspondences.len(),
        correspondence_ratio: pair.correspondence_ratio,
        inliers: pair.inliers.len(),
        vanishing_point,
        steering,
        ex_deg: errors.map(|e| e.0.to_degrees()),
        ey_deg: errors.map(|e| e.1.to_degrees()),
        refused,
        timing: TimingJson {
            surf_ms: timing.surf_s * 1e3,
            match_ms: timing.match_s * 1e3,
            refine_ms: timing.refine_s * 1e3,
            total_ms: total_s * 1e3,
        },
        pairs,
    };
    if args.json {
        super::print_stdout(&format!("{}\n", serde_json::to_string(&out)?))?;
    } else {
        let mut text = format!(
            "{} keypoints in A, {} in B; {} matches, {} correspondences ({:.1} %), {} inliers",
            out.keypoints[0],
            out.keypoints[1],
            out.matches,
            out.correspondences,
            100.0 * out.correspondence_ratio,
            out.inliers
        );
        if let Some(p) = &out.vanishing_point {
            text += &format!("; vanishing point ({:.2}, {:.2}) px", p.x, p.y);
        }
        if let Some(s) = &out.steering {
            text += &format!(
                "; steering {:.1}°, |M| {:.2} px (dx {:+.2}, dy {:+.2})",
                s.angle_deg, s.magnitude_px, s.dx_px, s.dy_px
            );
        }
        if let (Some(ex), Some(ey)) = (out.ex_deg, out.ey_deg) {
            let what = if out.steering.is_some() {
                "Δex, Δey"
            } else {
                "ex, ey"
            };
            text += &format!("; {what} {ex:+.2}°, {ey:+.2}°");
        }
        if let Some(r) = &out.refused {
            text += &format!("; refused: {r}");
        }
        text += &format!("; {:.2} ms\n", out.timing.total_ms);
        super::print_stdout(&text)?;
    }
    Ok(ExitCode::SUCCESS)
}
