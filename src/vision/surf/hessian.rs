//! Box-filter Hessian responses over the scale space (Bay et al. 2008, §3.2–3.3).
//!
//! A layer holds `det(H) = Dxx·Dyy − (0.9·Dxy)²` of one filter size `L` (a multiple of 3, with
//! lobe `l = L/3`), sampled every `step` pixels. The 9×9 filter (`l = 3`) approximates
//! second-order Gaussian derivatives at σ = 1.2; a filter of size `L` stands for σ = 1.2·L/9.
//!
//! ```text
//!    Dyy (L = 9)          Dxx = Dyyᵀ           Dxy
//!    . ░ ░ ░ ░ ░ .        . . . . . . . . .    . . . . . . . . .
//!    . ░ +1 lobe ░ .      ░ ░ ░ █ █ █ ░ ░ ░    . ░ ░ ░ . ▓ ▓ ▓ .
//!    . █ −2 lobe █ .      ░ +1 █−2█ +1 ░ ░    . ░+1 ░ . ▓−1 ▓ .
//!    . ░ +1 lobe ░ .      ░ ░ ░ █ █ █ ░ ░ ░    . ░ ░ ░ . ▓ ▓ ▓ .
//!                                              . . . . x . . . .
//!    (2l−1 wide,                               . ▓ ▓ ▓ . ░ ░ ░ .   (four l×l squares,
//!     three lobes l tall)                      . ▓−1 ▓ . ░+1 ░ .    one pixel apart)
//! ```
//!
//! Responses are normalised by the filter's area `L²` (and intensities by 255), so that they can
//! be compared across scales. Only samples whose whole filter lies inside the image get a
//! response; the rest of a layer is 0.
//!
//! Each row of a layer is computed from three temporary rows of column sums (`V`, `W`, `Z`
//! below), after which every response is a handful of reads from contiguous memory: the loops
//! vectorise, and no box is read twice.

use super::integral::IntegralImage;

/// The relative weight of `Dxy` in the determinant (Bay et al. 2008, eq. 4).
pub const DXY_WEIGHT: f32 = 0.9;

/// One layer of the scale space: the determinant of the box-filter Hessian of one filter size.
#[derive(Debug, Clone, Default)]
pub struct ResponseLayer {
    /// Filter size `L` in pixels (9, 15, 21, …).
    pub filter_size: usize,
    /// Sampling step in pixels (1 in the first octave, doubling per octave).
    pub step: usize,
    /// Samples per row: sample `i` is centred on pixel column `i·step`.
    pub grid_width: usize,
    /// Sample rows.
    pub grid_height: usize,
    /// First and last sample column with a full filter inside the image (empty when `first > last`).
    pub valid_columns: (usize, usize),
    /// First and last sample row with a full filter inside the image.
    pub valid_rows: (usize, usize),
    /// `grid_height × grid_width` determinants, row-major (0 outside the valid samples).
    pub data: Vec<f32>,
}

/// Reusable temporary rows of column sums.
#[derive(Debug, Clone, Default)]
pub struct HessianScratch {
    v: Vec<i32>,
    w: Vec<i32>,
    z: Vec<i32>,
}

impl ResponseLayer {
    /// The determinant at sample (i, j), 0 outside the grid.
    #[inline]
    pub fn at(&self, i: usize, j: usize) -> f32 {
        self.data[j * self.grid_width + i]
    }

    /// Whether any sample has a full filter inside the image.
    pub fn is_empty(&self) -> bool {
        self.valid_columns.0 > self.valid_columns.1 || self.valid_rows.0 > self.valid_rows.1
    }

    /// Computes this layer for filter size `filter_size` (a multiple of 3, odd lobe) and sampling
    /// `step`, reusing the layer's memory.
    pub fn compute(
        &mut self,
        ii: &IntegralImage,
        filter_size: usize,
        step: usize,
        scratch: &mut HessianScratch,
    ) {
        let (w, h) = (ii.width(), ii.height());
        self.filter_size = filter_size;
        self.step = step;
        self.grid_width = w.div_ceil(step);
        self.grid_height = h.div_ceil(step);
        self.data.clear();
        self.data.resize(self.grid_width * self.grid_height, 0.0);
        let b = (filter_size - 1) / 2;
        self.valid_columns = valid_range(w, b, step);
        self.valid_rows = valid_range(h, b, step);
        if self.is_empty() {
            return;
        }
        let l = filter_size / 3;
        let half = (l - 1) / 2;
        let inv_area = 1.0 / (filter_size as f32 * filter_size as f32 * 255.0);
        let (i0, i1) = self.valid_columns;
        let (j0, j1) = self.valid_rows;
        let n = i1 - i0 + 1;
        // Column boundaries the filters read: [x_first − b, x_last + b + 1], all within [0, w].
        let c0 = i0 * step - b;
        let c1 = i1 * step + b + 1;
        let width_c = c1 - c0 + 1;
        for buf in [&mut scratch.v, &mut scratch.w, &mut scratch.z] {
            buf.clear();
            buf.resize(width_c, 0);
        }
        let data = ii.data();
        let row = |y: usize| {
            let start = ii.index(c0 as isize, y as isize);
            &data[start..start + width_c]
        };
        for j in j0..=j1 {
            let y = j * step;
            // V(c): column sums over Dxx's rows [y − l + 1, y + l).
            {
                let (top, bottom) = (row(y + 1 - l), row(y + l));
                for ((v, &t), &bo) in scratch.v.iter_mut().zip(top).zip(bottom) {
                    *v = bo.wrapping_sub(t);
                }
            }
            // W(c): Dyy's lobes, rows [y − b, y + b + 1) minus 3 × rows [y − half, y + half + 1).
            {
                let (a0, a1) = (row(y - b), row(y + b + 1));
                let (m0, m1) = (row(y - half), row(y + half + 1));
                for ((((wv, &a0), &a1), &m0), &m1) in
                    scratch.w.iter_mut().zip(a0).zip(a1).zip(m0).zip(m1)
                {
                    *wv = a1
                        .wrapping_sub(a0)
                        .wrapping_sub(3i32.wrapping_mul(m1.wrapping_sub(m0)));
                }
            }
            // Z(c): upper band rows [y − l, y) minus lower band rows [y + 1, y + l + 1).
            {
                let (u0, u1) = (row(y - l), row(y));
                let (d0, d1) = (row(y + 1), row(y + l + 1));
                for ((((z, &u0), &u1), &d0), &d1) in
                    scratch.z.iter_mut().zip(u0).zip(u1).zip(d0).zip(d1)
                {
                    *z = u1.wrapping_sub(u0).wrapping_sub(d1.wrapping_sub(d0));
                }
            }
            let out_start = j * self.grid_width + i0;
            let out = &mut self.data[out_start..out_start + n];
            // Offsets into the temporary rows, relative to the column boundary x − c0.
            // x − c0 = (i − i0)·step + b, so every read below stays inside [0, width_c).
            let (v, wr, z) = (&scratch.v[..], &scratch.w[..], &scratch.z[..]);
            if step == 1 {
                // Contiguous: shifted slices of equal length, so the loop vectorises.
                let vx1 = &v[2 * b + 1..2 * b + 1 + n];
                let vx0 = &v[..n];
                let vm1 = &v[b + half + 1..b + half + 1 + n];
                let vm0 = &v[b - half..b - half + n];
                let wy1 = &wr[b + l..b + l + n];
                let wy0 = &wr[b + 1 - l..b + 1 - l + n];
                let z0 = &z[b..b + n];
                let zl = &z[b - l..b - l + n];
                let zr = &z[b + l + 1..b + l + 1 + n];
                let z1 = &z[b + 1..b + 1 + n];
                for k in 0..n {
                    let dxx = vx1[k]
                        .wrapping_sub(vx0[k])
                        .wrapping_sub(3i32.wrapping_mul(vm1[k].wrapping_sub(vm0[k])));
                    let dyy = wy1[k].wrapping_sub(wy0[k]);
                    let dxy = z0[k]
                        .wrapping_sub(zl[k])
                        .wrapping_sub(zr[k])
                        .wrapping_add(z1[k]);
                    out[k] = determinant(dxx, dyy, dxy, inv_area);
                }
            } else {
                for (k, o) in out.iter_mut().enumerate() {
                    let x = k * step + b;
                    let dxx = v[x + b + 1]
                        .wrapping_sub(v[x - b])
                        .wrapping_sub(3i32.wrapping_mul(v[x + half + 1].wrapping_sub(v[x - half])));
                    let dyy = wr[x + l].wrapping_sub(wr[x + 1 - l]);
                    let dxy = z[x]
                        .wrapping_sub(z[x - l])
                        .wrapping_sub(z[x + l + 1])
                        .wrapping_add(z[x + 1]);
                    *o = determinant(dxx, dyy, dxy, inv_area);
                }
            }
        }
    }
}

#[inline(always)]
fn determinant(dxx: i32, dyy: i32, dxy: i32, inv_area: f32) -> f32 {
    let dxx = dxx as f32 * inv_area;
    let dyy = dyy as f32 * inv_area;
    let dxy = dxy as f32 * inv_area;
    dxx * dyy - (DXY_WEIGHT * dxy) * (DXY_WEIGHT * dxy)
}

/// First and last sample index `k` with `k·step − b ≥ 0` and `k·step + b ≤ size − 1`.
fn valid_range(size: usize, b: usize, step: usize) -> (usize, usize) {
    let first = b.div_ceil(step);
    if size < 2 * b + 1 {
        return (1, 0);
    }
    let last = (size - 1 - b) / step;
    if first > last { (1, 0) } else { (first, last) }
}

/// The box-filter second derivatives (Dxx, Dyy, Dxy) at pixel (x, y) for filter size `L`,
/// normalised like the layers; the filter must lie inside the padded table.
pub fn hessian_at(ii: &IntegralImage, x: isize, y: isize, filter_size: usize) -> (f32, f32, f32) {
    let l = (filter_size / 3) as isize;
    let b = ((filter_size - 1) / 2) as isize;
    let half = (l - 1) / 2;
    let inv_area = 1.0 / (filter_size as f32 * filter_size as f32 * 255.0);
    let dxx = ii.box_sum(x - b, y - l + 1, x + b + 1, y + l)
        - 3 * ii.box_sum(x - half, y - l + 1, x + half + 1, y + l);
    let dyy = ii.box_sum(x - l + 1, y - b, x + l, y + b + 1)
        - 3 * ii.box_sum(x - l + 1, y - half, x + l, y + half + 1);
    let dxy = ii.box_sum(x - l, y - l, x, y) + ii.box_sum(x + 1, y + 1, x + l + 1, y + l + 1)
        - ii.box_sum(x + 1, y - l, x + l + 1, y)
        - ii.box_sum(x - l, y + 1, x, y + l + 1);
    (
        dxx as f32 * inv_area,
        dyy as f32 * inv_area,
        dxy as f32 * inv_area,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn test_image(w: usize, h: usize) -> Vec<u8> {
        (0..w * h)
            .map(|k| {
                let (x, y) = ((k % w) as f32, (k / w) as f32);
                (128.0
                    + 60.0 * (x * 0.31).sin() * (y * 0.23).cos()
                    + 40.0 * ((x + 2.0 * y) * 0.11).sin()) as u8
            })
            .collect()
    }

    #[test]
    fn layer_responses_equal_the_direct_box_filter_at_every_step() {
        let (w, h) = (121, 97);
        let pixels = test_image(w, h);
        let mut ii = IntegralImage::default();
        ii.rebuild(w, h, &pixels, 4);
        let mut scratch = HessianScratch::default();
        for (size, step) in [(9, 1), (15, 1), (27, 2), (51, 4)] {
            let mut layer = ResponseLayer::default();
            layer.compute(&ii, size, step, &mut scratch);
            assert!(!layer.is_empty());
            for j in 0..layer.grid_height {
                for i in 0..layer.grid_width {
                    let inside = i >= layer.valid_columns.0
                        && i <= layer.valid_columns.1
                        && j >= layer.valid_rows.0
                        && j <= layer.valid_rows.1;
                    let got = layer.at(i, j);
                    if inside {
                        let (dxx, dyy, dxy) =
                            hessian_at(&ii, (i * step) as isize, (j * step) as isize, size);
                        let want = dxx * dyy - (0.9 * dxy) * (0.9 * dxy);
                        assert!(
                            (got - want).abs() <= 1e-6 * (1.0 + want.abs()),
                            "L={size} ({i},{j})"
                        );
                    } else {
                        assert_eq!(got, 0.0);
                    }
                }
            }
        }
    }

    #[test]
    fn a_filter_larger_than_the_image_gives_an_empty_layer() {
        let pixels = test_image(20, 20);
        let mut ii = IntegralImage::default();
        ii.rebuild(20, 20, &pixels, 2);
        let mut layer = ResponseLayer::default();
        layer.compute(&ii, 27, 1, &mut HessianScratch::default());
        assert!(layer.is_empty());
        assert!(layer.data.iter().all(|&d| d == 0.0));
    }
}
