//! Haar wavelet responses from the integral image (Bay et al. 2008, §4): the x response is the
//! right half of a square minus its left half, the y response the lower half minus the upper
//! half (v points down). Both come from the eight corner reads of a 2r × 2r square centred on a
//! pixel boundary:
//!
//! ```text
//!   (X−r, Y−r) ─── (X, Y−r) ─── (X+r, Y−r)
//!       │   upper/left │   upper/right │
//!   (X−r, Y)  ─────  (X, Y)  ─────  (X+r, Y)
//!       │   lower/left │   lower/right │
//!   (X−r, Y+r) ─── (X, Y+r) ─── (X+r, Y+r)
//! ```

use super::integral::IntegralImage;

/// Reads Haar responses of one size around many centres, clamping each centre so that the square
/// stays inside the padded table (beyond the border the image counts as replicated further).
#[derive(Debug, Clone, Copy)]
pub struct HaarSampler<'a> {
    data: &'a [i32],
    stride: isize,
    /// Index of boundary (0, 0).
    origin: isize,
    r: isize,
    min: (isize, isize),
    max: (isize, isize),
}

impl<'a> HaarSampler<'a> {
    /// A sampler of half-size `r` ≥ 1 pixels (squares of 2r × 2r).
    pub fn new(ii: &'a IntegralImage, r: usize) -> Self {
        let pad = ii.pad() as isize;
        // A square wider than the border cannot be clamped inside the table: shrink it (only
        // keypoints larger than the border ever ask for one).
        let r = (r as isize).clamp(1, pad.max(1));
        // The square must fit in [−pad, w + pad]; when it cannot (a square wider than the
        // padded image), clamping pins it to the middle of the image.
        let lo_x = -pad + r;
        let hi_x = (ii.width() as isize + pad - r).max(lo_x);
        let lo_y = -pad + r;
        let hi_y = (ii.height() as isize + pad - r).max(lo_y);
        Self {
            data: ii.data(),
            stride: ii.stride() as isize,
            origin: ii.index(0, 0) as isize,
            r,
            min: (lo_x, lo_y),
            max: (hi_x, hi_y),
        }
    }

    /// The (x, y) responses of the square centred on the boundary nearest to (u, v).
    #[inline(always)]
    pub fn at(&self, u: f32, v: f32) -> (f32, f32) {
        let x = (round_to_isize(u)).clamp(self.min.0, self.max.0);
        let y = (round_to_isize(v)).clamp(self.min.1, self.max.1);
        let (r, s) = (self.r, self.stride);
        let c = self.origin + y * s + x;
        let d = self.data;
        let at = |k: isize| d[k as usize];
        let top = c - r * s;
        let bottom = c + r * s;
        let (tl, tm, tr) = (at(top - r), at(top), at(top + r));
        let (ml, mr) = (at(c - r), at(c + r));
        let (bl, bm, br) = (at(bottom - r), at(bottom), at(bottom + r));
        // x: right half − left half = (br − tr − bm + tm) − (bm − tm − bl + tl).
        let hx = br
            .wrapping_sub(tr)
            .wrapping_sub(bm.wrapping_mul(2))
            .wrapping_add(tm.wrapping_mul(2))
            .wrapping_add(bl)
            .wrapping_sub(tl);
        // y: lower half − upper half = (br − mr − bl + ml) − (mr − tr − ml + tl).
        let hy = br
            .wrapping_sub(mr.wrapping_mul(2))
            .wrapping_add(tr)
            .wrapping_sub(bl)
            .wrapping_add(ml.wrapping_mul(2))
            .wrapping_sub(tl);
        (hx as f32, hy as f32)
    }
}

#[inline(always)]
fn round_to_isize(x: f32) -> isize {
    // Round half up; NaN and infinities cannot reach here (positions are finite).
    (x + 0.5).floor() as isize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn responses_equal_half_box_differences() {
        let (w, h) = (16usize, 12usize);
        let pixels: Vec<u8> = (0..w * h).map(|k| ((k * 53) % 199) as u8).collect();
        let mut ii = IntegralImage::default();
        ii.rebuild(w, h, &pixels, 4);
        let haar = HaarSampler::new(&ii, 2);
        let (hx, hy) = haar.at(7.4, 5.6); // nearest boundary (7, 6)
        let want_x = ii.box_sum(7, 4, 9, 8) - ii.box_sum(5, 4, 7, 8);
        let want_y = ii.box_sum(5, 6, 9, 8) - ii.box_sum(5, 4, 9, 6);
        assert_eq!((hx, hy), (want_x as f32, want_y as f32));
    }

    #[test]
    fn a_vertical_edge_gives_an_x_response_only() {
        let (w, h) = (10usize, 10usize);
        let pixels: Vec<u8> = (0..w * h)
            .map(|k| if k % w >= 5 { 200 } else { 10 })
            .collect();
        let mut ii = IntegralImage::default();
        ii.rebuild(w, h, &pixels, 3);
        let (hx, hy) = HaarSampler::new(&ii, 1).at(5.0, 5.0);
        assert_eq!(hx, 2.0 * 190.0);
        assert_eq!(hy, 0.0);
    }
}
