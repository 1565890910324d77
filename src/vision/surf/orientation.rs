//! The dominant orientation of a keypoint (Bay et al. 2008, §4.1).
//!
//! Haar responses of size 4s are sampled every s pixels inside a disc of radius 6s (s the
//! keypoint's scale) and weighted by a Gaussian of σ = 2s. A window of π/3 slides round the
//! circle of response directions; the longest sum of the responses inside a window gives the
//! orientation. Directions are binned into 72 bins of 5° before sliding, so that the window
//! moves in 5° steps (the sum itself, and so the angle, is not quantised).
//!
//! The angle returned is counter-clockwise as seen on screen, from +u (CONVENTIONS.md):
//! `atan2(−Σdy, Σdx)` with v pointing down.

use super::haar::HaarSampler;
use super::integral::IntegralImage;

const BINS: usize = 72;
/// The window, π/3, in bins.
const WINDOW_BINS: usize = BINS / 6;
/// Sample radius in units of the scale.
const RADIUS: i32 = 6;

/// Offsets (in units of the scale) and Gaussian weights of the orientation samples.
#[derive(Debug, Clone)]
pub struct OrientationPattern {
    samples: Vec<(f32, f32, f32)>,
}

impl Default for OrientationPattern {
    fn default() -> Self {
        let mut samples = Vec::new();
        for j in -RADIUS..=RADIUS {
            for i in -RADIUS..=RADIUS {
                if i * i + j * j < RADIUS * RADIUS {
                    // σ = 2 (in units of s).
                    let w = libm::expf(-((i * i + j * j) as f32) / (2.0 * 4.0));
                    samples.push((i as f32, j as f32, w));
                }
            }
        }
        Self { samples }
    }
}

impl OrientationPattern {
    /// The orientation (radians, counter-clockwise on screen from +u) of a keypoint at (x, y)
    /// with scale `scale` (pixels).
    pub fn orientation(&self, ii: &IntegralImage, x: f32, y: f32, scale: f32) -> f32 {
        let r = (2.0 * scale).round().max(1.0) as usize;
        let haar = HaarSampler::new(ii, r);
        let mut bins = [(0.0f32, 0.0f32); BINS];
        let to_bin = BINS as f32 / std::f32::consts::TAU;
        for &(i, j, w) in &self.samples {
            let (hx, hy) = haar.at(x + i * scale, y + j * scale);
            if hx == 0.0 && hy == 0.0 {
                continue;
            }
            let (gx, gy) = (hx * w, hy * w);
            // Screen angle of the response in [0, 2π).
            let mut a = fast_atan2(-gy, gx);
            if a < 0.0 {
                a += std::f32::consts::TAU;
            }
            let b = ((a * to_bin) as usize).min(BINS - 1);
            bins[b].0 += gx;
            bins[b].1 += gy;
        }
        // Slide the window round the circle with a running sum.
        let (mut sx, mut sy) = (0.0f32, 0.0f32);
        for bin in &bins[..WINDOW_BINS] {
            sx += bin.0;
            sy += bin.1;
        }
        let (mut best, mut best_x, mut best_y) = (sx * sx + sy * sy, sx, sy);
        for start in 1..BINS {
            let leaving = bins[start - 1];
            let entering = bins[(start + WINDOW_BINS - 1) % BINS];
            sx += entering.0 - leaving.0;
            sy += entering.1 - leaving.1;
            let m = sx * sx + sy * sy;
            if m > best {
                (best, best_x, best_y) = (m, sx, sy);
            }
        }
        if best == 0.0 {
            return 0.0;
        }
        libm::atan2f(-best_y, best_x)
    }
}

/// atan2 by a minimax polynomial on [0, 1] and octant folding; |error| ≤ 1e-5 rad (plus f32 rounding). Pure
/// arithmetic, so results do not depend on the platform's maths library.
#[inline(always)]
pub fn fast_atan2(y: f32, x: f32) -> f32 {
    use std::f32::consts::{FRAC_PI_2, PI};
    let (ax, ay) = (x.abs(), y.abs());
    if ax == 0.0 && ay == 0.0 {
        return 0.0;
    }
    let (num, den, swapped) = if ay > ax {
        (ax, ay, true)
    } else {
        (ay, ax, false)
    };
    let t = num / den;
    let t2 = t * t;
    // Abramowitz & Stegun 4.4.49: |error| ≤ 1e-5 on [0, 1].
    let p = t
        * (0.999_866
            + t2 * (-0.330_299_5 + t2 * (0.180_141 + t2 * (-0.085_133 + t2 * 0.020_835_1))));
    let mut a = if swapped { FRAC_PI_2 - p } else { p };
    if x < 0.0 {
        a = PI - a;
    }
    if y < 0.0 { -a } else { a }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_atan2_is_within_2e_5_of_atan2_all_round() {
        let mut worst = 0.0f64;
        for k in 0..10_000 {
            let a = k as f64 / 10_000.0 * std::f64::consts::TAU - std::f64::consts::PI;
            for r in [0.01f64, 1.0, 300.0] {
                let (y, x) = ((r * a.sin()) as f32, (r * a.cos()) as f32);
                let got = fast_atan2(y, x) as f64;
                let want = (y as f64).atan2(x as f64);
                let mut d = (got - want).abs();
                if d > std::f64::consts::PI {
                    d = std::f64::consts::TAU - d;
                }
                worst = worst.max(d);
            }
        }
        assert!(worst < 2e-5, "worst error {worst}");
    }
}
