//! Table 4.4: matching while turning — 125 frame pairs of a turn in place (30 Hz), the share of
//! correspondences, and the steering estimate (Table 3.3) against the truth: its sign against
//! the true change of the camera's yaw, and the ratio of Δex to it. Match precision: the final
//! inliers against the depth readback, within 2 px.
//!
//! Thesis (§4.4): 125 images, 85.7 % correspondences.
//!
//! Turning in place moves the camera too (it sits 15 cm ahead of the turning axis), so the
//! nearby walls shift further than the rotation alone would shift them: Δex ÷ Δyaw exceeds 1.

use std::sync::Arc;

use serde_json::json;

use crate::robot::WalkCommand;
use crate::vision::{Estimate, FrameFeatures, Motion, VisionModule, VisionParams};

use super::ground_truth::{match_errors_px, precision, yaw_change_rad};
use super::sim_run::{intrinsics, record, rendering_robot};
use super::{ExperimentError, ExperimentOptions, ExperimentReport, load_world, pct, table};

/// Frames before the first pair (the turn reaches its speed).
const WARM_UP: usize = 10;
/// The turn command (normalised: a quarter of the walk's top turn rate, about 0.5 rad/s, so
/// that the view moves some 5 px a frame: the thesis's robot turned with its head holding the
/// view, whose image moved little between frames).
const TURN: f32 = 0.25;

/// Runs the experiment.
pub fn run(options: &ExperimentOptions) -> Result<ExperimentReport, ExperimentError> {
    let (world, world_dir) = load_world(options)?;
    let pairs = if options.quick { 25 } else { 125 };
    let camera = intrinsics(&world);
    let mut robot = rendering_robot(&world, &world_dir, options.seed)?;
    let frames = record(&mut robot, WARM_UP + pairs + 1, true, |_| {
        WalkCommand::new(0.0, 0.0, TURN)
    })?;
    let mut module = VisionModule::new(VisionParams {
        camera,
        ..Default::default()
    })?;
    let mut previous: Option<Arc<FrameFeatures>> = None;
    let (mut ratio_sum, mut correct, mut known) = (0.0f64, 0usize, 0usize);
    let (mut right_sign, mut refused) = (0usize, 0usize);
    let mut gains = Vec::new();
    let mut ms = 0.0;
    for k in WARM_UP..frames.len() {
        let f = &frames[k];
        let step = module.step(&f.observation, Motion::Turn)?;
        ms += 1e3 * step.timing.total_s();
        if let (Some(pair), Some(fa)) = (&step.pair, &previous) {
            let a = pair.frame_a as usize;
            ratio_sum += pair.correspondence_ratio;
            let errors = match_errors_px(
                &fa.features,
                &step.frame.features,
                &pair.inliers,
                frames[a].depth_m.as_deref().expect("the run keeps depth"),
                &camera,
                &frames[a].world_from_camera,
                &f.world_from_camera,
            );
            let (p, n) = precision(&errors, 2.0);
            correct += (p * n as f64).round() as usize;
            known += n;
            let dyaw = yaw_change_rad(&frames[a].world_from_camera, &f.world_from_camera);
            match &step.estimate {
                Estimate::Steering(s) => {
                    if (s.delta_ex_rad > 0.0) == (dyaw > 0.0) {
                        right_sign += 1;
                    }
                    if dyaw.abs() > 1e-3 {
                        gains.push(f64::from(s.delta_ex_rad) / dyaw);
                    }
                }
                _ => refused += 1,
            }
        }
        previous = Some(step.frame.clone());
    }
    gains.sort_by(|a, b| a.total_cmp(b));
    let gain = if gains.is_empty() {
        f64::NAN
    } else {
        gains[gains.len() / 2]
    };
    let ratio = ratio_sum / pairs as f64;
    let prec = correct as f64 / known.max(1) as f64;
    let ours = json!({
        "pairs": pairs,
        "correspondence_pct": pct(ratio),
        "inlier_precision_pct": pct(prec),
        "checked_inliers": known,
        "refused_pairs": refused,
        "steering_sign_right_pct": pct(right_sign as f64 / pairs as f64),
        "median_delta_ex_over_delta_yaw": gain,
        "turn_command": TURN,
    });
    let rows = vec![
        vec![
            "thesis".to_string(),
            "125".to_string(),
            "85.7 %".to_string(),
            "–".to_string(),
            "–".to_string(),
        ],
        vec![
            "ours".to_string(),
            pairs.to_string(),
            format!("{:.1} %", pct(ratio)),
            format!(
                "{:.1} % right, Δex/Δyaw {gain:.2}",
                pct(right_sign as f64 / pairs as f64)
            ),
            format!("{:.1} %", pct(prec)),
        ],
    ];
    let markdown = format!(
        "Table 4.4, matching while turning in place (consecutive frames, 30 Hz)\n\n{}",
        table(
            &[
                "",
                "pairs",
                "correspondences",
                "steering sign",
                "inlier precision (2 px)"
            ],
            &rows
        )
    );
    Ok(ExperimentReport {
        markdown,
        ours,
        thesis: json!({ "pairs": 125, "correspondence_pct": 85.7 }),
        criterion: "at least the thesis's share of correspondences (85.7 %), the steering sign \
                    always right, inlier precision within 2 px"
            .to_string(),
        timing: json!({ "module_ms_per_pair": ms / pairs as f64 }),
    })
}
