//! Guards SURF's invariance: under a rotation by 30°, a scaling by 0.7 and a brightness change
//! (each alone, and all three together), keypoints are found again (repeatability ≥ 60 %:
//! within 1.5 px and 30 % of the mapped scale) and their descriptors match (matching score
//! ≥ 50 %: mutual nearest neighbours that are such a repeated pair).
//!
//! Both scores divide by the keypoints of the image with fewer inside the region both images
//! show (Mikolajczyk & Schmid 2005). The images are a texture of anisotropic Gaussian blobs (the
//! structure SURF's Hessian detects), rendered anti-aliased from a 4× larger drawing, so that
//! the zoom-out does not alias.

#[path = "vision_common/mod.rs"]
mod common;

use aibo_nav::vision::{Features, Surf, SurfParams, nearest_two_both_ways};
use common::{Affine, Image};

const FACTOR: usize = 4;

struct Scores {
    repeatability: f64,
    matching_score: f64,
    common_a: usize,
    common_b: usize,
}

fn inside(x: f32, y: f32, w: usize, h: usize, margin: f32) -> bool {
    x >= margin && y >= margin && x <= w as f32 - margin && y <= h as f32 - margin
}

/// Scores of B = map(A).
fn scores(a: &Features, b: &Features, map: Affine, w: usize, h: usize) -> Scores {
    let inv = map.inverse();
    let zoom = map.scale();
    let margin = 8.0;
    let in_a: Vec<usize> = (0..a.len())
        .filter(|&i| {
            let k = &a.keypoints[i];
            let (u, v) = map.apply(k.x, k.y);
            inside(u, v, w, h, margin)
        })
        .collect();
    let in_b: Vec<usize> = (0..b.len())
        .filter(|&j| {
            let k = &b.keypoints[j];
            let (u, v) = inv.apply(k.x, k.y);
            inside(u, v, w, h, margin)
        })
        .collect();
    let repeated = |i: usize, j: usize| {
        let (ka, kb) = (&a.keypoints[i], &b.keypoints[j]);
        let (u, v) = map.apply(ka.x, ka.y);
        (kb.x - u).hypot(kb.y - v) <= 1.5 && (kb.scale / (ka.scale * zoom) - 1.0).abs() <= 0.3
    };
    let found = in_a
        .iter()
        .filter(|&&i| in_b.iter().any(|&j| repeated(i, j)))
        .count();
    let (ab, ba) = nearest_two_both_ways(&a.descriptors, &b.descriptors, a.descriptor_len);
    let correct = in_a
        .iter()
        .filter(|&&i| {
            let j = ab[i].best as usize;
            ba[j].best as usize == i && repeated(i, j)
        })
        .count();
    let fewer = in_a.len().min(in_b.len()).max(1) as f64;
    Scores {
        repeatability: found as f64 / fewer,
        matching_score: correct as f64 / fewer,
        common_a: in_a.len(),
        common_b: in_b.len(),
    }
}

fn check(name: &str, drawing: &Image, map: Affine, gain: f32, offset: f32) -> bool {
    let (w, h) = (drawing.width / FACTOR, drawing.height / FACTOR);
    let a_img = common::render(drawing, FACTOR, Affine::identity(), w, h, 1.0, 0.0);
    let b_img = common::render(drawing, FACTOR, map, w, h, gain, offset);
    let mut surf = Surf::new(SurfParams::default()).unwrap();
    let fa = surf.extract_pixels(w, h, &a_img.to_u8());
    let fb = surf.extract_pixels(w, h, &b_img.to_u8());
    let s = scores(&fa, &fb, map, w, h);
    println!(
        "{name}: repeatability {:.1} %, matching score {:.1} % ({} and {} keypoints in the common \
         region)",
        100.0 * s.repeatability,
        100.0 * s.matching_score,
        s.common_a,
        s.common_b
    );
    s.repeatability >= 0.6 && s.matching_score >= 0.5 && s.common_b >= 200
}

#[test]
fn keypoints_survive_rotation_scaling_and_brightness() {
    let drawing = common::blob_texture_scaled(320, 240, 12, FACTOR);
    let (cx, cy) = (160.0, 120.0);
    let r30 = 30f32.to_radians();
    let results = [
        check(
            "rotation 30°",
            &drawing,
            Affine::rotate_zoom_about(r30, 1.0, cx, cy),
            1.0,
            0.0,
        ),
        check(
            "scaling 0.7",
            &drawing,
            Affine::rotate_zoom_about(0.0, 0.7, cx, cy),
            1.0,
            0.0,
        ),
        check(
            "brightness ×0.7 + 30",
            &drawing,
            Affine::identity(),
            0.7,
            30.0,
        ),
        check(
            "all three",
            &drawing,
            Affine::rotate_zoom_about(r30, 0.7, cx, cy),
            0.7,
            30.0,
        ),
    ];
    assert!(results.iter().all(|&ok| ok), "see the scores above");
}
