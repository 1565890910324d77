//! Criterion benchmarks of the vision module on 208×160 frames (one core).
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

#[path = "../tests/vision_common/mod.rs"]
mod common;

use aibo_nav::vision::{Surf, SurfParams};

fn surf(c: &mut Criterion) {
    let texture = common::texture(208, 160, 3);
    let pixels = texture.to_u8();
    let mut surf = Surf::new(SurfParams::default()).unwrap();
    let n = surf.extract_pixels(208, 160, &pixels).len();
    eprintln!("surf_208x160: {n} keypoints");
    c.bench_function("surf_208x160", |b| {
        b.iter(|| black_box(surf.extract_pixels(208, 160, black_box(&pixels))))
    });
}

criterion_group!(benches, surf);
criterion_main!(benches);
