//! Graffiti on concrete: bubble letters with outlines, tags in thick curved strokes, drips,
//! sprayed dots, circles, stars and arrows over a stained, cracked concrete ground.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::glyph::glyph;
use super::noise::{fbm, value};
use super::paint::{Canvas, P2, bezier};
use super::palette::{contrasting, greyish, greyish_in, safe_colour};

/// Paints graffiti over the whole canvas; `texel_m` is the size of a texel in metres.
pub(crate) fn paint(canvas: &mut Canvas, texel_m: f32, rng: &mut ChaCha8Rng) {
    let m = |metres: f32| metres / texel_m;
    let (w, h) = (canvas.width as f32, canvas.height as f32);
    let ground = greyish_in(rng, 0.5, 0.66);
    canvas.pixels.fill(ground);
    let seed: u32 = rng.random();
    let (big, small) = (m(0.15), m(0.006));
    canvas.modulate(|x, y| {
        let (fx, fy) = (x as f32, y as f32);
        0.75 + 0.35 * fbm(seed, fx / big, fy / big, 3)
            + 0.15 * value(seed ^ 77, fx / small, fy / small)
    });
    let area_m2 = (w * texel_m) * (h * texel_m);
    // Cracks.
    for _ in 0..(area_m2 / 0.08).ceil() as usize {
        let mut p: P2 = (rng.random_range(0.0..w), rng.random_range(0.0..h));
        let mut pts = vec![p];
        for _ in 0..rng.random_range(3..8) {
            p = (
                p.0 + m(rng.random_range(-0.03..0.03)),
                p.1 + m(rng.random_range(-0.03..0.03)),
            );
            pts.push(p);
        }
        canvas.polyline(&pts, m(0.0008).max(0.5), greyish(rng, 0.15), 0.8);
    }
    // Pieces: bubble letters with an outline and a fill.
    for _ in 0..(area_m2 / 0.06).ceil() as usize {
        let lh = m(rng.random_range(0.06f32..0.2)).min(h * 0.9);
        let (x, y) = (
            rng.random_range(-lh..w),
            rng.random_range(-0.2 * lh..(h - 0.8 * lh).max(1.0)),
        );
        let outline = contrasting(rng, ground);
        let fill = safe_colour(rng, (0.1, 0.95));
        let letters = rng.random_range(2..=5);
        let gw = lh * 0.7;
        for i in 0..letters {
            let origin = (x + i as f32 * gw * 1.05, y);
            // Outline first (thicker), then the fill over it, with the same random glyph.
            let glyph_seed: u64 = rng.random();
            let mut r1 = <ChaCha8Rng as rand::SeedableRng>::seed_from_u64(glyph_seed);
            glyph(canvas, &mut r1, origin, gw, lh, 0.16 * lh, outline);
            let mut r2 = <ChaCha8Rng as rand::SeedableRng>::seed_from_u64(glyph_seed);
            glyph(canvas, &mut r2, origin, gw, lh, 0.1 * lh, fill);
        }
        // Drips under the piece.
        for _ in 0..rng.random_range(0..5) {
            let dx = x + rng.random_range(0.0..letters as f32 * gw);
            let len = m(rng.random_range(0.01f32..0.06));
            canvas.polyline(
                &[(dx, y + lh), (dx, y + lh + len)],
                m(0.0015).max(0.6),
                outline,
                0.9,
            );
        }
    }
    // Tags: fast curved strokes.
    for _ in 0..(area_m2 / 0.03).ceil() as usize {
        let ink = contrasting(rng, ground);
        let mut p: P2 = (rng.random_range(0.0..w), rng.random_range(0.0..h));
        let size = m(rng.random_range(0.02f32..0.07));
        let half_w = m(rng.random_range(0.0015f32..0.004)).max(0.6);
        for _ in 0..rng.random_range(2..6) {
            let c = (
                p.0 + rng.random_range(-1.0..1.0) * size,
                p.1 + rng.random_range(-1.0..1.0) * size,
            );
            let q = (
                p.0 + rng.random_range(-0.3..1.2) * size,
                p.1 + rng.random_range(-1.0..1.0) * size,
            );
            canvas.polyline(&bezier(p, c, q, 10), half_w, ink, 1.0);
            p = q;
        }
    }
    // Shapes: circles, stars, arrows, spray dots.
    for _ in 0..(area_m2 / 0.04).ceil() as usize {
        let c = safe_colour(rng, (0.05, 0.95));
        let centre: P2 = (rng.random_range(0.0..w), rng.random_range(0.0..h));
        let r = m(rng.random_range(0.01f32..0.06));
        match rng.random_range(0..4) {
            0 => canvas.ring(centre, r, (0.12 * r).max(0.8), c, 1.0),
            1 => {
                let pts: Vec<P2> = (0..10)
                    .map(|k| {
                        let a = k as f32 * std::f32::consts::PI / 5.0;
                        let rr = if k % 2 == 0 { r } else { 0.45 * r };
                        (centre.0 + rr * libm::sinf(a), centre.1 - rr * libm::cosf(a))
                    })
                    .collect();
                canvas.polygon(&pts, c, 1.0);
            }
            2 => {
                let s = r;
                let pts = [
                    (centre.0 - s, centre.1 - 0.25 * s),
                    (centre.0 + 0.2 * s, centre.1 - 0.25 * s),
                    (centre.0 + 0.2 * s, centre.1 - 0.6 * s),
                    (centre.0 + s, centre.1),
                    (centre.0 + 0.2 * s, centre.1 + 0.6 * s),
                    (centre.0 + 0.2 * s, centre.1 + 0.25 * s),
                    (centre.0 - s, centre.1 + 0.25 * s),
                ];
                canvas.polygon(&pts, c, 1.0);
            }
            _ => {
                for _ in 0..rng.random_range(10..40) {
                    let d = (rng.random_range(-r..r), rng.random_range(-r..r));
                    canvas.disc((centre.0 + d.0, centre.1 + d.1), m(0.0015).max(0.6), c, 0.9);
                }
            }
        }
    }
}
