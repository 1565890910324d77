//! The SURF descriptor (Bay et al. 2008, §4.2).
//!
//! A square window of side 20s (s the keypoint's scale), turned to the keypoint's orientation,
//! is split into 4 × 4 sub-regions of 5 × 5 samples each. At every sample, Haar responses of
//! size 2s are taken along the image axes and turned into the window's frame (dx along the
//! window's x, dy along its y), weighted by a Gaussian of σ = 3.3s about the keypoint. Each
//! sub-region contributes (Σdx, Σdy, Σ|dx|, Σ|dy|): 64 values; the extended descriptor splits
//! the sums of dx and |dx| by the sign of dy, and those of dy and |dy| by the sign of dx: 128
//! values. The vector is normalised to unit length (invariance to contrast).
//!
//! ```text
//!   window frame (orientation θ counter-clockwise on screen):
//!     e_x = ( cos θ, −sin θ)   e_y = ( sin θ, cos θ )   in image (u, v)
//!   sample (i, j), i, j ∈ {−9.5, …, 9.5}:   p = keypoint + s·(i·e_x + j·e_y)
//!   sub-region (col, row) = (⌊(i + 10)/5⌋, ⌊(j + 10)/5⌋), stored row-major
//! ```

use super::haar::HaarSampler;
use super::integral::IntegralImage;

/// Samples per side of the window.
const SIDE: usize = 20;

/// The sample offsets and Gaussian weights of the descriptor window, precomputed once.
#[derive(Debug, Clone)]
pub struct DescriptorPattern {
    /// (i, j, weight, sub-region index) per sample.
    samples: Vec<(f32, f32, f32, u8)>,
}

impl Default for DescriptorPattern {
    fn default() -> Self {
        let mut samples = Vec::with_capacity(SIDE * SIDE);
        let sigma = 3.3f32;
        for row in 0..SIDE {
            for col in 0..SIDE {
                let i = col as f32 - 9.5;
                let j = row as f32 - 9.5;
                let w = libm::expf(-(i * i + j * j) / (2.0 * sigma * sigma));
                let region = (row / 5) * 4 + col / 5;
                samples.push((i, j, w, region as u8));
            }
        }
        Self { samples }
    }
}

impl DescriptorPattern {
    /// Writes the descriptor of the keypoint at `point` (u, v), scale `scale`, orientation
    /// `orientation_rad` (counter-clockwise on screen) into `out` (64 or 128 values, as
    /// `extended` says), normalised to unit length (all zeros on a flat patch).
    pub fn describe(
        &self,
        ii: &IntegralImage,
        point: [f32; 2],
        scale: f32,
        orientation_rad: f32,
        extended: bool,
        out: &mut [f32],
    ) {
        let [x, y] = point;
        let r = scale.round().max(1.0) as usize;
        let haar = HaarSampler::new(ii, r);
        let (sin, cos) = (libm::sinf(orientation_rad), libm::cosf(orientation_rad));
        // Window axes in image coordinates, scaled by s.
        let (ex_u, ex_v) = (cos * scale, -sin * scale);
        let (ey_u, ey_v) = (sin * scale, cos * scale);
        let mut acc = [[0.0f32; 8]; 16];
        for &(i, j, w, region) in &self.samples {
            let u = x + i * ex_u + j * ey_u;
            let v = y + i * ex_v + j * ey_v;
            let (hx, hy) = haar.at(u, v);
            // Responses in the window's frame: projections on e_x and e_y.
            let dx = w * (hx * cos - hy * sin);
            let dy = w * (hx * sin + hy * cos);
            let a = &mut acc[region as usize];
            if extended {
                let k = if dy < 0.0 { 0 } else { 2 };
                a[k] += dx;
                a[k + 1] += dx.abs();
                let k = if dx < 0.0 { 4 } else { 6 };
                a[k] += dy;
                a[k + 1] += dy.abs();
            } else {
                a[0] += dx;
                a[1] += dy;
                a[2] += dx.abs();
                a[3] += dy.abs();
            }
        }
        let per_region = if extended { 8 } else { 4 };
        debug_assert_eq!(out.len(), 16 * per_region);
        for (chunk, a) in out.chunks_exact_mut(per_region).zip(&acc) {
            chunk.copy_from_slice(&a[..per_region]);
        }
        let norm2: f32 = out.iter().map(|v| v * v).sum();
        if norm2 > 0.0 {
            let inv = 1.0 / norm2.sqrt();
            for v in out.iter_mut() {
                *v *= inv;
            }
        }
    }
}
