//! Posters on a painted wall: overlapping sheets of every size, each with its own content
//! (discs, lines of text, stripes, photograph-like blobs, big letters, nested shapes), and
//! stickers between them. Scales run from a few millimetres (text) to tens of centimetres, the
//! range SURF looks at from a robot 0.2–2 m away.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::glyph::{glyph, text_line};
use super::noise::fbm;
use super::paint::{Canvas, Rgb};
use super::palette::{contrasting, greyish, greyish_in, safe_colour};

/// Paints posters over the whole canvas; `texel_m` is the size of a texel in metres.
pub(crate) fn paint(canvas: &mut Canvas, texel_m: f32, rng: &mut ChaCha8Rng) {
    let m = |metres: f32| metres / texel_m;
    let (w, h) = (canvas.width as f32, canvas.height as f32);
    let base = greyish_in(rng, 0.72, 0.88);
    canvas.pixels.fill(base);
    let grime: u32 = rng.random();
    let scale = m(0.12);
    canvas.modulate(|x, y| 0.86 + 0.2 * fbm(grime, x as f32 / scale, y as f32 / scale, 3));

    let area_m2 = (w * texel_m) * (h * texel_m);
    let posters = (area_m2 / 0.009).ceil() as usize;
    for _ in 0..posters {
        let pw = m(rng.random_range(0.035f32..0.16));
        let ph = m(rng.random_range(0.04f32..0.22)).min(h * 0.95);
        let x0 = rng.random_range(-0.3 * pw..w - 0.7 * pw);
        let y0 = rng.random_range(-0.2 * ph..(h - 0.8 * ph).max(0.0) + 1.0);
        poster(canvas, rng, texel_m, (x0, y0, x0 + pw, y0 + ph));
    }
    let stickers = (area_m2 / 0.006).ceil() as usize;
    for _ in 0..stickers {
        let c = safe_colour(rng, (0.05, 0.95));
        let (x, y) = (rng.random_range(0.0..w), rng.random_range(0.0..h));
        let r = m(rng.random_range(0.004f32..0.018));
        if rng.random_bool(0.5) {
            canvas.disc((x, y), r, c, 1.0);
        } else {
            canvas.rect(x - r, y - 0.6 * r, x + r, y + 0.6 * r, c, 1.0);
        }
    }
}

fn poster(canvas: &mut Canvas, rng: &mut ChaCha8Rng, texel_m: f32, b: (f32, f32, f32, f32)) {
    let m = |metres: f32| metres / texel_m;
    let (x0, y0, x1, y1) = b;
    let border = if rng.random_bool(0.5) {
        greyish(rng, 0.95)
    } else {
        greyish(rng, 0.08)
    };
    canvas.rect(x0, y0, x1, y1, border, 1.0);
    let inset = m(rng.random_range(0.002f32..0.006));
    let (ix0, iy0, ix1, iy1) = (x0 + inset, y0 + inset, x1 - inset, y1 - inset);
    let bg = safe_colour(rng, (0.05, 0.95));
    canvas.rect(ix0, iy0, ix1, iy1, bg, 1.0);
    let (iw, ih) = (ix1 - ix0, iy1 - iy0);
    match rng.random_range(0..6) {
        0 => {
            for _ in 0..rng.random_range(1..=5) {
                let c = contrasting(rng, bg);
                let r = rng.random_range(0.1..0.45) * iw.min(ih);
                let centre = (
                    rng.random_range(ix0..ix1.max(ix0 + 1.0)),
                    rng.random_range(iy0..iy1.max(iy0 + 1.0)),
                );
                if rng.random_bool(0.3) {
                    canvas.ring(centre, r, (0.15 * r).max(1.0), c, 1.0);
                } else {
                    canvas.disc(centre, r, c, 1.0);
                }
            }
        }
        1 => {
            let ink = contrasting(rng, bg);
            let line_h = m(rng.random_range(0.005f32..0.012));
            let mut y = iy0 + line_h * 0.6;
            if rng.random_bool(0.6) {
                // A headline.
                let head_h = (line_h * 2.2).min(ih * 0.3);
                text_line(
                    canvas,
                    rng,
                    (ix0 + line_h * 0.5, y),
                    head_h,
                    iw - line_h,
                    ink,
                );
                y += head_h * 1.5;
            }
            while y + line_h < iy1 {
                let len = rng.random_range(0.4..1.0) * (iw - line_h);
                text_line(canvas, rng, (ix0 + line_h * 0.5, y), line_h, len, ink);
                y += line_h * rng.random_range(1.5..2.2);
            }
        }
        2 => {
            const D: f32 = std::f32::consts::FRAC_1_SQRT_2;
            let c = contrasting(rng, bg);
            let period = m(rng.random_range(0.008f32..0.035));
            let (dx, dy) = [(1.0, 0.0), (0.0, 1.0), (D, D), (D, -D)][rng.random_range(0..4)];
            let duty = rng.random_range(0.3..0.6);
            canvas.paint((ix0, iy0, ix1, iy1), c, 1.0, |x, y| {
                if x < ix0 || x > ix1 || y < iy0 || y > iy1 {
                    return 0.0;
                }
                let t = ((x * dx + y * dy) / period).rem_euclid(1.0);
                if t < duty { 1.0 } else { 0.0 }
            });
        }
        3 => {
            let seed: u32 = rng.random();
            let scale = m(rng.random_range(0.01f32..0.04));
            let c1 = contrasting(rng, bg);
            let c2 = safe_colour(rng, (0.05, 0.95));
            let (t1, t2) = (rng.random_range(0.4..0.55), rng.random_range(0.55..0.7));
            canvas.paint((ix0, iy0, ix1, iy1), c1, 1.0, |x, y| {
                if x < ix0 || x > ix1 || y < iy0 || y > iy1 {
                    return 0.0;
                }
                let n = fbm(seed, x / scale, y / scale, 3);
                ((n - t1) * 12.0).clamp(0.0, 1.0)
            });
            canvas.paint((ix0, iy0, ix1, iy1), c2, 1.0, |x, y| {
                if x < ix0 || x > ix1 || y < iy0 || y > iy1 {
                    return 0.0;
                }
                let n = fbm(seed ^ 0x5555, x / scale, y / scale, 3);
                ((n - t2) * 12.0).clamp(0.0, 1.0)
            });
        }
        4 => {
            let ink = contrasting(rng, bg);
            let count = rng.random_range(1..=3);
            let gh = ih * rng.random_range(0.4..0.8);
            let gw = (iw / count as f32 * 0.8).min(gh * 0.8);
            let top = iy0 + (ih - gh) * rng.random_range(0.1..0.9);
            for i in 0..count {
                let left = ix0 + iw * 0.1 + i as f32 * gw * 1.2;
                glyph(canvas, rng, (left, top), gw, gh, (0.09 * gh).max(1.0), ink);
            }
        }
        _ => {
            let mut bb = (ix0, iy0, ix1, iy1);
            let mut colour = bg;
            for _ in 0..rng.random_range(2..=5) {
                let (bw, bh) = (bb.2 - bb.0, bb.3 - bb.1);
                if bw < 4.0 || bh < 4.0 {
                    break;
                }
                let s = rng.random_range(0.5..0.85);
                let nx0 = bb.0 + rng.random_range(0.0..(1.0 - s)) * bw;
                let ny0 = bb.1 + rng.random_range(0.0..(1.0 - s)) * bh;
                bb = (nx0, ny0, nx0 + s * bw, ny0 + s * bh);
                colour = contrasting(rng, colour);
                if rng.random_bool(0.3) {
                    let tri = [(bb.0, bb.3), (bb.2, bb.3), ((bb.0 + bb.2) / 2.0, bb.1)];
                    canvas.polygon(&tri, colour, 1.0);
                } else {
                    canvas.rect(bb.0, bb.1, bb.2, bb.3, colour, 1.0);
                }
            }
        }
    }
    // Tape or pins at the corners, sometimes.
    if rng.random_bool(0.4) {
        let tape: Rgb = greyish(rng, 0.9);
        let t = m(0.008);
        for (cx, cy) in [(x0, y0), (x1, y0)] {
            canvas.rect(cx - t, cy - t * 0.5, cx + t, cy + t * 0.5, tape, 0.6);
        }
    }
}
