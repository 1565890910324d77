//! A brick wall: running bond with mortar joints, every brick its own shade, mottling and
//! speckle, chipped corners, and now and then a stain, a patch of moss, a splash of paint or a
//! stencilled sign over several bricks. Brick colours are browns, tans, greys and creams, kept
//! below the marker colours' saturation.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::glyph::text_line;
use super::noise::{fbm, lattice, value};
use super::paint::Canvas;
use super::palette::{greyish, greyish_in, hsv, safe_colour};

/// Paints a brick wall over the whole canvas; `texel_m` is the size of a texel in metres.
pub(crate) fn paint(canvas: &mut Canvas, texel_m: f32, rng: &mut ChaCha8Rng) {
    let m = |metres: f32| metres / texel_m;
    let (w, h) = (canvas.width as f32, canvas.height as f32);
    let brick_h = m(rng.random_range(0.042f32..0.052));
    let brick_w = brick_h * rng.random_range(2.6..3.4);
    let mortar = m(rng.random_range(0.005f32..0.008));
    let mortar_colour = greyish_in(rng, 0.72, 0.9);
    canvas.pixels.fill(mortar_colour);
    let mortar_seed: u32 = rng.random();
    let s = m(0.004);
    canvas.modulate(|x, y| 0.8 + 0.35 * value(mortar_seed, x as f32 / s, y as f32 / s));

    // A family of brick colours per wall: hue 15°–45° (brown to tan) or a grey.
    let family_hue = rng.random_range(15.0f32..45.0);
    let family_sat = rng.random_range(0.15f32..0.35);
    let rows = (h / (brick_h + mortar)).ceil() as usize + 1;
    for row in 0..rows {
        let y0 = row as f32 * (brick_h + mortar) + mortar * 0.5;
        let offset = if row % 2 == 1 { brick_w * 0.5 } else { 0.0 } + rng.random_range(-2.0..2.0);
        let mut x0 = -offset;
        while x0 < w {
            let bw = brick_w * rng.random_range(0.92..1.08);
            let (bx0, by0, bx1, by1) =
                (x0 + mortar * 0.5, y0, x0 + bw - mortar * 0.5, y0 + brick_h);
            let colour = if rng.random_bool(0.12) {
                greyish_in(rng, 0.2, 0.75)
            } else {
                hsv(
                    family_hue + rng.random_range(-8.0..8.0),
                    (family_sat + rng.random_range(-0.1..0.1)).clamp(0.05, 0.4),
                    if rng.random_bool(0.5) {
                        rng.random_range(0.15..0.4)
                    } else {
                        rng.random_range(0.5..0.85)
                    },
                )
            };
            let seed: u32 = rng.random();
            let (mottle, speckle) = (m(rng.random_range(0.008f32..0.02)), m(0.003));
            let chip = m(rng.random_range(0.0f32..0.008));
            canvas.paint((bx0, by0, bx1, by1), colour, 1.0, |x, y| {
                // Inside the brick, with its corners chipped off.
                let d = (bx0 - x).max(x - bx1).max(by0 - y).max(y - by1);
                let corner = ((x - bx0).min(bx1 - x) + (y - by0).min(by1 - y)) - chip;
                super::paint::coverage(d.max(-corner))
            });
            // Mottling and speckle inside the brick.
            let (ix0, ix1) = (
                bx0.max(0.0) as usize,
                (bx1.ceil() as usize).min(canvas.width),
            );
            let (iy0, iy1) = (
                by0.max(0.0) as usize,
                (by1.ceil() as usize).min(canvas.height),
            );
            for y in iy0..iy1 {
                for x in ix0..ix1 {
                    let (fx, fy) = (x as f32, y as f32);
                    let f = 0.72
                        + 0.5 * fbm(seed, fx / mottle, fy / mottle, 2)
                        + 0.18
                            * (lattice(
                                seed ^ 0xabcd,
                                (fx / speckle) as i32,
                                (fy / speckle) as i32,
                            ) - 0.5);
                    let px = &mut canvas.pixels[y * canvas.width + x];
                    for c in px.iter_mut() {
                        *c = (*c * f).clamp(0.0, 1.0);
                    }
                }
            }
            x0 += bw;
        }
    }

    let area_m2 = (w * texel_m) * (h * texel_m);
    for _ in 0..(area_m2 / 0.05).ceil() as usize {
        let (x, y) = (rng.random_range(0.0..w), rng.random_range(0.0..h));
        let r = m(rng.random_range(0.01f32..0.05));
        match rng.random_range(0..4) {
            0 => canvas.ellipse((x, y), r, r * 1.6, greyish(rng, 0.1), 0.45),
            1 => canvas.ellipse((x, y), r * 1.5, r, hsv(95.0, 0.5, 0.35), 0.5),
            2 => {
                let c = safe_colour(rng, (0.6, 0.95));
                for _ in 0..rng.random_range(3..9) {
                    let (dx, dy) = (
                        rng.random_range(-2.0..2.0) * r,
                        rng.random_range(-2.0..2.0) * r,
                    );
                    canvas.disc((x + dx, y + dy), r * rng.random_range(0.1..0.4), c, 0.9);
                }
            }
            _ => canvas.ellipse((x, y), r * 2.0, r * 0.7, greyish(rng, 0.93), 0.35),
        }
    }
    // Stencilled signs.
    for _ in 0..(area_m2 / 0.25).ceil() as usize {
        let sw = m(rng.random_range(0.08f32..0.2));
        let sh = m(rng.random_range(0.03f32..0.08));
        let (x, y) = (
            rng.random_range(0.0..w),
            rng.random_range(0.0..(h - sh).max(1.0)),
        );
        let ink = if rng.random_bool(0.5) {
            greyish(rng, 0.06)
        } else {
            hsv(rng.random_range(50.0..70.0), 0.8, 0.9)
        };
        text_line(canvas, rng, (x, y), sh * 0.8, sw, ink);
    }
}
