//! A small software canvas for procedural textures: sRGB-encoded float colours, shapes drawn
//! with one texel of anti-aliasing (coverage from a signed distance), so that mipmaps stay
//! clean.
//!
//! Coordinates are texels, x to the right, y down, the centre of texel (i, j) at
//! (i + 0.5, j + 0.5).

/// An sRGB-encoded colour, each channel in [0, 1].
pub(crate) type Rgb = [f32; 3];

/// A point in texel coordinates.
pub(crate) type P2 = (f32, f32);

/// A grid of sRGB colours.
#[derive(Debug, Clone)]
pub(crate) struct Canvas {
    pub(crate) width: usize,
    pub(crate) height: usize,
    pub(crate) pixels: Vec<Rgb>,
}

/// Anti-aliased coverage of a texel whose centre is `d` texels from a shape's edge (negative
/// inside).
pub(crate) fn coverage(d: f32) -> f32 {
    (0.5 - d).clamp(0.0, 1.0)
}

/// Distance from `p` to the segment `a`–`b`.
pub(crate) fn segment_distance(p: P2, a: P2, b: P2) -> f32 {
    let (abx, aby) = (b.0 - a.0, b.1 - a.1);
    let (apx, apy) = (p.0 - a.0, p.1 - a.1);
    let len2 = abx * abx + aby * aby;
    let t = if len2 > 0.0 {
        ((apx * abx + apy * aby) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (dx, dy) = (apx - t * abx, apy - t * aby);
    (dx * dx + dy * dy).sqrt()
}

/// Points along a quadratic Bézier curve (`steps` segments).
pub(crate) fn bezier(p0: P2, p1: P2, p2: P2, steps: usize) -> Vec<P2> {
    (0..=steps)
        .map(|i| {
            let t = i as f32 / steps as f32;
            let (a, b, c) = ((1.0 - t) * (1.0 - t), 2.0 * (1.0 - t) * t, t * t);
            (
                a * p0.0 + b * p1.0 + c * p2.0,
                a * p0.1 + b * p1.1 + c * p2.1,
            )
        })
        .collect()
}

impl Canvas {
    /// A canvas filled with one colour.
    pub(crate) fn new(width: usize, height: usize, fill: Rgb) -> Self {
        Self {
            width,
            height,
            pixels: vec![fill; width * height],
        }
    }

    /// Blends `colour` over every texel in the box `(x0, y0, x1, y1)` by `alpha × cover(x, y)`,
    /// where `cover` gets the texel's centre.
    pub(crate) fn paint(
        &mut self,
        bbox: (f32, f32, f32, f32),
        colour: Rgb,
        alpha: f32,
        cover: impl Fn(f32, f32) -> f32,
    ) {
        let clamp_x = |v: f32| (v.max(0.0) as usize).min(self.width);
        let clamp_y = |v: f32| (v.max(0.0) as usize).min(self.height);
        let (x0, x1) = (clamp_x(bbox.0.floor() - 1.0), clamp_x(bbox.2.ceil() + 1.0));
        let (y0, y1) = (clamp_y(bbox.1.floor() - 1.0), clamp_y(bbox.3.ceil() + 1.0));
        for y in y0..y1 {
            let row = &mut self.pixels[y * self.width..(y + 1) * self.width];
            let cy = y as f32 + 0.5;
            for (x, px) in row.iter_mut().enumerate().take(x1).skip(x0) {
                let a = alpha * cover(x as f32 + 0.5, cy);
                if a > 0.0 {
                    for k in 0..3 {
                        px[k] += (colour[k] - px[k]) * a;
                    }
                }
            }
        }
    }

    /// An axis-aligned rectangle.
    pub(crate) fn rect(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, colour: Rgb, alpha: f32) {
        self.paint((x0, y0, x1, y1), colour, alpha, |x, y| {
            coverage((x0 - x).max(x - x1).max(y0 - y).max(y - y1))
        });
    }

    /// A disc.
    pub(crate) fn disc(&mut self, c: P2, r: f32, colour: Rgb, alpha: f32) {
        self.paint(
            (c.0 - r, c.1 - r, c.0 + r, c.1 + r),
            colour,
            alpha,
            |x, y| coverage(((x - c.0).powi(2) + (y - c.1).powi(2)).sqrt() - r),
        );
    }

    /// An ellipse with axes along x and y.
    pub(crate) fn ellipse(&mut self, c: P2, rx: f32, ry: f32, colour: Rgb, alpha: f32) {
        let r = rx.min(ry);
        self.paint(
            (c.0 - rx, c.1 - ry, c.0 + rx, c.1 + ry),
            colour,
            alpha,
            |x, y| {
                let q = ((x - c.0) / rx).powi(2) + ((y - c.1) / ry).powi(2);
                coverage((q.sqrt() - 1.0) * r)
            },
        );
    }

    /// A ring (circle outline) of half-width `half_w`.
    pub(crate) fn ring(&mut self, c: P2, r: f32, half_w: f32, colour: Rgb, alpha: f32) {
        let o = r + half_w;
        self.paint(
            (c.0 - o, c.1 - o, c.0 + o, c.1 + o),
            colour,
            alpha,
            |x, y| coverage((((x - c.0).powi(2) + (y - c.1).powi(2)).sqrt() - r).abs() - half_w),
        );
    }

    /// A stroke of half-width `half_w` along a polyline (round caps and joins), blended once.
    pub(crate) fn polyline(&mut self, points: &[P2], half_w: f32, colour: Rgb, alpha: f32) {
        if points.is_empty() {
            return;
        }
        let mut bbox = (f32::MAX, f32::MAX, f32::MIN, f32::MIN);
        for p in points {
            bbox = (
                bbox.0.min(p.0 - half_w),
                bbox.1.min(p.1 - half_w),
                bbox.2.max(p.0 + half_w),
                bbox.3.max(p.1 + half_w),
            );
        }
        let single = [points[0], points[0]];
        let pts = if points.len() == 1 {
            &single[..]
        } else {
            points
        };
        self.paint(bbox, colour, alpha, |x, y| {
            let mut d = f32::MAX;
            for w in pts.windows(2) {
                d = d.min(segment_distance((x, y), w[0], w[1]));
            }
            coverage(d - half_w)
        });
    }

    /// A filled polygon (even-odd rule).
    pub(crate) fn polygon(&mut self, points: &[P2], colour: Rgb, alpha: f32) {
        if points.len() < 3 {
            return;
        }
        let mut bbox = (f32::MAX, f32::MAX, f32::MIN, f32::MIN);
        for p in points {
            bbox = (
                bbox.0.min(p.0),
                bbox.1.min(p.1),
                bbox.2.max(p.0),
                bbox.3.max(p.1),
            );
        }
        let n = points.len();
        self.paint(bbox, colour, alpha, |x, y| {
            let mut inside = false;
            let mut d = f32::MAX;
            for i in 0..n {
                let (a, b) = (points[i], points[(i + 1) % n]);
                if (a.1 > y) != (b.1 > y) && x < a.0 + (y - a.1) * (b.0 - a.0) / (b.1 - a.1) {
                    inside = !inside;
                }
                d = d.min(segment_distance((x, y), a, b));
            }
            coverage(if inside { -d } else { d })
        });
    }

    /// Multiplies every texel by `factor(x, y)` (texel indices).
    pub(crate) fn modulate(&mut self, factor: impl Fn(usize, usize) -> f32) {
        for y in 0..self.height {
            for x in 0..self.width {
                let f = factor(x, y);
                let px = &mut self.pixels[y * self.width + x];
                for c in px.iter_mut() {
                    *c = (*c * f).clamp(0.0, 1.0);
                }
            }
        }
    }

    /// Copies `other` with its top-left corner at texel (x0, y0) (clipped).
    pub(crate) fn blit(&mut self, other: &Canvas, x0: usize, y0: usize) {
        for y in 0..other.height.min(self.height.saturating_sub(y0)) {
            for x in 0..other.width.min(self.width.saturating_sub(x0)) {
                self.pixels[(y0 + y) * self.width + x0 + x] = other.pixels[y * other.width + x];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rectangle_covers_exactly_its_texels() {
        let mut c = Canvas::new(8, 8, [0.0; 3]);
        c.rect(2.0, 2.0, 6.0, 4.0, [1.0; 3], 1.0);
        let lit: usize = c.pixels.iter().filter(|p| p[0] > 0.99).count();
        assert_eq!(lit, 8);
        assert_eq!(c.pixels[2 * 8 + 2], [1.0; 3]);
        assert_eq!(c.pixels[4 * 8 + 2], [0.0; 3]);
    }

    #[test]
    fn disc_area_matches_pi_r_squared() {
        let mut c = Canvas::new(64, 64, [0.0; 3]);
        c.disc((32.0, 32.0), 10.0, [1.0; 3], 1.0);
        let area: f32 = c.pixels.iter().map(|p| p[0]).sum();
        assert!((area - std::f32::consts::PI * 100.0).abs() < 3.0, "{area}");
    }
}
