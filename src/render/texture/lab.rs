//! The lab around the plot: its walls (doors, windows, shelves full of boxes and binders, desks
//! with monitors, cabinets, whiteboards, radiators, a skirting board), a tiled floor and a
//! ceiling of panels and lamps. The robot sees the lab over the maze walls, mostly between
//! 0.3 m and 1.5 m above the floor, so that band is the busiest.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::glyph::text_line;
use super::noise::{fbm, lattice, value};
use super::paint::Canvas;
use super::palette::{contrasting, greyish, greyish_in, hsv, safe_colour};

/// Paints the lab's walls, unrolled around the room: x runs along the walls, y down from the
/// ceiling (y = 0) to the lab floor (the canvas's bottom row). `texel_m` is a texel in metres.
pub(crate) fn paint_walls(canvas: &mut Canvas, texel_m: f32, rng: &mut ChaCha8Rng) {
    let m = |metres: f32| metres / texel_m;
    let (w, h) = (canvas.width as f32, canvas.height as f32);
    // Height above the lab floor to canvas y.
    let at = |z_m: f32| h - z_m / texel_m;
    let paint_colour = greyish_in(rng, 0.7, 0.85);
    canvas.pixels.fill(paint_colour);
    let seed: u32 = rng.random();
    let s = m(0.4);
    canvas.modulate(|x, y| 0.9 + 0.15 * fbm(seed, x as f32 / s, y as f32 / s, 3));

    let mut x = 0.0;
    while x < w {
        let kind = rng.random_range(0..8);
        let width = m(match kind {
            0 => 0.9,
            1 => rng.random_range(1.2..2.0),
            2 | 3 => rng.random_range(1.0..2.2),
            4 => rng.random_range(1.2..1.8),
            5 => rng.random_range(0.6..1.0),
            6 => rng.random_range(1.0..1.6),
            _ => rng.random_range(0.8..1.4),
        });
        let (x0, x1) = (x, (x + width).min(w));
        match kind {
            0 => door(canvas, rng, texel_m, x0, x1, &at),
            1 => window(canvas, rng, texel_m, x0, x1, &at),
            2 | 3 => shelf(canvas, rng, texel_m, x0, x1, &at),
            4 => desk(canvas, rng, texel_m, x0, x1, &at),
            5 => cabinet(canvas, rng, texel_m, x0, x1, &at),
            6 => whiteboard(canvas, rng, texel_m, x0, x1, &at),
            _ => radiator(canvas, rng, texel_m, x0, x1, &at),
        }
        x = x1 + m(rng.random_range(0.05..0.3));
    }
    // Notices and pinboards on the bare wall between things, at eye height of a person.
    for _ in 0..(w * texel_m / 0.8) as usize {
        let (nw, nh) = (rng.random_range(0.15..0.6), rng.random_range(0.2..0.5));
        let nx = rng.random_range(0.0..w);
        let z = rng.random_range(0.9..1.9);
        let bg = safe_colour(rng, (0.1, 0.95));
        c_notice(
            canvas,
            rng,
            texel_m,
            (nx, at(z + nh), nx + m(nw), at(z)),
            bg,
        );
    }
    // Clutter standing on the floor in front of everything: boxes, bins, crates, chairs,
    // plants, equipment; this is the band the robot sees over the maze walls.
    let mut x = m(rng.random_range(0.0..0.3));
    while x < w {
        let width = m(rng.random_range(0.15..0.7));
        let height = rng.random_range(0.2..1.2);
        let colour = safe_colour(rng, (0.05, 0.9));
        match rng.random_range(0..5) {
            0 => {
                // Stacked boxes with tape and labels.
                let mut z = 0.0;
                while z < height {
                    let bh = rng.random_range(0.12..0.35);
                    let shade = hsv(
                        rng.random_range(30.0..45.0),
                        rng.random_range(0.2..0.45),
                        rng.random_range(0.35..0.8),
                    );
                    let inset = m(rng.random_range(0.0..0.05));
                    canvas.rect(x + inset, at(z + bh), x + width - inset, at(z), shade, 1.0);
                    canvas.rect(
                        x + inset,
                        at(z + bh * 0.55),
                        x + width - inset,
                        at(z + bh * 0.45),
                        greyish(rng, 0.85),
                        0.8,
                    );
                    let label = greyish(rng, 0.95);
                    canvas.rect(
                        x + inset + m(0.03),
                        at(z + bh * 0.9),
                        x + inset + m(0.12),
                        at(z + bh * 0.65),
                        label,
                        1.0,
                    );
                    z += bh;
                }
            }
            1 => {
                // Equipment rack with front panels and indicator lights.
                canvas.rect(x, at(height), x + width, at(0.0), greyish(rng, 0.12), 1.0);
                let mut z = 0.05;
                while z + 0.1 < height {
                    let ph = rng.random_range(0.05..0.2);
                    let panel = greyish_in(rng, 0.2, 0.7);
                    canvas.rect(
                        x + m(0.02),
                        at(z + ph),
                        x + width - m(0.02),
                        at(z + 0.01),
                        panel,
                        1.0,
                    );
                    for k in 0..rng.random_range(0..6) {
                        let lx = x + m(0.04 + 0.03 * k as f32);
                        canvas.disc(
                            (lx, at(z + ph * 0.5)),
                            m(0.006),
                            hsv(rng.random_range(60.0..150.0), 0.8, 0.95),
                            1.0,
                        );
                    }
                    z += ph;
                }
            }
            2 => {
                // A plant in a pot.
                let pot = greyish_in(rng, 0.2, 0.8);
                let cx = x + width / 2.0;
                canvas.rect(cx - m(0.12), at(0.3), cx + m(0.12), at(0.0), pot, 1.0);
                for _ in 0..40 {
                    let (dx, z) = (
                        rng.random_range(-0.3..0.3),
                        rng.random_range(0.3..(0.3 + height)),
                    );
                    let leaf = hsv(
                        rng.random_range(80.0..140.0),
                        rng.random_range(0.4..0.8),
                        rng.random_range(0.15..0.6),
                    );
                    canvas.ellipse(
                        (cx + m(dx), at(z)),
                        m(rng.random_range(0.02..0.06)),
                        m(rng.random_range(0.01..0.03)),
                        leaf,
                        1.0,
                    );
                }
            }
            3 => {
                // A chair or a stool.
                let frame = greyish_in(rng, 0.05, 0.5);
                canvas.rect(x, at(0.48), x + width.min(m(0.5)), at(0.44), frame, 1.0);
                canvas.rect(x, at(0.44), x + m(0.03), at(0.0), frame, 1.0);
                canvas.rect(
                    x + width.min(m(0.5)) - m(0.03),
                    at(0.44),
                    x + width.min(m(0.5)),
                    at(0.0),
                    frame,
                    1.0,
                );
                canvas.rect(x, at(0.95), x + width.min(m(0.5)), at(0.55), colour, 1.0);
            }
            _ => {
                // A bin or a crate with slats.
                canvas.rect(x, at(height.min(0.7)), x + width, at(0.0), colour, 1.0);
                let dark = contrasting(rng, colour);
                let mut z = 0.05;
                while z < height.min(0.7) {
                    canvas.rect(x, at(z + 0.02), x + width, at(z), dark, 1.0);
                    z += 0.08;
                }
            }
        }
        x += width + m(rng.random_range(0.02..0.4));
    }
    // Skirting board, sockets, a cable tray under the ceiling.
    canvas.rect(0.0, at(0.08), w, h, greyish(rng, 0.25), 1.0);
    let tray = greyish(rng, 0.45);
    canvas.rect(0.0, at(2.6).max(0.0), w, at(2.5).max(0.0), tray, 1.0);
    let mut sx = m(rng.random_range(0.3..1.5));
    while sx < w {
        canvas.rect(
            sx,
            at(0.35),
            sx + m(0.08),
            at(0.27),
            greyish(rng, 0.92),
            1.0,
        );
        canvas.disc((sx + m(0.04), at(0.31)), m(0.015), greyish(rng, 0.3), 1.0);
        sx += m(rng.random_range(1.0..3.0));
    }
}

fn c_notice(c: &mut Canvas, rng: &mut ChaCha8Rng, t: f32, b: (f32, f32, f32, f32), bg: [f32; 3]) {
    let m = |metres: f32| metres / t;
    c.rect(b.0, b.1, b.2, b.3, bg, 1.0);
    let ink = contrasting(rng, bg);
    let mut y = b.1 + m(0.03);
    while y + m(0.03) < b.3 {
        let lh = m(rng.random_range(0.012..0.03));
        text_line(c, rng, (b.0 + m(0.02), y), lh, b.2 - b.0 - m(0.04), ink);
        y += lh * 1.8;
    }
}

fn door(c: &mut Canvas, rng: &mut ChaCha8Rng, t: f32, x0: f32, x1: f32, at: &dyn Fn(f32) -> f32) {
    let m = |metres: f32| metres / t;
    c.rect(x0, at(2.1), x1, at(0.0), greyish(rng, 0.2), 1.0);
    let panel = hsv(
        rng.random_range(25.0..45.0),
        rng.random_range(0.2..0.35),
        rng.random_range(0.35..0.6),
    );
    c.rect(x0 + m(0.05), at(2.05), x1 - m(0.05), at(0.0), panel, 1.0);
    let seed: u32 = rng.random();
    let grain = m(0.01);
    c.paint(
        (x0, at(2.05), x1, at(0.0)),
        greyish(rng, 0.15),
        0.25,
        |x, y| value(seed, x / (grain * 4.0), y / (grain * 40.0)),
    );
    c.rect(
        x0 + m(0.15),
        at(1.9),
        x1 - m(0.15),
        at(1.3),
        greyish(rng, 0.85),
        1.0,
    );
    c.disc((x1 - m(0.12), at(1.0)), m(0.03), greyish(rng, 0.9), 1.0);
    c.rect(
        x0 + m(0.1),
        at(0.3),
        x1 - m(0.1),
        at(0.1),
        greyish(rng, 0.75),
        1.0,
    );
}

fn window(c: &mut Canvas, rng: &mut ChaCha8Rng, t: f32, x0: f32, x1: f32, at: &dyn Fn(f32) -> f32) {
    let m = |metres: f32| metres / t;
    c.rect(x0, at(2.3), x1, at(0.85), greyish(rng, 0.9), 1.0);
    let glass = hsv(rng.random_range(170.0..200.0), 0.1, 0.97);
    c.rect(x0 + m(0.06), at(2.24), x1 - m(0.06), at(0.92), glass, 1.0);
    let mid = (x0 + x1) / 2.0;
    c.rect(
        mid - m(0.03),
        at(2.24),
        mid + m(0.03),
        at(0.92),
        greyish(rng, 0.85),
        1.0,
    );
    if rng.random_bool(0.6) {
        // Blinds, half down.
        let bottom = rng.random_range(1.2..2.0);
        let slat = greyish_in(rng, 0.5, 0.8);
        let mut z = 2.24;
        while z > bottom {
            c.rect(x0 + m(0.06), at(z), x1 - m(0.06), at(z - 0.025), slat, 1.0);
            z -= 0.04;
        }
    }
    c.rect(
        x0 - m(0.05),
        at(0.88),
        x1 + m(0.05),
        at(0.82),
        greyish(rng, 0.6),
        1.0,
    );
}

fn shelf(c: &mut Canvas, rng: &mut ChaCha8Rng, t: f32, x0: f32, x1: f32, at: &dyn Fn(f32) -> f32) {
    let m = |metres: f32| metres / t;
    let top = rng.random_range(1.6..2.1);
    let wood = hsv(
        rng.random_range(25.0..45.0),
        rng.random_range(0.1..0.35),
        rng.random_range(0.25..0.7),
    );
    c.rect(x0, at(top), x1, at(0.0), greyish(rng, 0.12), 1.0);
    let boards = rng.random_range(4..7);
    let step = top / boards as f32;
    for b in 0..boards {
        let z = b as f32 * step + 0.03;
        c.rect(x0, at(z + 0.025), x1, at(z), wood, 1.0);
        // Things on the board: binders, boxes, books.
        let mut x = x0 + m(0.03);
        while x < x1 - m(0.05) {
            let item_w = m(rng.random_range(0.02..0.25)).min(x1 - m(0.03) - x);
            let item_h = rng.random_range(0.3..0.9) * (step - 0.04);
            let colour = safe_colour(rng, (0.1, 0.95));
            c.rect(
                x,
                at(z + 0.025 + item_h),
                x + item_w,
                at(z + 0.025),
                colour,
                1.0,
            );
            if item_w > m(0.05) && rng.random_bool(0.5) {
                let label = contrasting(rng, colour);
                let lh = m(0.015).min(item_w * 0.3);
                text_line(
                    c,
                    rng,
                    (x + lh * 0.5, at(z + 0.025 + item_h * 0.7)),
                    lh,
                    item_w - lh,
                    label,
                );
            }
            x += item_w + m(rng.random_range(0.0..0.04));
        }
    }
    c.rect(x0, at(top), x0 + m(0.025), at(0.0), wood, 1.0);
    c.rect(x1 - m(0.025), at(top), x1, at(0.0), wood, 1.0);
}

fn desk(c: &mut Canvas, rng: &mut ChaCha8Rng, t: f32, x0: f32, x1: f32, at: &dyn Fn(f32) -> f32) {
    let m = |metres: f32| metres / t;
    let top = greyish_in(rng, 0.3, 0.8);
    let leg = greyish(rng, 0.2);
    c.rect(x0, at(0.75), x1, at(0.72), top, 1.0);
    c.rect(x0 + m(0.03), at(0.72), x0 + m(0.07), at(0.0), leg, 1.0);
    c.rect(x1 - m(0.07), at(0.72), x1 - m(0.03), at(0.0), leg, 1.0);
    // A drawer block, a chair, a monitor and clutter.
    let block = greyish_in(rng, 0.4, 0.8);
    let bx = x0 + m(0.1);
    c.rect(bx, at(0.7), bx + m(0.4), at(0.05), block, 1.0);
    for k in 0..3 {
        let z = 0.07 + k as f32 * 0.21;
        c.rect(
            bx + m(0.02),
            at(z + 0.19),
            bx + m(0.38),
            at(z + 0.18),
            greyish(rng, 0.2),
            1.0,
        );
        c.rect(
            bx + m(0.15),
            at(z + 0.12),
            bx + m(0.25),
            at(z + 0.1),
            greyish(rng, 0.9),
            1.0,
        );
    }
    let chair = (x0 + x1) / 2.0 + m(0.2);
    c.rect(
        chair - m(0.22),
        at(0.95),
        chair + m(0.22),
        at(0.5),
        greyish(rng, 0.1),
        1.0,
    );
    c.rect(
        chair - m(0.03),
        at(0.5),
        chair + m(0.03),
        at(0.08),
        greyish(rng, 0.3),
        1.0,
    );
    c.rect(
        chair - m(0.25),
        at(0.08),
        chair + m(0.25),
        at(0.04),
        greyish(rng, 0.3),
        1.0,
    );
    let mon = x1 - m(0.7);
    c.rect(
        mon,
        at(1.2),
        mon + m(0.5),
        at(0.85),
        greyish(rng, 0.08),
        1.0,
    );
    let screen = safe_colour(rng, (0.3, 0.8));
    c.rect(
        mon + m(0.02),
        at(1.18),
        mon + m(0.48),
        at(0.87),
        screen,
        1.0,
    );
    let ink = contrasting(rng, screen);

    text_line(c, rng, (mon + m(0.04), at(1.14)), m(0.02), m(0.4), ink);
    c.rect(
        mon + m(0.22),
        at(0.85),
        mon + m(0.28),
        at(0.75),
        greyish(rng, 0.15),
        1.0,
    );
    for _ in 0..rng.random_range(1..5) {
        let px = rng.random_range(x0..x1 - m(0.2));
        let (bw, bh) = (m(rng.random_range(0.05..0.2)), rng.random_range(0.03..0.25));
        c.rect(
            px,
            at(0.75 + bh),
            px + bw,
            at(0.75),
            safe_colour(rng, (0.1, 0.95)),
            1.0,
        );
    }
}

fn cabinet(
    c: &mut Canvas,
    rng: &mut ChaCha8Rng,
    t: f32,
    x0: f32,
    x1: f32,
    at: &dyn Fn(f32) -> f32,
) {
    let m = |metres: f32| metres / t;
    let body = greyish_in(rng, 0.35, 0.85);
    let height = rng.random_range(0.9..1.4);
    c.rect(x0, at(height), x1, at(0.0), body, 1.0);
    let drawers = rng.random_range(2..5);
    let dh = height / drawers as f32;
    for k in 0..drawers {
        let z = k as f32 * dh;
        c.rect(
            x0 + m(0.02),
            at(z + dh - 0.01),
            x1 - m(0.02),
            at(z + dh - 0.02),
            greyish(rng, 0.15),
            1.0,
        );
        let mid = (x0 + x1) / 2.0;
        c.rect(
            mid - m(0.08),
            at(z + dh * 0.6),
            mid + m(0.08),
            at(z + dh * 0.6 - 0.025),
            greyish(rng, 0.9),
            1.0,
        );
        if rng.random_bool(0.5) {
            let label = greyish(rng, 0.97);
            c.rect(
                mid - m(0.05),
                at(z + dh * 0.85),
                mid + m(0.05),
                at(z + dh * 0.72),
                label,
                1.0,
            );
        }
    }
    // Boxes stacked on top.
    let mut x = x0;
    while x < x1 - m(0.1) {
        let bw = m(rng.random_range(0.1..0.4)).min(x1 - x);
        let bh = rng.random_range(0.1..0.35);
        let colour = hsv(
            rng.random_range(30.0..45.0),
            rng.random_range(0.2..0.4),
            rng.random_range(0.45..0.75),
        );
        c.rect(x, at(height + bh), x + bw, at(height), colour, 1.0);
        c.rect(
            x,
            at(height + bh * 0.55),
            x + bw,
            at(height + bh * 0.45),
            greyish(rng, 0.8),
            0.8,
        );
        x += bw + m(0.01);
    }
}

fn whiteboard(
    c: &mut Canvas,
    rng: &mut ChaCha8Rng,
    t: f32,
    x0: f32,
    x1: f32,
    at: &dyn Fn(f32) -> f32,
) {
    let m = |metres: f32| metres / t;
    c.rect(x0, at(2.0), x1, at(0.9), greyish(rng, 0.55), 1.0);
    c.rect(
        x0 + m(0.03),
        at(1.97),
        x1 - m(0.03),
        at(0.93),
        greyish(rng, 0.96),
        1.0,
    );
    let ink = if rng.random_bool(0.5) {
        greyish(rng, 0.1)
    } else {
        hsv(120.0, 0.7, 0.4)
    };
    let mut z = 1.9;
    while z > 1.05 {
        let len = rng.random_range(0.3..1.0) * (x1 - x0 - m(0.15));
        text_line(c, rng, (x0 + m(0.08), at(z)), m(0.04), len, ink);
        z -= rng.random_range(0.08..0.15);
    }
    c.rect(
        x0 + m(0.1),
        at(0.9),
        x1 - m(0.1),
        at(0.87),
        greyish(rng, 0.4),
        1.0,
    );
}

fn radiator(
    c: &mut Canvas,
    rng: &mut ChaCha8Rng,
    t: f32,
    x0: f32,
    x1: f32,
    at: &dyn Fn(f32) -> f32,
) {
    let m = |metres: f32| metres / t;
    let body = greyish(rng, 0.88);
    c.rect(x0, at(0.75), x1, at(0.15), body, 1.0);
    let fin = m(0.05);
    let mut x = x0 + fin * 0.5;
    while x < x1 {
        c.rect(
            x,
            at(0.73),
            x + fin * 0.35,
            at(0.17),
            greyish(rng, 0.55),
            1.0,
        );
        x += fin;
    }
    c.rect(x0 - m(0.1), at(0.2), x0, at(0.16), greyish(rng, 0.6), 1.0);
    // A poster above it.
    let (px0, px1) = (x0 + (x1 - x0) * 0.2, x0 + (x1 - x0) * 0.7);
    let bg = safe_colour(rng, (0.1, 0.95));
    c.rect(px0, at(1.6), px1, at(1.0), bg, 1.0);
    let ink = contrasting(rng, bg);

    text_line(
        c,
        rng,
        (px0 + m(0.03), at(1.55)),
        m(0.05),
        px1 - px0 - m(0.06),
        ink,
    );
    for k in 0..rng.random_range(1..4) {
        let z = 1.4 - k as f32 * 0.1;
        let ink = contrasting(rng, bg);

        text_line(
            c,
            rng,
            (px0 + m(0.03), at(z)),
            m(0.02),
            px1 - px0 - m(0.06),
            ink,
        );
    }
}

/// Paints the lab's floor tiles (30 cm, each its own shade) with grout, scuffs and tape.
pub(crate) fn paint_floor(canvas: &mut Canvas, texel_m: f32, rng: &mut ChaCha8Rng) {
    let m = |metres: f32| metres / texel_m;
    let tile = m(0.3);
    let seed: u32 = rng.random();
    let speck = m(0.004);
    let width = canvas.width;
    let base = rng.random_range(0.45f32..0.6);
    for (i, px) in canvas.pixels.iter_mut().enumerate() {
        let (x, y) = ((i % width) as f32, (i / width) as f32);
        let (tx, ty) = ((x / tile) as i32, (y / tile) as i32);
        let shade = base + 0.25 * (lattice(seed, tx, ty) - 0.5);
        let grout = (x % tile < m(0.004)) || (y % tile < m(0.004));
        let v = if grout {
            0.2
        } else {
            shade * (0.9 + 0.2 * value(seed ^ 9, x / speck, y / speck))
        };
        *px = [v, v * 0.98, v * 0.95];
    }
    let (w, h) = (canvas.width as f32, canvas.height as f32);
    for _ in 0..12 {
        let (x, y) = (rng.random_range(0.0..w), rng.random_range(0.0..h));
        let r = m(rng.random_range(0.02..0.1));
        canvas.ellipse((x, y), r * 2.0, r, greyish(rng, 0.15), 0.3);
    }
    let y = rng.random_range(0.0..h);
    canvas.rect(0.0, y, w, y + m(0.05), hsv(55.0, 0.8, 0.85), 0.9);
}

/// Paints the ceiling: 60 cm panels on a metal grid, some of them lamps.
pub(crate) fn paint_ceiling(canvas: &mut Canvas, texel_m: f32, rng: &mut ChaCha8Rng) {
    let m = |metres: f32| metres / texel_m;
    let panel = m(0.6);
    let seed: u32 = rng.random();
    let width = canvas.width;
    for (i, px) in canvas.pixels.iter_mut().enumerate() {
        let (x, y) = ((i % width) as f32, (i / width) as f32);
        let (tx, ty) = ((x / panel) as i32, (y / panel) as i32);
        let lamp = lattice(seed, tx, ty) < 0.25;
        let grid = (x % panel < m(0.02)) || (y % panel < m(0.02));
        let v = if grid {
            0.5
        } else if lamp {
            0.98
        } else {
            0.8 + 0.05 * lattice(seed ^ 3, tx, ty)
        };
        *px = [v; 3];
    }
}
