//! Criterion benchmarks of the state, one thread:
//! - `bovw_histogram/50_words`, `bovw_histogram/200_words`: a frame's ~300 descriptors into a
//!   dictionary's histogram (nearest word by exhaustive search, the distance rule, ÷ largest
//!   count), SURF excluded; beside them `bovw_nearest_kdtree/*`, the nearest words by the
//!   vision module's KD-tree over the centroids (exact budget), to justify the exhaustive
//!   search;
//! - `dictionary_build`: k-means++ and Lloyd's iterations on ≈ 20,000 descriptors into 50
//!   words, as 67 images give.
//!
//! The descriptors are SURF's on the committed rendered frames (`snapshots/`), repeated with a
//! small deterministic jitter up to 20,000 (the 67 views of a dictionary build need the
//! renderer; `aibo-nav dictionary --json` reports their timing).

use std::hint::black_box;
use std::path::Path;

use aibo_nav::bovw::{Dictionary, Provenance, StateEncoder};
use aibo_nav::vision::{Features, KdTree, SearchScratch, Surf, SurfParams};
use criterion::{Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn frames_features() -> Vec<Features> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("snapshots");
    let mut files: Vec<_> = std::fs::read_dir(root.join("vision/frames"))
        .into_iter()
        .flatten()
        .chain(std::fs::read_dir(&root).into_iter().flatten())
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.extension().is_some_and(|e| e == "png")
                && p.file_name().is_some_and(|n| {
                    let n = n.to_string_lossy();
                    n.starts_with("forward")
                        || n.starts_with("turn")
                        || n.starts_with("render_robot")
                })
        })
        .collect();
    files.sort();
    let mut surf = Surf::new(SurfParams::default()).unwrap();
    files
        .iter()
        .filter_map(|p| {
            let img = image::open(p).ok()?.into_luma8();
            let frame =
                aibo_nav::robot::GrayFrame::new(img.width(), img.height(), img.into_raw()).ok()?;
            Some(surf.extract(&frame))
        })
        .filter(|f| !f.is_empty())
        .collect()
}

fn provenance() -> Provenance {
    Provenance {
        world: "bench".into(),
        world_hash: String::new(),
        seed: 0,
        images: 67,
        features: 0,
        adapter: String::new(),
        iterations: 0,
    }
}

/// `n` descriptors: the frames' own, then jittered copies.
fn pool(features: &[Features], n: usize) -> Vec<f32> {
    let all: Vec<f32> = features
        .iter()
        .flat_map(|f| f.descriptors.iter().copied())
        .collect();
    let dim = 128;
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut out = Vec::with_capacity(n * dim);
    let rows = all.len() / dim;
    for i in 0..n {
        let row = &all[(i % rows) * dim..(i % rows + 1) * dim];
        if i < rows {
            out.extend_from_slice(row);
        } else {
            out.extend(row.iter().map(|v| v + rng.random_range(-0.01..0.01f32)));
        }
    }
    out
}

fn benches(c: &mut Criterion) {
    let pool_1 = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let features = frames_features();
    assert!(!features.is_empty(), "no committed frames under snapshots/");
    let descriptors = pool(&features, 20_000);
    // A frame with about 300 descriptors.
    let frame = features
        .iter()
        .min_by_key(|f| f.len().abs_diff(300))
        .unwrap()
        .clone();
    for words in [50usize, 200] {
        let d = pool_1.install(|| {
            Dictionary::from_descriptors(&descriptors, 128, words, 0, provenance()).unwrap()
        });
        let tree = KdTree::build(d.centroids(), 128, 1);
        let mut encoder = StateEncoder::new(d, SurfParams::default()).unwrap();
        c.bench_function(
            &format!("bovw_histogram/{words}_words_{}_descriptors", frame.len()),
            |b| b.iter(|| black_box(encoder.histogram(black_box(&frame)))),
        );
        let mut scratch = SearchScratch::default();
        c.bench_function(&format!("bovw_nearest_kdtree/{words}_words"), |b| {
            b.iter(|| {
                let mut s = 0u32;
                for q in frame.descriptors.chunks_exact(128) {
                    let (n, _, _) = tree.knn(q, 1, usize::MAX, &mut scratch);
                    s = s.wrapping_add(n[0].index);
                }
                black_box(s)
            })
        });
    }
    let mut group = c.benchmark_group("dictionary_build");
    group.sample_size(10);
    group.bench_function("20000_descriptors_50_words", |b| {
        b.iter(|| {
            pool_1.install(|| {
                black_box(
                    Dictionary::from_descriptors(black_box(&descriptors), 128, 50, 0, provenance())
                        .unwrap(),
                )
            })
        })
    });
    group.finish();
}

criterion_group!(bovw, benches);
criterion_main!(bovw);
