//! The integral image (summed-area table) that every SURF box filter reads.
//!
//! `I(x, y)` is the sum of the pixels with column < x and row < y, so the sum over the pixel box
//! `[x0, x1) × [y0, y1)` is `I(x1, y1) − I(x0, y1) − I(x1, y0) + I(x0, y0)`: four reads whatever
//! the box's size (Viola & Jones 2001; Bay et al. 2008, §3.1).
//!
//! The table covers the image plus a border of `pad` replicated pixels on every side, so that the
//! orientation and descriptor samples of keypoints near the edge read a replicated border rather
//! than zeros. Boundary coordinates run from `−pad` to `width + pad`.
//!
//! ```text
//!   (−pad, −pad) ┌───────────────────────┐
//!                │ replicated border     │
//!                │   (0,0) ┌───────┐     │
//!                │         │ image │     │
//!                │         └───────┘ (w,h)
//!                └───────────────────────┘ (w + pad, h + pad)
//! ```
//!
//! Sums are `i32` with wrapping arithmetic: a box sum is exact whenever the box's true sum fits
//! (any box of fewer than 2³¹ / 255 pixels), whatever the size of the whole image.

/// A padded integral image of an 8-bit image.
#[derive(Debug, Clone, Default)]
pub struct IntegralImage {
    width: usize,
    height: usize,
    pad: usize,
    /// Row stride of `data`: `width + 2·pad + 1`.
    stride: usize,
    /// `(height + 2·pad + 1) × stride` cumulative sums.
    data: Vec<i32>,
}

impl IntegralImage {
    /// Builds the table of `pixels` (`width × height`, row-major) with `pad` replicated pixels on
    /// each side, reusing this table's memory.
    pub fn rebuild(&mut self, width: usize, height: usize, pixels: &[u8], pad: usize) {
        debug_assert_eq!(pixels.len(), width * height);
        self.width = width;
        self.height = height;
        self.pad = pad;
        self.stride = width + 2 * pad + 1;
        let rows = height + 2 * pad + 1;
        self.data.clear();
        self.data.resize(rows * self.stride, 0);
        if width == 0 || height == 0 {
            return;
        }
        let stride = self.stride;
        for r in 0..height + 2 * pad {
            // Source row, replicated beyond the edges: `pad` copies of its first pixel, the row,
            // `pad` copies of its last.
            let src_row = r.saturating_sub(pad).min(height - 1);
            let src = &pixels[src_row * width..(src_row + 1) * width];
            let row = std::iter::repeat_n(src[0], pad)
                .chain(src.iter().copied())
                .chain(std::iter::repeat_n(src[width - 1], pad));
            let (above, below) = self.data.split_at_mut((r + 1) * stride);
            let above = &above[r * stride + 1..];
            let below = &mut below[..stride];
            let mut running = 0i32;
            below[0] = 0;
            for ((out, &up), p) in below[1..].iter_mut().zip(above).zip(row) {
                running = running.wrapping_add(i32::from(p));
                *out = up.wrapping_add(running);
            }
        }
    }

    /// Width of the image (without the border).
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height of the image (without the border).
    pub fn height(&self) -> usize {
        self.height
    }

    /// The border width in pixels.
    pub fn pad(&self) -> usize {
        self.pad
    }

    /// Row stride of [`Self::data`].
    pub fn stride(&self) -> usize {
        self.stride
    }

    /// The raw table; boundary (x, y) is at `(y + pad)·stride + x + pad`.
    pub fn data(&self) -> &[i32] {
        &self.data
    }

    /// Index of boundary (x, y) in [`Self::data`]; x ∈ [−pad, width + pad], y likewise.
    #[inline]
    pub fn index(&self, x: isize, y: isize) -> usize {
        let p = self.pad as isize;
        debug_assert!(x >= -p && x <= self.width as isize + p);
        debug_assert!(y >= -p && y <= self.height as isize + p);
        (y + p) as usize * self.stride + (x + p) as usize
    }

    /// Sum of the pixels in `[x0, x1) × [y0, y1)` (boundary coordinates, inside the padded area).
    #[inline]
    pub fn box_sum(&self, x0: isize, y0: isize, x1: isize, y1: isize) -> i32 {
        let d = &self.data;
        d[self.index(x1, y1)]
            .wrapping_sub(d[self.index(x0, y1)])
            .wrapping_sub(d[self.index(x1, y0)])
            .wrapping_add(d[self.index(x0, y0)])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_sums_equal_direct_sums_inside_and_in_the_replicated_border() {
        let (w, h) = (7usize, 5usize);
        let pixels: Vec<u8> = (0..w * h).map(|i| (i * 37 % 251) as u8).collect();
        let mut ii = IntegralImage::default();
        ii.rebuild(w, h, &pixels, 3);
        let at = |x: isize, y: isize| {
            let xc = x.clamp(0, w as isize - 1) as usize;
            let yc = y.clamp(0, h as isize - 1) as usize;
            i32::from(pixels[yc * w + xc])
        };
        for (x0, y0, x1, y1) in [
            (0, 0, 7, 5),
            (1, 2, 4, 5),
            (-3, -3, 10, 8),
            (-2, 1, 1, 3),
            (5, -1, 9, 2),
        ] {
            let mut direct = 0;
            for y in y0..y1 {
                for x in x0..x1 {
                    direct += at(x, y);
                }
            }
            assert_eq!(
                ii.box_sum(x0, y0, x1, y1),
                direct,
                "box ({x0},{y0})–({x1},{y1})"
            );
        }
    }
}
