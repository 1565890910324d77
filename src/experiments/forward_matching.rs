//! Table 4.2: matching while walking forward — 80 frame pairs down the T-maze's stem (10 Hz),
//! the share of correspondences, and how often the vanishing point is right: within 3° of the
//! true heading (the horizontal direction of the camera's displacement over the estimator's
//! window, in its first frame). The thesis checked its vanishing points against SIFT flow
//! (73 of 80 concordant, 91.2 %); here the truth is the simulator's.
//!
//! Three estimates per pair: the thesis's vanishing point of the pair alone (Table 3.1), its
//! average over the last h pairs (Table 2.2, what the controller uses), and the derotated RANSAC
//! focus over its baseline of one gait period. Match precision: the final inliers of each pair
//! against the depth readback, within 2 px (the keypoint's own depth; the best of the 3 × 3
//! depths about it beside it, `ground_truth::MatchError`).

use std::collections::VecDeque;
use std::sync::Arc;

use serde_json::json;

use crate::robot::WalkCommand;
use crate::vision::{Estimate, EstimatorKind, FrameFeatures, Motion, VisionModule, VisionParams};

use super::ground_truth::{PrecisionCounts, match_errors_px, precision_counts, true_heading_rad};
use super::sim_run::{intrinsics, record, rendering_robot};
use super::{
    ExperimentError, ExperimentOptions, ExperimentReport, load_world, pct, standard_json, table,
};

/// Frames between the two of a pair (10 Hz, about the thesis's processing rate).
const STRIDE: usize = 3;
/// Frames before the first pair (the walk reaches its speed).
const WARM_UP: usize = 30;
/// "Right" is within this of the truth.
const TOLERANCE_DEG: f64 = 3.0;

/// Runs the experiment.
pub fn run(options: &ExperimentOptions) -> Result<ExperimentReport, ExperimentError> {
    let (world, world_dir) = load_world(options)?;
    let pairs = if options.smoke {
        3
    } else if options.quick {
        20
    } else {
        80
    };
    let camera = intrinsics(&world);
    let mut robot = rendering_robot(&world, &world_dir, options.seed)?;
    // The RANSAC estimator's first baseline needs its frames before the first pair.
    let baseline = VisionParams::default().ransac.baseline_frames;
    let first = WARM_UP + baseline;
    let frames = record(&mut robot, first + pairs * STRIDE + 1, true, |_| {
        WalkCommand::new(1.0, 0.0, 0.0)
    })?;

    let params = VisionParams {
        camera,
        ..Default::default()
    };
    let h = params.vanishing_point.history_len;
    let mut thesis = VisionModule::new(params.clone())?;
    let mut ransac = VisionModule::new(VisionParams {
        estimator: EstimatorKind::Ransac,
        ..params.clone()
    })?;
    // The thesis's module compares each of its frames with the one before.
    let mut previous: Option<Arc<FrameFeatures>> = None;
    let mut pair_starts: VecDeque<usize> = VecDeque::new();
    let (mut ratio_sum, mut refused) = (0.0f64, 0usize);
    let mut precision = PrecisionCounts::default();
    let mut errors_deg: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    let mut ransac_refused = 0usize;
    let mut ms = 0.0f64;
    // The RANSAC module sees every frame from WARM_UP (its baseline is in frames); the thesis's
    // module every STRIDE-th frame from `first − STRIDE`.
    for k in WARM_UP..frames.len() {
        let f = &frames[k];
        let step = ransac.step(&f.observation, Motion::Forward)?;
        if k >= first && (k - first).is_multiple_of(STRIDE) {
            if let (Estimate::Heading { ex_rad, .. }, Some(pair)) = (&step.estimate, &step.pair) {
                let truth = true_heading_rad(
                    &frames[pair.frame_a as usize].world_from_camera,
                    &f.world_from_camera,
                );
                errors_deg[2].push((f64::from(*ex_rad) - truth).abs().to_degrees());
            } else {
                ransac_refused += 1;
            }
        }
        if k + STRIDE < first || !(k + STRIDE - first).is_multiple_of(STRIDE) {
            continue;
        }
        let step = thesis.step(&f.observation, Motion::Forward)?;
        ms += 1e3 * step.timing.total_s();
        pair_starts.push_back(k);
        let fa = previous.replace(step.frame.clone());
        let (Some(pair), Some(fa)) = (&step.pair, fa) else {
            continue;
        };
        debug_assert_eq!(pair.frame_a, fa.frame);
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
        precision += precision_counts(&errors, 2.0);
        match &step.estimate {
            Estimate::Heading { point, ex_rad, .. } => {
                let truth = true_heading_rad(&frames[a].world_from_camera, &f.world_from_camera);
                errors_deg[0].push(
                    (f64::from(camera.ex_rad(point[0])) - truth)
                        .abs()
                        .to_degrees(),
                );
                // The average spans the last h pairs: from the first frame of the oldest.
                let back = h.min(pair_starts.len() - 1);
                let start = pair_starts[pair_starts.len() - 1 - back];
                let truth =
                    true_heading_rad(&frames[start].world_from_camera, &f.world_from_camera);
                errors_deg[1].push((f64::from(*ex_rad) - truth).abs().to_degrees());
            }
            _ => refused += 1,
        }
        while pair_starts.len() > h + 1 {
            pair_starts.pop_front();
        }
    }
    // A refused pair counts as a wrong one: the share is of all pairs.
    let right = |e: &[f64]| e.iter().filter(|&&x| x <= TOLERANCE_DEG).count();
    let within = |e: &[f64], n: usize| right(e) as f64 / n.max(1) as f64;
    let median = |e: &[f64]| super::stats::median(e).unwrap_or(f64::NAN);
    let names = [
        "thesis's vanishing point, per pair (Table 3.1, this pair alone)",
        "thesis's vanishing point, averaged over the last h pairs (Table 2.2, what the controller steers by)",
        "RANSAC focus of expansion, derotated (baseline of one gait period)",
    ];
    let keys = ["per_pair", "averaged_over_h", "ransac"];
    // Pairs judged: the thesis's module's pairs, or the RANSAC module's evaluations (it sees
    // every frame, so its count may differ by one), refusals included.
    let judged = [pairs, pairs, errors_deg[2].len() + ransac_refused];
    let estimates: Vec<_> = (0..3)
        .map(|i| {
            json!({
                "estimator": names[i],
                "key": keys[i],
                "within_3_deg": right(&errors_deg[i]),
                "judged_pairs": judged[i],
                "within_3_deg_pct": pct(within(&errors_deg[i], judged[i])),
                "within_3_deg_ci95_pct": super::stats::wilson_pct(right(&errors_deg[i]), judged[i]),
                "median_error_deg": median(&errors_deg[i]),
            })
        })
        .collect();
    let ours = json!({
        "pairs": pairs,
        "correspondence_pct": pct(ratio_sum / pairs as f64),
        "inlier_precision_pct": pct(precision.precision()),
        "inlier_precision_ci95_pct": super::stats::wilson_pct(precision.within, precision.known),
        "checked_inliers": precision.known,
        "inlier_precision_best_of_3x3_depths_pct": pct(precision.precision_best_of_3x3()),
        "inlier_precision_best_of_3x3_depths_ci95_pct": super::stats::wilson_pct(
            precision.within_best_of_3x3,
            precision.known_best_of_3x3
        ),
        "checked_inliers_best_of_3x3_depths": precision.known_best_of_3x3,
        "refused_pairs": refused,
        "ransac_refused_pairs": ransac_refused,
        "history_len": h,
        "ransac_baseline_frames": baseline,
        "estimates": estimates,
    });
    let mut rows = vec![vec![
        "thesis: vanishing point against SIFT flow (per pair)".to_string(),
        "80".to_string(),
        "59.8 %".to_string(),
        format!(
            "{} (73 of 80 concordant with SIFT flow)",
            super::stats::share_with_interval(73, 80)
        ),
        "–".to_string(),
        "–".to_string(),
    ]];
    for i in 0..3 {
        rows.push(vec![
            format!("ours: {}", names[i]),
            pairs.to_string(),
            format!("{:.1} %", pct(ratio_sum / pairs as f64)),
            format!(
                "{} (median error {:.2}°)",
                super::stats::share_with_interval(right(&errors_deg[i]), judged[i]),
                median(&errors_deg[i])
            ),
            super::stats::share_with_interval(precision.within, precision.known),
            super::stats::share_with_interval(
                precision.within_best_of_3x3,
                precision.known_best_of_3x3,
            ),
        ]);
    }
    let markdown = format!(
        "Table 4.2, matching while walking forward (pairs {STRIDE} frames apart, 10 Hz; per-pair \
         and averaged vanishing points in separate rows; a refused pair counts as wrong; inlier \
         precision with the keypoint's own depth, and beside it with the best of the 3 × 3 depths \
         about it, an optimistic bound; intervals: 95 % Wilson)\n\n{}",
        table(
            &[
                "",
                "pairs",
                "correspondences",
                "vanishing points within 3° of the truth",
                "inlier precision (2 px, own depth)",
                "inlier precision (2 px, best of 3 × 3 depths)"
            ],
            &rows
        )
    );
    let thesis = json!({
        "pairs": 80,
        "correspondence_pct": 59.8,
        "sift_flow_concordances": 73,
        "sift_flow_concordance_pct": 91.2,
    });
    let criterion = "at least the thesis's share of correspondences (59.8 %), and vanishing \
                     points right (within 3° of the true heading over the estimator's window) at \
                     least as often as the thesis's were concordant with SIFT flow (91.2 %)";
    let timing = json!({ "thesis_module_ms_per_pair": ms / pairs as f64 });
    Ok(ExperimentReport {
        markdown,
        json: standard_json(ours, thesis, criterion, timing),
        files: Vec::new(),
    })
}
