//! The SURF descriptor (Bay et al. 2008, §4.2), on a patch resampled in the keypoint's frame.
//!
//! A square window of side 20s (s the keypoint's scale), turned to the keypoint's orientation,
//! is split into 4 × 4 sub-regions of 5 × 5 samples each. At every sample the Haar responses of
//! size 2s along the window's axes, dx and dy, are weighted by a Gaussian of σ = 3.3s about the
//! keypoint. Each sub-region contributes (Σdx, Σdy, Σ|dx|, Σ|dy|): 64 values; the extended
//! descriptor splits the sums of dx and |dx| by the sign of dy, and those of dy and |dy| by the
//! sign of dx: 128 values. The vector is normalised to unit length (invariance to contrast).
//!
//! The responses are taken in the window's own frame, as the paper defines them, rather than as
//! axis-aligned box filters turned afterwards: the window is resampled on a 21 × 21 lattice of
//! spacing s, each lattice value being the mean of an s × s box about the lattice point
//! (bilinear in a box-filtered image, so positions and scales are continuous), and the Haar
//! response of a sample is the difference of its 2 × 2 lattice neighbours (a 2s × 2s wavelet).
//! This is the area resampling OpenCV's SURF (the thesis's) performs before its Haar filters.
//!
//! ```text
//!   window frame (orientation θ counter-clockwise on screen):
//!     e_x = ( cos θ, −sin θ)   e_y = ( sin θ, cos θ )   in image (u, v)
//!   lattice (i, j) ∈ 0..=20:  p = keypoint + s·((i − 10)·e_x + (j − 10)·e_y)
//!   sample (i, j) ∈ 0..20 sits between lattice points i, i+1 and j, j+1:
//!     dx = L(i+1, j) + L(i+1, j+1) − L(i, j) − L(i, j+1)
//!     dy = L(i, j+1) + L(i+1, j+1) − L(i, j) − L(i+1, j)
//!   sub-region (col, row) = (⌊i/5⌋, ⌊j/5⌋), stored row-major
//! ```

use super::integral::IntegralImage;
use super::lattice::BoxImages;

/// Samples per side of the window.
const SIDE: usize = 20;
/// Lattice points per side.
const LATTICE: usize = SIDE + 1;

/// The Gaussian weights of the descriptor samples, precomputed once.
#[derive(Debug, Clone)]
pub struct DescriptorPattern {
    weights: [f32; SIDE * SIDE],
}

impl Default for DescriptorPattern {
    fn default() -> Self {
        let mut weights = [0.0f32; SIDE * SIDE];
        let sigma = 3.3f32;
        for row in 0..SIDE {
            for col in 0..SIDE {
                let i = col as f32 - 9.5;
                let j = row as f32 - 9.5;
                weights[row * SIDE + col] = libm::expf(-(i * i + j * j) / (2.0 * sigma * sigma));
            }
        }
        Self { weights }
    }
}

impl DescriptorPattern {
    /// Writes the descriptor of the keypoint at `point` (u, v), scale `scale`, orientation
    /// `orientation_rad` (counter-clockwise on screen) into `out` (64 or 128 values, as
    /// `extended` says), normalised to unit length (all zeros on a flat patch).
    #[allow(clippy::too_many_arguments)]
    pub fn describe(
        &self,
        ii: &IntegralImage,
        boxes: &mut BoxImages,
        point: [f32; 2],
        scale: f32,
        orientation_rad: f32,
        extended: bool,
        out: &mut [f32],
    ) {
        let [x, y] = point;
        let (sin, cos) = (libm::sinf(orientation_rad), libm::cosf(orientation_rad));
        // Lattice steps in image coordinates.
        let (ex_u, ex_v) = (cos * scale, -sin * scale);
        let (ey_u, ey_v) = (sin * scale, cos * scale);
        let mut lattice = [0.0f32; LATTICE * LATTICE];
        let origin = [x - 10.0 * (ex_u + ey_u), y - 10.0 * (ex_v + ey_v)];
        boxes.sample_lattice(
            ii,
            origin,
            [ex_u, ex_v],
            [ey_u, ey_v],
            LATTICE,
            scale,
            &mut lattice,
        );
        // Per band of five sample rows: the eight sums of every sample column (contiguous, so
        // the loop vectorises), then the sums of each sub-region's five columns.
        let mut acc = [[0.0f32; 8]; 16];
        for band in 0..4 {
            let mut columns = [[0.0f32; SIDE]; 8];
            for row in band * 5..band * 5 + 5 {
                let top: &[f32; LATTICE] = lattice[row * LATTICE..(row + 1) * LATTICE]
                    .try_into()
                    .unwrap();
                let bottom: &[f32; LATTICE] = lattice[(row + 1) * LATTICE..(row + 2) * LATTICE]
                    .try_into()
                    .unwrap();
                let weights: &[f32; SIDE] = self.weights[row * SIDE..(row + 1) * SIDE]
                    .try_into()
                    .unwrap();
                for col in 0..SIDE {
                    let (tl, tr, bl, br) = (top[col], top[col + 1], bottom[col], bottom[col + 1]);
                    let w = weights[col];
                    let dx = w * ((tr + br) - (tl + bl));
                    let dy = w * ((bl + br) - (tl + tr));
                    // dx where dy < 0 (else 0), dy where dx < 0: the sign splits, branch-free.
                    let dx_neg = if dy < 0.0 { dx } else { 0.0 };
                    let dy_neg = if dx < 0.0 { dy } else { 0.0 };
                    columns[0][col] += dx_neg;
                    columns[1][col] += dx_neg.abs();
                    columns[2][col] += dx - dx_neg;
                    columns[3][col] += dx.abs() - dx_neg.abs();
                    columns[4][col] += dy_neg;
                    columns[5][col] += dy_neg.abs();
                    columns[6][col] += dy - dy_neg;
                    columns[7][col] += dy.abs() - dy_neg.abs();
                }
            }
            for region_col in 0..4 {
                let a = &mut acc[band * 4 + region_col];
                for (q, column) in columns.iter().enumerate() {
                    a[q] = column[region_col * 5..region_col * 5 + 5].iter().sum();
                }
            }
        }
        if !extended {
            // (Σdx, Σdy, Σ|dx|, Σ|dy|) from the split sums.
            for a in &mut acc {
                *a = [
                    a[0] + a[2],
                    a[4] + a[6],
                    a[1] + a[3],
                    a[5] + a[7],
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                ];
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
