//! Shared fixtures of the vision tests: seeded synthetic textures, anti-aliased warps of them, observations.
#![allow(dead_code)]

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A greyscale image in f32 (0–255), row-major.
#[derive(Debug, Clone)]
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub pixels: Vec<f32>,
}

impl Image {
    /// Rounds to 8 bits.
    pub fn to_u8(&self) -> Vec<u8> {
        self.pixels
            .iter()
            .map(|&p| p.round().clamp(0.0, 255.0) as u8)
            .collect()
    }

    /// Bilinear sample at continuous pixel coordinates (pixel centres at i + 0.5), edges
    /// replicated.
    pub fn sample(&self, u: f32, v: f32) -> f32 {
        let x = (u - 0.5).clamp(0.0, (self.width - 1) as f32);
        let y = (v - 0.5).clamp(0.0, (self.height - 1) as f32);
        let (x0, y0) = (x.floor() as usize, y.floor() as usize);
        let (x1, y1) = ((x0 + 1).min(self.width - 1), (y0 + 1).min(self.height - 1));
        let (fx, fy) = (x - x0 as f32, y - y0 as f32);
        let p = |x: usize, y: usize| self.pixels[y * self.width + x];
        let top = p(x0, y0) * (1.0 - fx) + p(x1, y0) * fx;
        let bottom = p(x0, y1) * (1.0 - fx) + p(x1, y1) * fx;
        top * (1.0 - fy) + bottom * fy
    }
}

/// A smooth random texture: a gradient, Gaussian blobs of many sizes, and soft-edged
/// rectangles and ellipses, from a seeded ChaCha generator.
pub fn texture(width: usize, height: usize, seed: u64) -> Image {
    texture_scaled(width, height, seed, 1)
}

/// The texture of [`texture`] drawn `factor` times larger (`factor·width × factor·height`,
/// every position and size scaled), for anti-aliased rendering with [`render`].
pub fn texture_scaled(width: usize, height: usize, seed: u64, factor: usize) -> Image {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let k = factor as f32;
    let (base_w, base_h) = (width, height);
    let (width, height) = (width * factor, height * factor);
    let mut pixels = vec![0.0f32; width * height];
    let (gx, gy) = (
        rng.random_range(-0.2..0.2f32) / k,
        rng.random_range(-0.2..0.2f32) / k,
    );
    for y in 0..height {
        for x in 0..width {
            pixels[y * width + x] = 128.0
                + gx * (x as f32 - width as f32 / 2.0)
                + gy * (y as f32 - height as f32 / 2.0);
        }
    }
    let area = (base_w * base_h) as f32;
    // Soft shapes.
    let n_shapes = (area / 1500.0) as usize + 4;
    for _ in 0..n_shapes {
        let cx = rng.random_range(0.0..base_w as f32) * k;
        let cy = rng.random_range(0.0..base_h as f32) * k;
        let (a, b) = (
            rng.random_range(4.0..22.0f32) * k,
            rng.random_range(4.0..22.0f32) * k,
        );
        let angle = rng.random_range(0.0..std::f32::consts::PI);
        let amp = rng.random_range(-70.0..70.0f32);
        let ellipse = rng.random_bool(0.5);
        let (c, s) = (angle.cos(), angle.sin());
        let r = a.max(b) + 3.0 * k;
        let (xs, ys) = (span(cx, r, width), span(cy, r, height));
        for y in ys {
            for x in xs.clone() {
                let (dx, dy) = (x as f32 + 0.5 - cx, y as f32 + 0.5 - cy);
                let (p, q) = (c * dx + s * dy, -s * dx + c * dy);
                // Signed distance (approximate), negative inside.
                let d = if ellipse {
                    ((p / a).powi(2) + (q / b).powi(2)).sqrt() * a.min(b) - a.min(b)
                } else {
                    (p.abs() - a).max(q.abs() - b)
                };
                let t = (0.5 - d / (1.5 * k)).clamp(0.0, 1.0);
                pixels[y * width + x] += amp * t * t * (3.0 - 2.0 * t);
            }
        }
    }
    // Strokes: thick soft line segments of random direction.
    let n_strokes = (area / 700.0) as usize;
    for _ in 0..n_strokes {
        let (x0, y0) = (
            rng.random_range(0.0..base_w as f32) * k,
            rng.random_range(0.0..base_h as f32) * k,
        );
        let angle = rng.random_range(0.0..std::f32::consts::TAU);
        let len = rng.random_range(6.0..30.0f32) * k;
        let half = rng.random_range(0.8..3.5f32) * k;
        let amp = rng.random_range(-60.0..60.0f32);
        let (dx, dy) = (angle.cos(), angle.sin());
        let r = len + half + 2.0 * k;
        let (xs, ys) = (span(x0, r, width), span(y0, r, height));
        for y in ys {
            for x in xs.clone() {
                let (px, py) = (x as f32 + 0.5 - x0, y as f32 + 0.5 - y0);
                let t = (px * dx + py * dy).clamp(0.0, len);
                let d = (px - t * dx).hypot(py - t * dy) - half;
                let t = (0.5 - d / (1.2 * k)).clamp(0.0, 1.0);
                pixels[y * width + x] += amp * t * t * (3.0 - 2.0 * t);
            }
        }
    }
    // Blobs.
    let n_blobs = (area / 300.0) as usize;
    for _ in 0..n_blobs {
        let cx = rng.random_range(0.0..base_w as f32) * k;
        let cy = rng.random_range(0.0..base_h as f32) * k;
        let sigma = rng.random_range(1.2..6.0f32) * k;
        let amp = rng.random_range(-60.0..60.0f32);
        add_blob(&mut pixels, width, height, cx, cy, sigma, amp);
    }
    for p in &mut pixels {
        *p = p.clamp(0.0, 255.0);
    }
    Image {
        width,
        height,
        pixels,
    }
}

/// Adds a Gaussian blob of standard deviation `sigma` centred at (cx, cy), evaluated at the
/// pixel centres.
pub fn add_blob(
    pixels: &mut [f32],
    width: usize,
    height: usize,
    cx: f32,
    cy: f32,
    sigma: f32,
    amp: f32,
) {
    let r = 4.0 * sigma;
    let (xs, ys) = (span(cx, r, width), span(cy, r, height));
    for y in ys {
        for x in xs.clone() {
            let (dx, dy) = (x as f32 + 0.5 - cx, y as f32 + 0.5 - cy);
            pixels[y * width + x] += amp * (-(dx * dx + dy * dy) / (2.0 * sigma * sigma)).exp();
        }
    }
}

/// A 2-D similarity/affine map of pixel coordinates: p' = A·p + t.
#[derive(Debug, Clone, Copy)]
pub struct Affine {
    pub a: [[f32; 2]; 2],
    pub t: [f32; 2],
}

impl Affine {
    pub fn identity() -> Self {
        Self {
            a: [[1.0, 0.0], [0.0, 1.0]],
            t: [0.0, 0.0],
        }
    }

    /// Scaling by `zoom` about (cx, cy).
    pub fn zoom_about(zoom: f32, cx: f32, cy: f32) -> Self {
        Self {
            a: [[zoom, 0.0], [0.0, zoom]],
            t: [cx - zoom * cx, cy - zoom * cy],
        }
    }

    /// A shift by (dx, dy).
    pub fn shift(dx: f32, dy: f32) -> Self {
        Self {
            a: [[1.0, 0.0], [0.0, 1.0]],
            t: [dx, dy],
        }
    }

    /// Rotation by `angle_rad` counter-clockwise on screen and scaling by `zoom`, about (cx, cy).
    pub fn rotate_zoom_about(angle_rad: f32, zoom: f32, cx: f32, cy: f32) -> Self {
        // Counter-clockwise on screen with v down: (du, dv) → (c·du + s·dv, −s·du + c·dv).
        let (s, c) = angle_rad.sin_cos();
        let a = [[zoom * c, zoom * s], [-zoom * s, zoom * c]];
        let t = [
            cx - a[0][0] * cx - a[0][1] * cy,
            cy - a[1][0] * cx - a[1][1] * cy,
        ];
        Self { a, t }
    }

    pub fn apply(&self, u: f32, v: f32) -> (f32, f32) {
        (
            self.a[0][0] * u + self.a[0][1] * v + self.t[0],
            self.a[1][0] * u + self.a[1][1] * v + self.t[1],
        )
    }

    pub fn inverse(&self) -> Self {
        let [[a, b], [c, d]] = self.a;
        let det = a * d - b * c;
        let ai = [[d / det, -b / det], [-c / det, a / det]];
        let t = [
            -(ai[0][0] * self.t[0] + ai[0][1] * self.t[1]),
            -(ai[1][0] * self.t[0] + ai[1][1] * self.t[1]),
        ];
        Self { a: ai, t }
    }

    /// The scale factor (square root of the determinant).
    pub fn scale(&self) -> f32 {
        (self.a[0][0] * self.a[1][1] - self.a[0][1] * self.a[1][0])
            .abs()
            .sqrt()
    }
}

/// The image `src` seen through `map` (a pixel of the result at p shows `src` at map⁻¹(p)),
/// `width × height`, bilinear, then `gain·x + offset` for a brightness change.
pub fn warp(
    src: &Image,
    map: Affine,
    width: usize,
    height: usize,
    gain: f32,
    offset: f32,
) -> Image {
    let inv = map.inverse();
    let mut pixels = vec![0.0f32; width * height];
    for y in 0..height {
        for x in 0..width {
            let (u, v) = inv.apply(x as f32 + 0.5, y as f32 + 0.5);
            pixels[y * width + x] = (gain * src.sample(u, v) + offset).clamp(0.0, 255.0);
        }
    }
    Image {
        width,
        height,
        pixels,
    }
}

/// Renders `hi` (a texture drawn `factor` times larger) seen through `map` at `width × height`:
/// each pixel averages `factor × factor` bilinear samples (anti-aliased, so that a zoom-out
/// does not alias), then `gain·x + offset`.
pub fn render(
    hi: &Image,
    factor: usize,
    map: Affine,
    width: usize,
    height: usize,
    gain: f32,
    offset: f32,
) -> Image {
    let inv = map.inverse();
    let mut out = render_with(hi, factor, |u, v| inv.apply(u, v), width, height);
    for p in &mut out.pixels {
        *p = (gain * *p + offset).clamp(0.0, 255.0);
    }
    out
}

/// Renders `hi` (drawn `factor` times larger) at `width × height`, where output position
/// (u, v) shows the drawing at `source(u, v)` (in the drawing's unscaled pixels), anti-aliased.
pub fn render_with(
    hi: &Image,
    factor: usize,
    source: impl Fn(f32, f32) -> (f32, f32),
    width: usize,
    height: usize,
) -> Image {
    let k = factor as f32;
    let mut pixels = vec![0.0f32; width * height];
    for y in 0..height {
        for x in 0..width {
            let mut sum = 0.0;
            for sy in 0..factor {
                for sx in 0..factor {
                    let (u, v) = source(
                        x as f32 + (sx as f32 + 0.5) / k,
                        y as f32 + (sy as f32 + 0.5) / k,
                    );
                    sum += hi.sample(u * k, v * k);
                }
            }
            pixels[y * width + x] = (sum / (k * k)).clamp(0.0, 255.0);
        }
    }
    Image {
        width,
        height,
        pixels,
    }
}

/// An observation of a level, still robot (head straight, gravity straight down) carrying
/// `image` as its camera frame.
pub fn observation(frame: u32, image: &Image) -> aibo_nav::robot::Observation {
    aibo_nav::robot::Observation {
        frame,
        timestamp_ms: frame * 33,
        head: Default::default(),
        ir: Default::default(),
        accel_m_per_s2: [0.0, 0.0, -9.81],
        image: Some(
            aibo_nav::robot::GrayFrame::new(image.width as u32, image.height as u32, image.to_u8())
                .expect("sizes match"),
        ),
    }
}

/// `image` plus seeded Gaussian noise of standard deviation `sigma` grey levels.
pub fn with_noise(image: &Image, sigma: f32, seed: u64) -> Image {
    use rand_distr::{Distribution, Normal};
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let normal = Normal::new(0.0f32, sigma).expect("valid sigma");
    Image {
        width: image.width,
        height: image.height,
        pixels: image
            .pixels
            .iter()
            .map(|p| (p + normal.sample(&mut rng)).clamp(0.0, 255.0))
            .collect(),
    }
}
/// A texture of smooth anisotropic Gaussian blobs of many sizes, orientations and contrasts
/// (the structures SURF's Hessian responds to), drawn `factor` times larger.
pub fn blob_texture_scaled(width: usize, height: usize, seed: u64, factor: usize) -> Image {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let k = factor as f32;
    let (w, h) = (width * factor, height * factor);
    let mut pixels = vec![128.0f32; w * h];
    let n = (width * height) as f32 / 90.0;
    for _ in 0..n as usize {
        let cx = rng.random_range(-10.0..width as f32 + 10.0) * k;
        let cy = rng.random_range(-10.0..height as f32 + 10.0) * k;
        // Log-uniform sizes, 1.5 to 9 px, elongation up to 3.
        let s = libm::expf(rng.random_range(libm::logf(1.5)..libm::logf(9.0))) * k;
        let e = rng.random_range(1.0..3.0f32);
        let (sa, sb) = (s * e.sqrt(), s / e.sqrt());
        let angle = rng.random_range(0.0..std::f32::consts::PI);
        let amp = rng.random_range(-70.0..70.0f32);
        let (c, sn) = (angle.cos(), angle.sin());
        let r = 3.5 * sa;
        let (xs, ys) = (span(cx, r, w), span(cy, r, h));
        for y in ys {
            for x in xs.clone() {
                let (dx, dy) = (x as f32 + 0.5 - cx, y as f32 + 0.5 - cy);
                let (p, q) = (c * dx + sn * dy, -sn * dx + c * dy);
                pixels[y * w + x] +=
                    amp * (-(p * p / (2.0 * sa * sa) + q * q / (2.0 * sb * sb))).exp();
            }
        }
    }
    for p in &mut pixels {
        *p = p.clamp(0.0, 255.0);
    }
    Image {
        width: w,
        height: h,
        pixels,
    }
}

/// The pixel indices within `radius` of `centre` on an axis of `len` pixels, clamped to it.
fn span(centre: f32, radius: f32, len: usize) -> std::ops::Range<usize> {
    let start = (centre - radius).floor().max(0.0) as usize;
    let end = ((centre + radius).ceil().max(0.0) as usize).min(len);
    start..end
}
