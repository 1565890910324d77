//! Artificial grass: a green carpet with lighter and darker patches from tens of centimetres
//! down to clumps of a few centimetres, blades, worn spots, roll seams and bits of debris. The
//! texture covers the whole plot without repeating.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::noise::{fbm, value};
use super::paint::Canvas;
use super::palette::{greyish_in, hsv};

/// Paints grass over the whole canvas; `texel_m` is the size of a texel in metres.
pub(crate) fn paint(canvas: &mut Canvas, texel_m: f32, rng: &mut ChaCha8Rng) {
    let m = |metres: f32| metres / texel_m;
    let (w, h) = (canvas.width as f32, canvas.height as f32);
    let hue = rng.random_range(95.0f32..110.0);
    let (patch_seed, clump_seed, fine_seed, hue_seed): (u32, u32, u32, u32) =
        (rng.random(), rng.random(), rng.random(), rng.random());
    let (patch, clump, fine) = (m(0.35), m(0.04), m(0.006));
    let width = canvas.width;
    for (i, px) in canvas.pixels.iter_mut().enumerate() {
        let (x, y) = ((i % width) as f32, (i / width) as f32);
        let p = fbm(patch_seed, x / patch, y / patch, 2);
        let c = fbm(clump_seed, x / clump, y / clump, 3);
        let f = value(fine_seed, x / fine, y / fine);
        let hh = hue + 22.0 * (value(hue_seed, x / patch, y / patch) - 0.5);
        let v = (0.55 + 0.5 * (p - 0.5) + 0.9 * (c - 0.5) + 0.3 * (f - 0.5)).clamp(0.05, 1.0);
        *px = hsv(hh, 0.5 + 0.15 * (c - 0.5), v);
    }
    // Tufts: blobs of a centimetre or two, lighter or darker, everywhere (the blob scale SURF
    // responds to).
    let tufts = (w * h * texel_m * texel_m / 0.0004) as usize;
    for _ in 0..tufts {
        let (x, y) = (rng.random_range(0.0..w), rng.random_range(0.0..h));
        let r = m(rng.random_range(0.003f32..0.009));
        let v = if rng.random_bool(0.5) {
            rng.random_range(0.7..0.95)
        } else {
            rng.random_range(0.15..0.35)
        };
        let colour = hsv(
            hue + rng.random_range(-12.0..12.0),
            rng.random_range(0.4..0.65),
            v,
        );
        canvas.ellipse((x, y), r, r * rng.random_range(0.6..1.0), colour, 0.55);
    }
    // Blades: short strokes, lighter and darker than the carpet.
    let blades = (w * h / 40.0) as usize;
    for _ in 0..blades {
        let (x, y) = (rng.random_range(0.0..w), rng.random_range(0.0..h));
        let len = m(rng.random_range(0.006f32..0.016));
        let (dx, dy) = (
            rng.random_range(-1.0f32..1.0),
            rng.random_range(-1.0f32..1.0),
        );
        let n = (dx * dx + dy * dy).sqrt().max(1e-3);
        let colour = if rng.random_bool(0.5) {
            hsv(
                hue + rng.random_range(-10.0..15.0),
                0.45,
                rng.random_range(0.7..0.9),
            )
        } else {
            hsv(hue, 0.6, rng.random_range(0.2..0.35))
        };
        canvas.polyline(
            &[(x, y), (x + dx / n * len, y + dy / n * len)],
            0.5,
            colour,
            0.5,
        );
    }
    let area_m2 = (w * texel_m) * (h * texel_m);
    // Worn spots, where the backing shows through.
    for _ in 0..(area_m2 / 0.25).ceil() as usize {
        let (x, y) = (rng.random_range(0.0..w), rng.random_range(0.0..h));
        let r = m(rng.random_range(0.03f32..0.12));
        let tan = hsv(
            rng.random_range(40.0..60.0),
            0.3,
            rng.random_range(0.45..0.65),
        );
        canvas.ellipse((x, y), r * rng.random_range(0.6..1.6), r, tan, 0.55);
    }
    // Debris: leaves, paper bits, pebbles.
    for _ in 0..(area_m2 / 0.02).ceil() as usize {
        let (x, y) = (rng.random_range(0.0..w), rng.random_range(0.0..h));
        let r = m(rng.random_range(0.003f32..0.012));
        let c = if rng.random_bool(0.5) {
            greyish_in(rng, 0.75, 0.95)
        } else {
            hsv(
                rng.random_range(45.0..75.0),
                0.5,
                rng.random_range(0.35..0.8),
            )
        };
        canvas.ellipse((x, y), r, r * rng.random_range(0.4..1.0), c, 0.9);
    }
    // Seams between rolls of carpet, about a metre apart along x.
    let mut sx = m(rng.random_range(0.5f32..1.2));
    while sx < w {
        canvas.rect(
            sx - m(0.003),
            0.0,
            sx + m(0.003),
            h,
            hsv(hue, 0.5, 0.18),
            0.6,
        );
        sx += m(rng.random_range(0.9f32..1.3));
    }
}
