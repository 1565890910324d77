//! Guards the best-bin-first KD-tree against exhaustive search on SURF descriptors: on single
//! frames (≤ 500 descriptors) it finds the same nearest neighbour for ≥ 90 % of the queries at
//! the thesis's 250 leaves, with the default leaves (at most 8 descriptors) and with leaves of
//! one as `CvFeatureTree`'s; on ≥ 5,000 descriptors pooled from many frames, in a tree of single
//! descriptors (so 250 leaves are 5 % of it) and in one of the default leaves (250 of some
//! 1,000), a counter shows that no query scans more leaves than its budget and that the budget
//! binds, and the agreement there is reported.

#[path = "vision_common/mod.rs"]
mod common;

use aibo_nav::vision::{
    Features, KdTree, KdTreeParams, SearchScratch, Surf, SurfParams, nearest_two,
};
use common::Affine;

fn frame_features(seed: u64, map: Affine) -> Features {
    let drawing = common::texture_scaled(248, 200, seed, 2);
    let view = Affine {
        a: map.a,
        t: [map.t[0] - 20.0, map.t[1] - 20.0],
    };
    let img = common::render(&drawing, 2, view, 208, 160, 1.0, 0.0);
    Surf::new(SurfParams::default())
        .unwrap()
        .extract_pixels(208, 160, &img.to_u8())
}

fn agreement(
    tree: &KdTree,
    train: &Features,
    queries: &Features,
    params: &KdTreeParams,
) -> (f64, usize) {
    let mut scratch = SearchScratch::default();
    let (approx, stats) = tree.nearest_two_all(&queries.descriptors, params, &mut scratch);
    let exact = nearest_two(
        &queries.descriptors,
        &train.descriptors,
        train.descriptor_len,
    );
    let same = approx
        .iter()
        .zip(&exact)
        .filter(|(a, e)| a.best == e.best)
        .count();
    assert_eq!(stats.queries, queries.len());
    (
        same as f64 / queries.len().max(1) as f64,
        stats.max_leaves_per_query,
    )
}

#[test]
fn on_single_frames_the_tree_agrees_with_exhaustive_search() {
    for seed in [1u64, 2, 3] {
        let a = frame_features(seed, Affine::identity());
        let b = frame_features(seed, Affine::rotate_zoom_about(0.05, 1.03, 100.0, 80.0));
        assert!(a.len() <= 500 && b.len() <= 500);
        for leaf_size in [KdTreeParams::default().leaf_size, 1] {
            let params = KdTreeParams {
                leaf_size,
                ..Default::default()
            };
            let tree = KdTree::build(&a.descriptors, a.descriptor_len, params.leaf_size);
            let (share, most) = agreement(&tree, &a, &b, &params);
            println!(
                "frame {seed}: {} train, {} queries, {} leaves of at most {leaf_size}: \
                 {:.1} % agree, at most {most} leaves",
                a.len(),
                b.len(),
                tree.leaf_count(),
                100.0 * share
            );
            assert!(share >= 0.9, "frame {seed}, leaf size {leaf_size}: {share}");
            assert!(most <= params.max_leaves);
        }
    }
}

#[test]
fn on_pooled_descriptors_the_leaf_budget_holds() {
    let mut pooled = Features::default();
    let mut seed = 10;
    while pooled.len() < 5_000 {
        let f = frame_features(seed, Affine::identity());
        pooled.descriptor_len = f.descriptor_len;
        pooled.keypoints.extend_from_slice(&f.keypoints);
        pooled.descriptors.extend_from_slice(&f.descriptors);
        seed += 1;
    }
    let queries = frame_features(1000, Affine::identity());
    // Leaves of one descriptor, as `CvFeatureTree`'s; then the default leaves, reported.
    for leaf_size in [1, KdTreeParams::default().leaf_size] {
        let params = KdTreeParams {
            leaf_size,
            ..Default::default()
        };
        let tree = KdTree::build(&pooled.descriptors, pooled.descriptor_len, params.leaf_size);
        assert!(tree.leaf_count() >= 5_000 / leaf_size);
        let (share, most) = agreement(&tree, &pooled, &queries, &params);
        println!(
            "{} pooled descriptors from {} frames, {} leaves of at most {leaf_size}, budget {}: \
             at most {most} leaves per query, {:.1} % agree with exhaustive search",
            pooled.len(),
            seed - 10,
            tree.leaf_count(),
            params.max_leaves,
            100.0 * share
        );
        assert!(most <= params.max_leaves, "a query scanned {most} leaves");
        // The budget binds: some query had to stop at it.
        assert_eq!(most, params.max_leaves);
    }
}
