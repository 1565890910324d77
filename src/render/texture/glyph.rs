//! Letter-like shapes for posters, signs and graffiti: a few strokes between anchor points of a
//! 3 × 4 grid, different for every glyph drawn, so text never repeats.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::paint::{Canvas, P2, Rgb, bezier};

/// Draws one random glyph in the box with top-left `origin`, size `w × h` texels.
pub(crate) fn glyph(
    canvas: &mut Canvas,
    rng: &mut ChaCha8Rng,
    origin: P2,
    w: f32,
    h: f32,
    half_w: f32,
    colour: Rgb,
) {
    let anchor = |rng: &mut ChaCha8Rng| -> P2 {
        let i = rng.random_range(0..3) as f32 / 2.0;
        let j = rng.random_range(0..4) as f32 / 3.0;
        (origin.0 + i * w, origin.1 + j * h)
    };
    let strokes = rng.random_range(2..=4);
    for _ in 0..strokes {
        let a = anchor(rng);
        let mut b = anchor(rng);
        if a == b {
            b = (
                origin.0 + w - (a.0 - origin.0),
                origin.1 + h - (a.1 - origin.1),
            );
        }
        if rng.random_bool(0.3) {
            // A curved stroke, bulging to one side.
            let bulge = rng.random_range(-0.6..0.6);
            let mid = (
                (a.0 + b.0) / 2.0 + bulge * (b.1 - a.1),
                (a.1 + b.1) / 2.0 - bulge * (b.0 - a.0),
            );
            canvas.polyline(&bezier(a, mid, b, 8), half_w, colour, 1.0);
        } else {
            canvas.polyline(&[a, b], half_w, colour, 1.0);
        }
    }
}

/// Draws a line of words made of random glyphs from `start` (top-left), glyph height `h`,
/// up to `max_w` texels long.
pub(crate) fn text_line(
    canvas: &mut Canvas,
    rng: &mut ChaCha8Rng,
    start: P2,
    h: f32,
    max_w: f32,
    colour: Rgb,
) {
    let glyph_w = 0.65 * h;
    let half_w = (0.08 * h).max(0.6);
    let mut x = start.0;
    while x + glyph_w < start.0 + max_w {
        let word = rng.random_range(1..=7);
        for _ in 0..word {
            if x + glyph_w >= start.0 + max_w {
                break;
            }
            glyph(canvas, rng, (x, start.1), glyph_w, h, half_w, colour);
            x += glyph_w * 1.35;
        }
        x += glyph_w * 1.2;
    }
}
