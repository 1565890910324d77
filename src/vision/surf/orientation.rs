//! The dominant orientation of a keypoint (Bay et al. 2008, §4.1).
//!
//! Haar responses of size 4s are sampled every s pixels inside a disc of radius 6s (s the
//! keypoint's scale) and weighted by a Gaussian of σ = 2s. A window of π/3 slides round the
//! circle of response directions; the longest sum of the responses inside a window gives the
//! orientation. Directions are binned into 72 bins of 5° before sliding, so that the window
//! moves in 5° steps (the sum itself, and so the angle, is not quantised).
//!
//! The responses come from a 15 × 15 lattice of s × s box means about the keypoint (see
//! [`super::lattice`]): positions and scales are continuous, not rounded to whole pixels, which
//! halves the orientation error under rotation and scaling. A sample at ((i + ½)s, (j + ½)s)
//! takes the 4 × 4 cells about it: dx = right two columns − left two, dy = lower two rows −
//! upper two.
//!
//! The angle returned is counter-clockwise as seen on screen, from +u (CONVENTIONS.md):
//! `atan2(−Σdy, Σdx)` with v pointing down.

use super::integral::IntegralImage;
use super::lattice::BoxImages;

const BINS: usize = 72;
/// The window, π/3, in bins.
const WINDOW_BINS: usize = BINS / 6;
/// Sample radius in units of the scale.
const RADIUS: i32 = 6;
/// Lattice points per side: cells −7..=7 in units of the scale.
const SIDE: usize = 15;

/// Samples per side of the square that holds the disc.
const GRID: usize = 2 * RADIUS as usize;

/// Gaussian weights of the orientation samples on a 12 × 12 grid (0 outside the disc).
#[derive(Debug, Clone)]
pub struct OrientationPattern {
    weights: [[f32; GRID]; GRID],
}

impl Default for OrientationPattern {
    fn default() -> Self {
        let mut weights = [[0.0f32; GRID]; GRID];
        for (j, row) in weights.iter_mut().enumerate() {
            for (i, w) in row.iter_mut().enumerate() {
                let (x, y) = (i as f32 - 5.5, j as f32 - 5.5);
                let d2 = x * x + y * y;
                if d2 < (RADIUS * RADIUS) as f32 {
                    // σ = 2 (in units of s).
                    *w = libm::expf(-d2 / (2.0 * 4.0));
                }
            }
        }
        Self { weights }
    }
}

impl OrientationPattern {
    /// The orientation (radians, counter-clockwise on screen from +u) of a keypoint at (x, y)
    /// with scale `scale` (pixels).
    pub fn orientation(
        &self,
        ii: &IntegralImage,
        boxes: &mut BoxImages,
        x: f32,
        y: f32,
        scale: f32,
    ) -> f32 {
        let mut lattice = [0.0f32; SIDE * SIDE];
        let half = (SIDE / 2) as f32;
        boxes.sample_lattice(
            ii,
            [x - half * scale, y - half * scale],
            [scale, 0.0],
            [0.0, scale],
            SIDE,
            scale,
            &mut lattice,
        );
        // 2-D prefix sums of the cells: rect(c0..c1, r0..r1) in four reads.
        const P: usize = SIDE + 1;
        let mut prefix = [[0.0f32; P]; P];
        for r in 0..SIDE {
            let mut run = 0.0f32;
            for c in 0..SIDE {
                run += lattice[r * SIDE + c];
                prefix[r + 1][c + 1] = prefix[r][c + 1] + run;
            }
        }
        let mut bins = [(0.0f32, 0.0f32); BINS];
        let to_bin = BINS as f32 / std::f32::consts::TAU;
        for (r, weights) in self.weights.iter().enumerate() {
            // Sample (c, r) takes cells c..c+4, r..r+4: right half − left half, lower − upper.
            let (p0, p2, p4) = (&prefix[r], &prefix[r + 2], &prefix[r + 4]);
            let mut gx = [0.0f32; GRID];
            let mut gy = [0.0f32; GRID];
            let mut angle = [0.0f32; GRID];
            for c in 0..GRID {
                let hx = (p4[c + 4] - p0[c + 4]) - 2.0 * (p4[c + 2] - p0[c + 2]) + (p4[c] - p0[c]);
                let hy = (p4[c + 4] - p4[c]) - 2.0 * (p2[c + 4] - p2[c]) + (p0[c + 4] - p0[c]);
                gx[c] = hx * weights[c];
                gy[c] = hy * weights[c];
                // Screen angle in [0, 2π).
                let a = fast_atan2(-gy[c], gx[c]);
                angle[c] = if a < 0.0 {
                    a + std::f32::consts::TAU
                } else {
                    a
                };
            }
            for c in 0..GRID {
                let b = ((angle[c] * to_bin) as usize).min(BINS - 1);
                bins[b].0 += gx[c];
                bins[b].1 += gy[c];
            }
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
    // Branch-free (selects), so that loops over it vectorise.
    let (ax, ay) = (x.abs(), y.abs());
    let (lo, hi) = (ax.min(ay), ax.max(ay));
    let t = if hi > 0.0 { lo / hi } else { 0.0 };
    let t2 = t * t;
    // Abramowitz & Stegun 4.4.49: |error| ≤ 1e-5 on [0, 1].
    let p = t
        * (0.999_866
            + t2 * (-0.330_299_5 + t2 * (0.180_141 + t2 * (-0.085_133 + t2 * 0.020_835_1))));
    let a = if ay > ax { FRAC_PI_2 - p } else { p };
    let a = if x < 0.0 { PI - a } else { a };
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
