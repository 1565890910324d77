//! Criterion benchmarks of the vision module on a 208×160 frame pair, one thread:
//! `surf_208x160` (SURF of one frame), `match_kdtree` and `match_exhaustive` (the matching of a
//! pair, both directions, within the groups of one sign of the Laplacian as the module matches,
//! ratio test and mutual check; the KD-tree's time includes building the new frame's trees;
//! `match_kdtree_leaf1` is the tree with leaves of one descriptor, as `CvFeatureTree`'s),
//! `vanishing_point` (Table 3.1 from the correspondences) and `vision_step` (the whole Table 2.2
//! step: SURF of the new frame, its tree, matching, the vanishing point).
//!
//! The pair is the first two frames of the committed rendered sequence (`snapshots/vision/frames/`:
//! a walk down the T-maze's stem, 3 camera frames apart), or, where it is missing, a synthetic
//! texture and its 3 % zoom.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};

#[path = "../tests/vision_common/mod.rs"]
mod common;

use aibo_nav::robot::GrayFrame;
use aibo_nav::vision::{
    CorrespondenceParams, DescriptorGroups, KdTreeParams, Motion, PhaseTimings, SearchScratch,
    Surf, SurfParams, VanishingPointParams, VisionModule, VisionParams, WalkDirection,
    build_group_trees, correspondences, estimate_vanishing_point, nearest_two_both_ways_grouped,
    nearest_two_both_ways_trees,
};

/// The benchmark pair (A, B) and where it came from.
fn frame_pair() -> (GrayFrame, GrayFrame, &'static str) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("snapshots/vision/frames");
    let load = |name: &str| -> Option<GrayFrame> {
        let img = image::open(dir.join(name)).ok()?.into_luma8();
        GrayFrame::new(img.width(), img.height(), img.into_raw()).ok()
    };
    if let (Some(a), Some(b)) = (load("forward_000.png"), load("forward_001.png")) {
        return (a, b, "rendered T-maze frames");
    }
    let drawing = common::texture_scaled(248, 200, 3, 2);
    let a = common::render(
        &drawing,
        2,
        common::Affine::shift(-20.0, -20.0),
        208,
        160,
        1.0,
        0.0,
    );
    let z = common::Affine::zoom_about(1.03, 110.0, 75.0);
    let zoomed = common::Affine {
        a: z.a,
        t: [1.03 * -20.0 + z.t[0], 1.03 * -20.0 + z.t[1]],
    };
    let b = common::render(&drawing, 2, zoomed, 208, 160, 1.0, 0.0);
    let frame = |i: &common::Image| GrayFrame::new(208, 160, i.to_u8()).unwrap();
    (frame(&a), frame(&b), "synthetic texture")
}

fn benches(c: &mut Criterion) {
    let (a, b, source) = frame_pair();
    let mut surf = Surf::new(SurfParams::default()).unwrap();
    let fa = surf.extract(&a);
    let fb = surf.extract(&b);
    let dim = fa.descriptor_len;
    eprintln!(
        "vision benches on {source}: {} and {} keypoints",
        fa.len(),
        fb.len()
    );

    c.bench_function("surf_208x160", |bench| {
        bench.iter(|| black_box(surf.extract(black_box(&b))))
    });

    // As the vision module matches: within the groups of one sign of the Laplacian.
    let params = CorrespondenceParams::default();
    let (ga, gb) = (
        DescriptorGroups::new(&fa, true),
        DescriptorGroups::new(&fb, true),
    );
    let mut scratch = SearchScratch::default();
    for (name, leaf_size) in [
        ("match_kdtree", KdTreeParams::default().leaf_size),
        ("match_kdtree_leaf1", 1),
    ] {
        let kd = KdTreeParams {
            leaf_size,
            ..Default::default()
        };
        let trees_a = build_group_trees(&ga, dim, kd.leaf_size);
        c.bench_function(name, |bench| {
            bench.iter(|| {
                let trees_b = build_group_trees(&gb, dim, kd.leaf_size);
                let (ab, ba, _) =
                    nearest_two_both_ways_trees(&ga, &gb, &trees_a, &trees_b, &kd, &mut scratch);
                black_box(correspondences(&ab, &ba, &params))
            })
        });
    }
    c.bench_function("match_exhaustive", |bench| {
        bench.iter(|| {
            let (ab, ba) = nearest_two_both_ways_grouped(&ga, &gb, dim);
            black_box(correspondences(&ab, &ba, &params))
        })
    });

    let (ab, ba) = nearest_two_both_ways_grouped(&ga, &gb, dim);
    let corrs = correspondences(&ab, &ba, &params);
    let vp = VanishingPointParams::default();
    c.bench_function("vanishing_point", |bench| {
        bench.iter(|| {
            black_box(estimate_vanishing_point(
                &fa,
                &fb,
                &corrs,
                WalkDirection::Forward,
                &params,
                &vp,
            ))
        })
    });

    let mut module = VisionModule::new(VisionParams::default()).unwrap();
    let identity = nalgebra::Rotation3::identity();
    let frame_a = module.extract(0, &a, identity);
    c.bench_function("vision_step", |bench| {
        bench.iter(|| {
            let frame_b = module.extract(1, black_box(&b), identity);
            let mut timing = PhaseTimings::default();
            black_box(module.compare(&frame_a, &frame_b, Motion::Forward, &mut timing))
        })
    });
}

criterion_group!(vision, benches);
criterion_main!(vision);
