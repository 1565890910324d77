//! Table 4.4: matching while turning — 125 consecutive frame pairs (30 Hz) of a turn in place,
//! the share of correspondences, and the steering estimate (Table 3.3) against the truth. Match
//! precision: the final inliers against the depth readback, within 2 px (the keypoint's own
//! depth; the best of the 3 × 3 depths about it beside it).
//!
//! Thesis (§4.4): 125 images, 85.7 % correspondences, taken during its turn control (§2.2.2),
//! in which the head first turns to the goal direction and then holds the view while the body
//! turns ("it tries to continue watching the same image"). Two conditions, then:
//!
//! - *head holding the view*, as the thesis's: the head starts panned 60° left and pans right
//!   as the body turns left, by the body's true yaw (so that this experiment measures matching,
//!   not the turn controller); the view hardly turns, but with the head to the side it looks at
//!   the near wall, and the head follows the body with a frame's lag;
//! - *head still*: the view sweeps with the body, about 5 px a frame; here the steering sign
//!   is checked against the true change of the camera's yaw, and the gain Δex ÷ Δyaw reported
//!   (above 1: the camera, 15 cm ahead of the turning axis, moves too, and the near walls shift
//!   further than the rotation alone would shift them).
//!
//! Diagnostics of why ours is below the thesis's 85.7 % (`ours.diagnostics`): the robot
//! standing still (identical frames: the measure's ceiling), standing with the head panning at
//! about the body's turn rate (image motion without the gait), and the holding condition without
//! Lowe's ratio test. Measured at `--quick`, seed 10 000 (25 pairs, head holding the view):
//! 66.7 % in the T-maze, 64.7 % with the gait's bob, sway and roll set to 0 (so not the bob),
//! 68.3 % in the `empty` world (so not the near walls), 100 % standing still, 72.2 % standing
//! with only the head panning (no leg moves; turning with the head still: 72.8 %), 73.2 %
//! without the ratio test. What is lost is the repeatability of SURF's weakest keypoints (threshold 0, every
//! blob kept) under any image motion: the criterion counts them all (correspondences ÷ the
//! smaller keypoint count), and a pair of frames a thirtieth of a second apart with the view
//! held still by the head is not a pair of identical frames.

use std::sync::Arc;

use serde_json::json;

use crate::robot::{HeadCommand, WalkCommand};
use crate::vision::{
    CorrespondenceParams, Estimate, FrameFeatures, Motion, VisionModule, VisionParams,
};

use super::ground_truth::{PrecisionCounts, match_errors_px, precision_counts, yaw_change_rad};
use super::sim_run::{SimFrame, intrinsics, record_with_head, rendering_robot};
use super::{
    ExperimentError, ExperimentOptions, ExperimentReport, load_world, pct, standard_json, table,
};

/// Frames for the head to reach its starting pan (holding condition).
const HEAD_SETTLE: usize = 30;
/// Frames of turning before the first pair (the turn reaches its speed).
const WARM_UP: usize = 10;
/// The turn command (normalised: a quarter of the walk's top turn rate, about 0.5 rad/s).
const TURN: f32 = 0.25;
/// The head's starting pan when it holds the view (radians, left).
const START_PAN_RAD: f32 = 60.0 * std::f32::consts::PI / 180.0;

/// What one condition gave.
struct Condition {
    ratio: f64,
    /// Own depth, and the best of the 3 × 3 depths.
    precision: PrecisionCounts,
    refused: usize,
    right_sign: usize,
    signed: usize,
    gain: f64,
}

/// Runs the experiment.
pub fn run(options: &ExperimentOptions) -> Result<ExperimentReport, ExperimentError> {
    let (world, world_dir) = load_world(options)?;
    let pairs = if options.smoke {
        3
    } else if options.quick {
        25
    } else {
        125
    };
    let camera = intrinsics(&world);
    let mut ms = 0.0;
    let default_params = VisionParams {
        camera,
        ..Default::default()
    };
    // The criterion without Lowe's ratio test (mutual nearest neighbours only).
    let no_ratio_test = VisionParams {
        correspondence: CorrespondenceParams {
            ratio: 1.0,
            ..default_params.correspondence
        },
        ..default_params.clone()
    };

    // The head holds the view: pan to 60° left, then counter the body's yaw while turning left.
    let mut robot = rendering_robot(&world, &world_dir, options.seed)?;
    let first = HEAD_SETTLE + WARM_UP;
    let mut yaw0 = None;
    let holding = record_with_head(&mut robot, first + pairs + 1, true, |k, f| {
        if k < HEAD_SETTLE {
            let head = HeadCommand::from_angles_rad(0.0, START_PAN_RAD, 0.0);
            return (WalkCommand::new(0.0, 0.0, 0.0), Some(head));
        }
        let yaw = f.ground_truth.yaw_rad;
        let turned = crate::sim::wrap_angle(yaw - *yaw0.get_or_insert(yaw)) as f32;
        let head = HeadCommand::from_angles_rad(0.0, START_PAN_RAD - turned, 0.0);
        (WalkCommand::new(0.0, 0.0, TURN), Some(head))
    })?;
    let held = evaluate(&holding[first..], &holding, &default_params, &mut ms)?;
    let held_no_ratio = evaluate(&holding[first..], &holding, &no_ratio_test, &mut ms)?;

    // The head still: the view sweeps with the body.
    let mut robot = rendering_robot(&world, &world_dir, options.seed)?;
    let still = record_with_head(&mut robot, WARM_UP + pairs + 1, true, |_, _| {
        (WalkCommand::new(0.0, 0.0, TURN), None)
    })?;
    let swept = evaluate(&still[WARM_UP..], &still, &default_params, &mut ms)?;

    // The ceiling of the measure: the robot standing, head still (consecutive frames differ
    // by nothing but the renderer's schedule of light and occluders).
    let mut robot = rendering_robot(&world, &world_dir, options.seed)?;
    let standing = record_with_head(&mut robot, pairs + 1, true, |_, _| {
        (WalkCommand::new(0.0, 0.0, 0.0), None)
    })?;
    let standing_c = evaluate(&standing, &standing, &default_params, &mut ms)?;

    // Image motion without the gait: the robot standing, the head panning right at about the
    // rate the body turns (the view sweeps as with the head still, but no leg moves).
    let mut robot = rendering_robot(&world, &world_dir, options.seed)?;
    let rate_rad_per_frame = 0.5 / 30.0;
    let panning = record_with_head(&mut robot, HEAD_SETTLE + pairs + 1, true, |k, _| {
        let pan = if k < HEAD_SETTLE {
            START_PAN_RAD
        } else {
            START_PAN_RAD - rate_rad_per_frame * (k - HEAD_SETTLE) as f32
        };
        let head = HeadCommand::from_angles_rad(0.0, pan, 0.0);
        (WalkCommand::new(0.0, 0.0, 0.0), Some(head))
    })?;
    let panning_c = evaluate(&panning[HEAD_SETTLE..], &panning, &default_params, &mut ms)?;

    let json_of = |c: &Condition| {
        json!({
            "correspondence_pct": pct(c.ratio),
            "inlier_precision_pct": pct(c.precision.precision()),
            "checked_inliers": c.precision.known,
            "inlier_precision_best_of_3x3_depths_pct": pct(c.precision.precision_best_of_3x3()),
            "inlier_precision_best_of_3x3_depths_ci95_pct": super::stats::wilson_pct(
                c.precision.within_best_of_3x3,
                c.precision.known_best_of_3x3
            ),
            "checked_inliers_best_of_3x3_depths": c.precision.known_best_of_3x3,
            "refused_pairs": c.refused,
            "steering_sign_right_pct": pct(c.right_sign as f64 / c.signed.max(1) as f64),
            "steering_sign_right_ci95_pct": super::stats::wilson_pct(c.right_sign, c.signed),
            "inlier_precision_ci95_pct":
                super::stats::wilson_pct(c.precision.within, c.precision.known),
            "median_delta_ex_over_delta_yaw": c.gain,
        })
    };
    let ours = json!({
        "pairs": pairs,
        "turn_command": TURN,
        "correspondence_pct": pct(held.ratio),
        "inlier_precision_pct": pct(held.precision.precision()),
        "inlier_precision_best_of_3x3_depths_pct": pct(held.precision.precision_best_of_3x3()),
        "steering_sign_right_pct": pct(swept.right_sign as f64 / swept.signed.max(1) as f64),
        "head_holding_the_view": json_of(&held),
        "head_still": json_of(&swept),
        "diagnostics": {
            "head_holding_the_view_without_ratio_test": json_of(&held_no_ratio),
            "standing_still": json_of(&standing_c),
            "standing_head_panning": json_of(&panning_c),
        },
    });
    let rows = vec![
        vec![
            "thesis (head holding the view)".to_string(),
            "125".to_string(),
            "85.7 %".to_string(),
            "–".to_string(),
            "–".to_string(),
            "–".to_string(),
        ],
        vec![
            "ours, head holding the view".to_string(),
            pairs.to_string(),
            format!("{:.1} %", pct(held.ratio)),
            "–".to_string(),
            format!("{:.1} %", pct(held.precision.precision())),
            format!("{:.1} %", pct(held.precision.precision_best_of_3x3())),
        ],
        vec![
            "ours, head still".to_string(),
            pairs.to_string(),
            format!("{:.1} %", pct(swept.ratio)),
            format!(
                "{:.1} % right, Δex/Δyaw {:.2}",
                pct(swept.right_sign as f64 / swept.signed.max(1) as f64),
                swept.gain
            ),
            format!("{:.1} %", pct(swept.precision.precision())),
            format!("{:.1} %", pct(swept.precision.precision_best_of_3x3())),
        ],
        vec![
            "diagnostic: robot standing still (the measure's ceiling here)".to_string(),
            pairs.to_string(),
            format!("{:.1} %", pct(standing_c.ratio)),
            "–".to_string(),
            format!("{:.1} %", pct(standing_c.precision.precision())),
            format!("{:.1} %", pct(standing_c.precision.precision_best_of_3x3())),
        ],
        vec![
            "diagnostic: robot standing, head panning (image motion, no gait)".to_string(),
            pairs.to_string(),
            format!("{:.1} %", pct(panning_c.ratio)),
            "–".to_string(),
            format!("{:.1} %", pct(panning_c.precision.precision())),
            format!("{:.1} %", pct(panning_c.precision.precision_best_of_3x3())),
        ],
        vec![
            "diagnostic: head holding the view, no ratio test (mutual only)".to_string(),
            pairs.to_string(),
            format!("{:.1} %", pct(held_no_ratio.ratio)),
            "–".to_string(),
            format!("{:.1} %", pct(held_no_ratio.precision.precision())),
            format!(
                "{:.1} %",
                pct(held_no_ratio.precision.precision_best_of_3x3())
            ),
        ],
    ];
    let markdown = format!(
        "Table 4.4, matching while turning in place (consecutive frames, 30 Hz; body turning at \
         {TURN} of the walk's top rate; inlier precision with the keypoint's own depth, and \
         beside it with the best of the 3 × 3 depths about it, an optimistic bound)\n\n{}",
        table(
            &[
                "",
                "pairs",
                "correspondences",
                "steering sign",
                "inlier precision (2 px, own depth)",
                "inlier precision (2 px, best of 3 × 3 depths)"
            ],
            &rows
        )
    );
    let thesis = json!({ "pairs": 125, "correspondence_pct": 85.7 });
    let criterion = "at least the thesis's share of correspondences (85.7 %) under its condition \
                     (the head holding the view); the steering sign always right; inlier \
                     precision within 2 px";
    let timing = json!({ "module_ms_per_pair": ms / (5 * pairs) as f64 });
    Ok(ExperimentReport {
        markdown,
        json: standard_json(ours, thesis, criterion, timing),
        files: Vec::new(),
    })
}

/// Runs the module on consecutive `frames` (a slice of `all`, whose indices are frame numbers).
fn evaluate(
    frames: &[SimFrame],
    all: &[SimFrame],
    params: &VisionParams,
    ms: &mut f64,
) -> Result<Condition, ExperimentError> {
    let camera = &params.camera;
    let mut module = VisionModule::new(params.clone())?;
    let mut previous: Option<Arc<FrameFeatures>> = None;
    let (mut ratio_sum, mut pairs) = (0.0f64, 0usize);
    let mut precision = PrecisionCounts::default();
    let (mut right_sign, mut signed, mut refused) = (0usize, 0usize, 0usize);
    let mut gains = Vec::new();
    for f in frames {
        let step = module.step(&f.observation, Motion::Turn)?;
        *ms += 1e3 * step.timing.total_s();
        if let (Some(pair), Some(fa)) = (&step.pair, &previous) {
            let a = &all[pair.frame_a as usize];
            pairs += 1;
            ratio_sum += pair.correspondence_ratio;
            let errors = match_errors_px(
                &fa.features,
                &step.frame.features,
                &pair.inliers,
                a.depth_m.as_deref().expect("the run keeps depth"),
                camera,
                &a.world_from_camera,
                &f.world_from_camera,
            );
            precision += precision_counts(&errors, 2.0);
            let dyaw = yaw_change_rad(&a.world_from_camera, &f.world_from_camera);
            match &step.estimate {
                Estimate::Steering(s) => {
                    // The sign is judged where the camera turns by a fifth of a degree or more.
                    if dyaw.abs() > 0.2f64.to_radians() {
                        signed += 1;
                        if (s.delta_ex_rad > 0.0) == (dyaw > 0.0) {
                            right_sign += 1;
                        }
                        gains.push(f64::from(s.delta_ex_rad) / dyaw);
                    }
                }
                _ => refused += 1,
            }
        }
        previous = Some(step.frame.clone());
    }
    Ok(Condition {
        ratio: ratio_sum / pairs.max(1) as f64,
        precision,
        refused,
        right_sign,
        signed,
        gain: super::stats::median(&gains).unwrap_or(f64::NAN),
    })
}
