//! Lattices of box means: the image resampled on a regular (possibly turned) grid, each value
//! the mean of a box about the grid point as wide as the grid's spacing (area resampling).
//!
//! Box widths of up to [`MAX_SMOOTHED_WIDTH`] pixels are sampled bilinearly in box-filtered
//! copies of the image, built from the integral image on first use in each frame, so that
//! positions are continuous; wider boxes are read from the integral image at the nearest pixel
//! (an error below a tenth of the box). Beyond the image, values are those of the replicated
//! border.

use super::integral::IntegralImage;

/// Box widths up to this are sampled bilinearly in precomputed box-filtered images; wider
/// boxes are read from the integral image at the nearest pixel (an error below a tenth of the
/// box).
pub const MAX_SMOOTHED_WIDTH: usize = 4;

/// Longest lattice side [`BoxImages::sample_lattice`] takes.
pub const MAX_SIDE: usize = 32;

/// Box-filtered copies of the image (box widths 1 to [`MAX_SMOOTHED_WIDTH`]), built on first
/// use for each frame.
#[derive(Debug, Clone, Default)]
pub struct BoxImages {
    images: [BoxImage; MAX_SMOOTHED_WIDTH],
}

#[derive(Debug, Clone, Default)]
struct BoxImage {
    ready: bool,
    cols: usize,
    rows: usize,
    /// Border of the table: index k holds the box [k − border, k − border + width).
    border: usize,
    data: Vec<f32>,
}

impl BoxImages {
    /// Forgets the images of the previous frame.
    pub fn invalidate(&mut self) {
        for im in &mut self.images {
            im.ready = false;
        }
    }

    fn get(&mut self, ii: &IntegralImage, width: usize) -> &BoxImage {
        let im = &mut self.images[width - 1];
        if !im.ready {
            let border = ii.pad();
            im.border = border;
            im.cols = ii.width() + 2 * border + 1 - width;
            im.rows = ii.height() + 2 * border + 1 - width;
            im.data.clear();
            im.data.resize(im.cols * im.rows, 0.0);
            let inv = 1.0 / (width * width) as f32;
            let data = ii.data();
            let stride = ii.stride();
            for r in 0..im.rows {
                let top = &data[r * stride..];
                let bottom = &data[(r + width) * stride..];
                let out = &mut im.data[r * im.cols..(r + 1) * im.cols];
                for (c, o) in out.iter_mut().enumerate() {
                    let s = bottom[c + width]
                        .wrapping_sub(bottom[c])
                        .wrapping_sub(top[c + width])
                        .wrapping_add(top[c]);
                    *o = s as f32 * inv;
                }
            }
            im.ready = true;
        }
        &self.images[width - 1]
    }
}

impl BoxImage {
    /// Bilinear value at continuous pixel coordinates (u, v), edges replicated.
    #[inline(always)]
    fn sample(&self, u: f32, v: f32, half_width: f32) -> f32 {
        let t = u - half_width + self.border as f32;
        let s = v - half_width + self.border as f32;
        let x0 = (fast_floor(t).max(0) as usize).min(self.cols - 2);
        let y0 = (fast_floor(s).max(0) as usize).min(self.rows - 2);
        let fx = (t - x0 as f32).clamp(0.0, 1.0);
        let fy = (s - y0 as f32).clamp(0.0, 1.0);
        let k = y0 * self.cols + x0;
        let d = &self.data;
        let top = d[k] + fx * (d[k + 1] - d[k]);
        let bottom = d[k + self.cols] + fx * (d[k + self.cols + 1] - d[k + self.cols]);
        top + fy * (bottom - top)
    }
}

/// ⌊x⌋, or ⌊x⌋ − 1 when x is a whole number, for 0 ≤ x < 2²²: round(x − ½) by the float
/// addition trick (exact, safe, and it vectorises). Either value gives the same bilinear blend,
/// the fraction then being 1.
#[inline(always)]
fn floor_in_range(x: f32) -> i32 {
    const MAGIC: f32 = 12_582_912.0; // 1.5 · 2²³: the sum's low mantissa bits hold the integer.
    ((x - 0.5) + MAGIC).to_bits() as i32 - MAGIC.to_bits() as i32
}

/// ⌊x⌋ for |x| < 2²³ − 2¹⁴, without a call to the maths library.
#[inline(always)]
pub fn fast_floor(x: f32) -> i32 {
    const OFFSET: f32 = 16384.0;
    (x + OFFSET) as i32 - OFFSET as i32
}

impl BoxImages {
    /// Fills `out` (`side × side`, row-major) with the box means at
    /// `origin + i·step_i + j·step_j`, boxes of width round(`spacing`) (at least 1).
    #[allow(clippy::too_many_arguments)]
    pub fn sample_lattice(
        &mut self,
        ii: &IntegralImage,
        origin: [f32; 2],
        step_i: [f32; 2],
        step_j: [f32; 2],
        side: usize,
        spacing: f32,
        out: &mut [f32],
    ) {
        debug_assert_eq!(out.len(), side * side);
        let width = spacing.round().max(1.0) as usize;
        let half = width as f32 * 0.5;
        if width <= MAX_SMOOTHED_WIDTH {
            let im = self.get(ii, width);
            let far = (side - 1) as f32;
            let corners = [
                origin,
                [origin[0] + far * step_i[0], origin[1] + far * step_i[1]],
                [origin[0] + far * step_j[0], origin[1] + far * step_j[1]],
                [
                    origin[0] + far * (step_i[0] + step_j[0]),
                    origin[1] + far * (step_i[1] + step_j[1]),
                ],
            ];
            // Table coordinates of a pixel position: u − half + border.
            let shift = im.border as f32 - half;
            // The rows below sum their positions in another order than these corners, so a
            // corner on the table's edge may come out a rounding error outside it there (a
            // negative index): the fast path keeps a margin of 1/64 texel, far above the
            // rounding and far below a texel.
            const MARGIN: f32 = 1.0 / 64.0;
            let inside = corners.iter().all(|c| {
                let (t, s) = (c[0] + shift, c[1] + shift);
                t >= MARGIN
                    && s >= MARGIN
                    && t < (im.cols - 1) as f32 - MARGIN
                    && s < (im.rows - 1) as f32 - MARGIN
            });
            if inside {
                // The lattice is a parallelogram: inside at its corners, inside everywhere. Per
                // row: indices and fractions (vectorised), the four reads, the blend.
                let (cols, d) = (im.cols, &im.data[..]);
                let mut index = [0i32; MAX_SIDE];
                let mut fx = [0.0f32; MAX_SIDE];
                let mut fy = [0.0f32; MAX_SIDE];
                let mut corner = [[0.0f32; MAX_SIDE]; 4];
                debug_assert!(side <= MAX_SIDE);
                let cols_i = cols as i32;
                for (j, row) in out.chunks_exact_mut(side).enumerate() {
                    let t0 = origin[0] + j as f32 * step_j[0] + shift;
                    let s0 = origin[1] + j as f32 * step_j[1] + shift;
                    for k in 0..MAX_SIDE {
                        let t = t0 + k as f32 * step_i[0];
                        let s = s0 + k as f32 * step_i[1];
                        let (x0, y0) = (floor_in_range(t), floor_in_range(s));
                        fx[k] = t - x0 as f32;
                        fy[k] = s - y0 as f32;
                        index[k] = y0 * cols_i + x0;
                    }
                    for k in 0..side {
                        let i = index[k] as usize;
                        corner[0][k] = d[i];
                        corner[1][k] = d[i + 1];
                        corner[2][k] = d[i + cols];
                        corner[3][k] = d[i + cols + 1];
                    }
                    for (k, o) in row.iter_mut().enumerate() {
                        let top = corner[0][k] + fx[k] * (corner[1][k] - corner[0][k]);
                        let bottom = corner[2][k] + fx[k] * (corner[3][k] - corner[2][k]);
                        *o = top + fy[k] * (bottom - top);
                    }
                }
                return;
            }
            for (j, row) in out.chunks_exact_mut(side).enumerate() {
                let (mut u, mut v) = (
                    origin[0] + j as f32 * step_j[0],
                    origin[1] + j as f32 * step_j[1],
                );
                for o in row {
                    *o = im.sample(u, v, half);
                    u += step_i[0];
                    v += step_i[1];
                }
            }
        } else {
            let w = width as isize;
            let pad = ii.pad() as isize;
            let (lo_x, hi_x) = (-pad, (ii.width() as isize + pad - w).max(-pad));
            let (lo_y, hi_y) = (-pad, (ii.height() as isize + pad - w).max(-pad));
            let inv = 1.0 / (width * width) as f32;
            for (j, row) in out.chunks_exact_mut(side).enumerate() {
                let (mut u, mut v) = (
                    origin[0] + j as f32 * step_j[0],
                    origin[1] + j as f32 * step_j[1],
                );
                for o in row {
                    let x0 = (fast_floor(u - half + 0.5) as isize).clamp(lo_x, hi_x);
                    let y0 = (fast_floor(v - half + 0.5) as isize).clamp(lo_y, hi_y);
                    *o = ii.box_sum(x0, y0, x0 + w, y0 + w) as f32 * inv;
                    u += step_i[0];
                    v += step_i[1];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_floor_is_floor() {
        for x in [-3.5f32, -3.0, -0.25, 0.0, 0.75, 2.0, 123.999] {
            assert_eq!(fast_floor(x), x.floor() as i32, "{x}");
        }
    }

    #[test]
    fn lattices_touching_the_table_edge_stay_inside_it() {
        // Rotated lattices whose first corner sits on the table's first texel (t = 0, s = 0 up
        // to rounding): the per-row positions are summed in another order than the corner
        // check's, and must not round to just outside the table. Their samples equal the
        // clamped, bounds-checked ones to within rounding.
        let (w, h) = (40usize, 30usize);
        let pixels: Vec<u8> = (0..w * h).map(|k| (k * 37 % 251) as u8).collect();
        let mut ii = IntegralImage::default();
        ii.rebuild(w, h, &pixels, 8);
        let mut boxes = BoxImages::default();
        let side = 20;
        let mut out = vec![0.0f32; side * side];
        for spacing in [1.0f32, 1.3, 2.0, 2.6] {
            let width = spacing.round().max(1.0);
            let (border, cols, rows) = {
                let im = boxes.get(&ii, width as usize);
                (im.border as f32, im.cols, im.rows)
            };
            for k in 0..400 {
                let angle = k as f32 * 0.0157;
                let (c, s) = (angle.cos() * spacing * 0.3, angle.sin() * spacing * 0.3);
                let (step_i, step_j) = ([c, s], [-s, c]);
                // Table coordinate t = u − width/2 + border: put the lattice's lowest corner at 0.
                let far = (side - 1) as f32;
                let xs = [
                    0.0,
                    far * step_i[0],
                    far * step_j[0],
                    far * (step_i[0] + step_j[0]),
                ];
                let ys = [
                    0.0,
                    far * step_i[1],
                    far * step_j[1],
                    far * (step_i[1] + step_j[1]),
                ];
                let min = |v: [f32; 4]| v.iter().copied().fold(f32::INFINITY, f32::min);
                // On the edge (the bounds-checked path), or 1/50 texel inside (the fast one).
                let inset = if k % 2 == 0 { 0.0 } else { 0.02 };
                let origin = [
                    width * 0.5 - border - min(xs) + inset + 1e-7 * (k % 7) as f32,
                    width * 0.5 - border - min(ys) + inset,
                ];
                boxes.sample_lattice(&ii, origin, step_i, step_j, side, spacing, &mut out);
                let im = boxes.get(&ii, width as usize);
                for j in 0..side {
                    for i in 0..side {
                        let u = origin[0] + i as f32 * step_i[0] + j as f32 * step_j[0];
                        let v = origin[1] + i as f32 * step_i[1] + j as f32 * step_j[1];
                        let want = im.sample(u, v, width * 0.5);
                        let got = out[j * side + i];
                        assert!(
                            (got - want).abs() <= 1e-2 * want.abs().max(1.0),
                            "{got} against {want} at ({i}, {j}), {cols}×{rows}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn box_images_hold_box_means_and_sample_bilinearly() {
        let (w, h) = (12usize, 9usize);
        let pixels: Vec<u8> = (0..w * h).map(|k| (k % w * 10 + k / w * 3) as u8).collect();
        let mut ii = IntegralImage::default();
        ii.rebuild(w, h, &pixels, 4);
        let mut boxes = BoxImages::default();
        // Width 1: the pixels themselves at their centres.
        let im = boxes.get(&ii, 1);
        assert_eq!(im.sample(3.5, 2.5, 0.5), f32::from(pixels[2 * w + 3]));
        // Between two pixel centres: the mean (the image is linear in u inside).
        assert!((im.sample(4.0, 2.5, 0.5) - 35.0 - 6.0).abs() < 1e-4);
        // Width 2: a 2 × 2 mean, centred on a pixel corner.
        let im = boxes.get(&ii, 2);
        let want = (ii.box_sum(4, 3, 6, 5) as f32) / 4.0;
        assert!((im.sample(5.0, 4.0, 1.0) - want).abs() < 1e-4);
    }
}
