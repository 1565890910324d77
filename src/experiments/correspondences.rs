//! Table 4.1: exhaustive search against the KD-tree — time per frame pair and the share of
//! correspondences — on frame pairs of a walk down the T-maze's stem and a turn in place, with
//! the precision of the correspondences against the depth readback.
//!
//! Thesis (§4.1): exhaustive search 120.006 ms, 62.1 %; KD-tree (`CvFeatureTree`, 250 leaves,
//! 5 neighbours) 36.535 ms, 59.4 %. The time is the matching of a pair (both directions, the
//! ratio test and the mutual check; SURF excluded; for the KD-tree, building the new frame's
//! trees included), as there. Both match as the vision module does, within the groups of one
//! sign of the Laplacian. The KD-tree runs three times: as shipped (leaves of at most 8
//! descriptors; `vision::kdtree` says why), with leaves of one descriptor, and in the thesis's
//! approximate regime: leaves of one, 250 leaves scanned, one tree over all of a frame's
//! descriptors as `CvFeatureTree` holds them (no sign groups; its truth is the exhaustive
//! search over all descriptors). Each row gives the share of queries whose nearest neighbour
//! is the true one (exhaustive search's over the same descriptors).

use std::time::Instant;

use serde_json::json;

use crate::robot::WalkCommand;
use crate::vision::{
    Correspondence, CorrespondenceParams, DescriptorGroups, Features, KdTreeParams, NearestTwo,
    SearchScratch, Surf, SurfParams, build_group_trees, correspondence_ratio, correspondences,
    nearest_two_both_ways_grouped, nearest_two_both_ways_trees,
};

use super::ground_truth::{PrecisionCounts, match_errors_px, precision_counts};
use super::sim_run::{SimFrame, intrinsics, record, rendering_robot};
use super::{
    ExperimentError, ExperimentOptions, ExperimentReport, load_world, pct, standard_json, table,
};

/// Frames between the two of a walking pair (10 Hz) and of a turning pair.
const WALK_STRIDE: usize = 3;
const TURN_STRIDE: usize = 1;

/// Runs the experiment.
pub fn run(options: &ExperimentOptions) -> Result<ExperimentReport, ExperimentError> {
    let (world, world_dir) = load_world(options)?;
    let pairs_each = if options.smoke {
        2
    } else if options.quick {
        10
    } else {
        50
    };
    let camera = intrinsics(&world);
    // Half the pairs walking down the stem, half turning in place.
    let mut robot = rendering_robot(&world, &world_dir, options.seed)?;
    let warm_up = 20;
    let walk_frames = warm_up + pairs_each * WALK_STRIDE + 1;
    let turn_frames = pairs_each * TURN_STRIDE + 10;
    let frames = record(&mut robot, walk_frames + turn_frames, true, |k| {
        if k < walk_frames {
            WalkCommand::new(1.0, 0.0, 0.0)
        } else {
            WalkCommand::new(0.0, 0.0, 0.5)
        }
    })?;
    let mut pairs: Vec<(usize, usize)> = (0..pairs_each)
        .map(|i| (warm_up + i * WALK_STRIDE, warm_up + (i + 1) * WALK_STRIDE))
        .collect();
    let turn0 = walk_frames + 8;
    pairs.extend((0..pairs_each).map(|i| (turn0 + i * TURN_STRIDE, turn0 + (i + 1) * TURN_STRIDE)));

    let mut surf = Surf::new(SurfParams::default())?;
    let features: Vec<Option<Features>> = (0..frames.len())
        .map(|k| {
            pairs
                .iter()
                .any(|&(a, b)| a == k || b == k)
                .then(|| surf.extract(frames[k].observation.image.as_ref().expect("rendered")))
        })
        .collect();
    let params = CorrespondenceParams::default();
    let kd = KdTreeParams::default();
    let kd1 = KdTreeParams {
        leaf_size: 1,
        ..KdTreeParams::default()
    };
    let mut scratch = SearchScratch::default();
    // The methods: 0 exhaustive, 1 KD-tree as shipped, 2 KD-tree with leaves of one, all
    // within the groups of one sign of the Laplacian (as the vision module matches); 3 the
    // thesis's regime: one tree of leaves of one over all of a frame's descriptors, 250 leaves
    // scanned, against 4, exhaustive search over all of them (its truth).
    let mut stats: [Stats; 5] = Default::default();
    let by_sign = params.same_laplacian_sign;
    for &(a, b) in &pairs {
        let (fa, fb) = (features[a].as_ref().unwrap(), features[b].as_ref().unwrap());
        let dim = fa.descriptor_len;
        let (ga, gb) = (
            DescriptorGroups::new(fa, by_sign),
            DescriptorGroups::new(fb, by_sign),
        );
        let (fla, flb) = (
            DescriptorGroups::new(fa, false),
            DescriptorGroups::new(fb, false),
        );
        let t0 = Instant::now();
        let (ab, ba) = nearest_two_both_ways_grouped(&ga, &gb, dim);
        let exhaustive = correspondences(&ab, &ba, &params);
        let exhaustive_s = t0.elapsed().as_secs_f64();
        let t0 = Instant::now();
        let (flat_ab, flat_ba) = nearest_two_both_ways_grouped(&fla, &flb, dim);
        let flat = correspondences(&flat_ab, &flat_ba, &params);
        let flat_s = t0.elapsed().as_secs_f64();
        let (kab, kdtree, kdtree_s) = kdtree_matching(&ga, &gb, dim, &kd, &params, &mut scratch);
        let (kab1, kdtree1, kdtree1_s) =
            kdtree_matching(&ga, &gb, dim, &kd1, &params, &mut scratch);
        let (kflat, kdflat, kdflat_s) =
            kdtree_matching(&fla, &flb, dim, &kd1, &params, &mut scratch);
        let results = [
            (&exhaustive, exhaustive_s, &ab[..], &ab[..]),
            (&kdtree, kdtree_s, &kab[..], &ab[..]),
            (&kdtree1, kdtree1_s, &kab1[..], &ab[..]),
            (&kdflat, kdflat_s, &kflat[..], &flat_ab[..]),
            (&flat, flat_s, &flat_ab[..], &flat_ab[..]),
        ];
        for (s, (corrs, seconds, found, truth)) in stats.iter_mut().zip(results) {
            s.add(fa, fb, corrs, &frames[a], &frames[b], &camera, seconds);
            s.same += found
                .iter()
                .zip(truth)
                .filter(|(x, y)| x.best == y.best)
                .count();
            s.compared += truth.len();
        }
    }
    let names = [
        "exhaustive (within Laplacian-sign groups)".to_string(),
        format!(
            "KD-tree as shipped (leaves ≤ {}, {} leaves scanned, sign groups)",
            kd.leaf_size, kd.max_leaves
        ),
        format!(
            "KD-tree, leaves of 1, {} leaves scanned, sign groups",
            kd1.max_leaves
        ),
        format!(
            "KD-tree at the thesis's budget: leaves of 1, {} leaves scanned, one tree over all descriptors (CvFeatureTree)",
            kd1.max_leaves
        ),
        "exhaustive over all descriptors (no sign groups)".to_string(),
    ];
    // The thesis's rows, printed before ours of the same method.
    let thesis_rows = [
        (0usize, "thesis, exhaustive", 120.006, 62.1),
        (
            3,
            "thesis, KD-tree (CvFeatureTree, 250 leaves, 5 neighbours)",
            36.535,
            59.4,
        ),
    ];
    let ours = json!({
        "pairs": pairs.len(),
        "walking_pairs": pairs_each,
        "turning_pairs": pairs_each,
        "exhaustive": stats[0].json(),
        "kdtree": stats[1].json(),
        "kdtree_leaf_size": kd.leaf_size,
        "kdtree_max_leaves": kd.max_leaves,
        "kdtree_agrees_with_exhaustive_pct": pct(stats[1].true_nn_share()),
        "kdtree_leaf1": stats[2].json(),
        "kdtree_leaf1_agrees_with_exhaustive_pct": pct(stats[2].true_nn_share()),
        "kdtree_thesis_budget": stats[3].json(),
        "exhaustive_all_descriptors": stats[4].json(),
    });
    let timing = json!({
        "exhaustive_ms_per_pair": stats[0].ms_per_pair(),
        "kdtree_ms_per_pair": stats[1].ms_per_pair(),
        "kdtree_leaf1_ms_per_pair": stats[2].ms_per_pair(),
        "kdtree_thesis_budget_ms_per_pair": stats[3].ms_per_pair(),
        "exhaustive_all_descriptors_ms_per_pair": stats[4].ms_per_pair(),
    });
    let mut rows = Vec::new();
    for (i, name) in names.iter().enumerate() {
        for &(_, label, ms, share) in thesis_rows.iter().filter(|t| t.0 == i) {
            rows.push(vec![
                label.to_string(),
                format!("{ms:.1} ms"),
                format!("{share:.1} %"),
                "–".to_string(),
                "–".to_string(),
                "–".to_string(),
            ]);
        }
        let st = &stats[i];
        rows.push(vec![
            format!("ours, {name}"),
            format!("{:.2} ms", st.ms_per_pair()),
            format!("{:.1} %", pct(st.mean_ratio())),
            super::stats::share_with_interval(st.same, st.compared),
            super::stats::share_with_interval(st.precision.within, st.precision.known),
            super::stats::share_with_interval(
                st.precision.within_best_of_3x3,
                st.precision.known_best_of_3x3,
            ),
        ]);
    }
    let markdown = format!(
        "Table 4.1, correspondences ({} frame pairs: {pairs_each} walking, {pairs_each} turning; \
         true nearest neighbours: the share of queries whose nearest neighbour is exhaustive \
         search's over the same descriptors; precision: within 2 px of where the true motion puts \
         the keypoint lifted with its own pixel's depth, and beside it with the best of the \
         3 × 3 depths about it, an optimistic bound; intervals: 95 % Wilson)\n\n{}",
        pairs.len(),
        table(
            &[
                "method",
                "time per pair",
                "correspondences",
                "true nearest neighbours found",
                "precision (2 px, own depth)",
                "precision (2 px, best of 3 × 3 depths)"
            ],
            &rows
        ),
    );
    let thesis = json!({
        "exhaustive": { "ms_per_pair": 120.006, "correspondence_pct": 62.1 },
        "kdtree": { "ms_per_pair": 36.535, "correspondence_pct": 59.4 },
    });
    let criterion = "at least the thesis's share of correspondences with each method, at a tenth \
                     of its time (≤ 12.0 ms exhaustive, ≤ 3.65 ms KD-tree per pair); precision of \
                     the correspondences against the depth readback, within 2 px (the keypoint's \
                     own depth; the best of the 3 × 3 depths beside it)";
    Ok(ExperimentReport {
        markdown,
        json: standard_json(ours, thesis, criterion, timing),
        files: Vec::new(),
    })
}

/// The KD-tree matching of a pair, as the vision module matches (A's trees were built when A
/// was new: the time builds B's only): A's nearest neighbours in B, the correspondences and the
/// seconds taken.
fn kdtree_matching(
    ga: &DescriptorGroups,
    gb: &DescriptorGroups,
    dim: usize,
    kd: &KdTreeParams,
    params: &CorrespondenceParams,
    scratch: &mut SearchScratch,
) -> (Vec<NearestTwo>, Vec<Correspondence>, f64) {
    let trees_a = build_group_trees(ga, dim, kd.leaf_size);
    let t0 = Instant::now();
    let trees_b = build_group_trees(gb, dim, kd.leaf_size);
    let (ab, ba, _) = nearest_two_both_ways_trees(ga, gb, &trees_a, &trees_b, kd, scratch);
    let corrs = correspondences(&ab, &ba, params);
    (ab, corrs, t0.elapsed().as_secs_f64())
}

/// What one method gave over the pairs.
#[derive(Debug, Default)]
struct Stats {
    pairs: usize,
    /// Queries whose nearest neighbour is the exhaustive search's, of `compared`.
    same: usize,
    compared: usize,
    ratio_sum: f64,
    /// Correct and checked correspondences (own depth, and the best of the 3 × 3).
    precision: PrecisionCounts,
    seconds: f64,
}

impl Stats {
    #[allow(clippy::too_many_arguments)]
    fn add(
        &mut self,
        fa: &Features,
        fb: &Features,
        corrs: &[crate::vision::Correspondence],
        a: &SimFrame,
        b: &SimFrame,
        camera: &crate::vision::CameraIntrinsics,
        seconds: f64,
    ) {
        self.pairs += 1;
        self.ratio_sum += correspondence_ratio(corrs.len(), fa.len(), fb.len());
        let errors = match_errors_px(
            fa,
            fb,
            corrs,
            a.depth_m.as_deref().expect("the run keeps depth"),
            camera,
            &a.world_from_camera,
            &b.world_from_camera,
        );
        self.precision += precision_counts(&errors, 2.0);
        self.seconds += seconds;
    }

    fn mean_ratio(&self) -> f64 {
        self.ratio_sum / self.pairs.max(1) as f64
    }

    fn true_nn_share(&self) -> f64 {
        self.same as f64 / self.compared.max(1) as f64
    }

    fn ms_per_pair(&self) -> f64 {
        1e3 * self.seconds / self.pairs.max(1) as f64
    }

    fn json(&self) -> serde_json::Value {
        let p = &self.precision;
        json!({
            "correspondence_pct": pct(self.mean_ratio()),
            "precision_pct": pct(p.precision()),
            "precision_ci95_pct": super::stats::wilson_pct(p.within, p.known),
            "checked_correspondences": p.known,
            "precision_best_of_3x3_depths_pct": pct(p.precision_best_of_3x3()),
            "precision_best_of_3x3_depths_ci95_pct":
                super::stats::wilson_pct(p.within_best_of_3x3, p.known_best_of_3x3),
            "checked_correspondences_best_of_3x3_depths": p.known_best_of_3x3,
            "true_nearest_neighbour_pct": pct(self.true_nn_share()),
            "true_nearest_neighbour_ci95_pct": super::stats::wilson_pct(self.same, self.compared),
        })
    }
}
