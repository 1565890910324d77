//! Interest points: local maxima of the Hessian determinant in 3×3×3 neighbourhoods of the scale
//! space, refined to sub-pixel position and sub-layer scale by fitting a 3-D quadratic (Brown &
//! Lowe 2002; Bay et al. 2008, §3.4).
//!
//! Octave `o` (0-based) samples every `2^o` pixels and holds `n_octave_layers + 2` layers of
//! filter sizes `L = 3 + 6·2^o·(k + 1)`: 9, 15, 21, 27 | 15, 27, 39, 51 | 27, 51, 75, 99 |
//! 51, 99, 147, 195 (Bay et al. 2008, Fig. 6). Maxima are sought in the inner layers, whose
//! neighbours above and below exist.

use super::hessian::{HessianScratch, ResponseLayer, hessian_at};
use super::integral::IntegralImage;

/// Filter size of layer `layer` in octave `octave`.
pub fn filter_size(octave: usize, layer: usize) -> usize {
    3 + 6 * (1 << octave) * (layer + 1)
}

/// A detected (not yet oriented or described) interest point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detection {
    /// Sub-pixel position, pixel coordinates (pixel centres at i + 0.5).
    pub x: f32,
    /// Sub-pixel position, pixel coordinates.
    pub y: f32,
    /// Interpolated filter size `L`.
    pub filter_size: f32,
    /// Determinant of the Hessian at the discrete maximum.
    pub response: f32,
    /// Sign of the trace (Dxx + Dyy): +1 for a dark blob on a light background, −1 for a light one.
    pub laplacian_sign: i8,
    /// The octave the maximum was found in.
    pub octave: u8,
}

/// The memory [`detect`] reuses between frames.
#[derive(Debug, Clone, Default)]
pub struct DetectScratch {
    hessian: HessianScratch,
    candidates: Vec<Candidate>,
    flags: Vec<u8>,
}

/// A discrete maximum before refinement.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    /// Response bits (high half) and the reversed order of discovery (low half).
    key: u64,
    octave: u16,
    layer: u16,
    i: u32,
    j: u32,
}

/// Detects interest points: the strongest `max_keypoints` whose determinant exceeds
/// `threshold`, strongest first. `layers` is reused memory for one octave's layers.
pub fn detect(
    ii: &IntegralImage,
    n_octaves: usize,
    n_octave_layers: usize,
    threshold: f32,
    max_keypoints: usize,
    octaves: &mut Vec<Vec<ResponseLayer>>,
    scratch: &mut DetectScratch,
) -> Vec<Detection> {
    let layers_per_octave = n_octave_layers + 2;
    octaves.resize_with(n_octaves, Vec::new);
    let DetectScratch {
        hessian,
        candidates,
        flags,
    } = scratch;
    candidates.clear();
    for (o, layers) in octaves.iter_mut().enumerate().take(n_octaves) {
        let step = 1usize << o;
        layers.resize_with(layers_per_octave, ResponseLayer::default);
        for (k, layer) in layers.iter_mut().enumerate() {
            layer.compute(ii, filter_size(o, k), step, hessian);
        }
        for k in 1..=n_octave_layers {
            find_maxima(
                [&layers[k - 1], &layers[k], &layers[k + 1]],
                threshold,
                o,
                k,
                candidates,
                flags,
            );
        }
    }
    // Strongest first; ties in the order of discovery, so the order is total. Only
    // the head of the list is sorted: a few refinements fail, so twice the keypoints wanted
    // nearly always suffice, and the rest is sorted only when they do not.
    let order = |a: &Candidate, b: &Candidate| b.key.cmp(&a.key);
    let head = (2 * max_keypoints + 16).min(candidates.len());
    if head < candidates.len() {
        candidates.select_nth_unstable_by(head, order);
    }
    candidates[..head].sort_unstable_by(order);
    let mut detections = Vec::with_capacity(max_keypoints.min(candidates.len()));
    let mut sorted_all = head == candidates.len();
    let mut k = 0;
    while k < candidates.len() && detections.len() < max_keypoints {
        if k == head && !sorted_all {
            candidates[head..].sort_unstable_by(order);
            sorted_all = true;
        }
        let c = candidates[k];
        k += 1;
        if let Some(d) = refine(ii, &octaves[c.octave as usize], c) {
            detections.push(d);
        }
    }
    detections
}

/// Pushes every sample of `mid` (of the layers below, mid and above) that is above `threshold`
/// and above its 26 neighbours; `flags` is reused memory.
fn find_maxima(
    [below, mid, above]: [&ResponseLayer; 3],
    threshold: f32,
    octave: usize,
    layer: usize,
    out: &mut Vec<Candidate>,
    flags: &mut Vec<u8>,
) {
    if above.is_empty() {
        return;
    }
    // The largest filter (above) has the smallest valid region; the 3×3 neighbourhood of a
    // candidate must lie inside it.
    let (i0, i1) = (
        above.valid_columns.0 + 1,
        above.valid_columns.1.saturating_sub(1),
    );
    let (j0, j1) = (above.valid_rows.0 + 1, above.valid_rows.1.saturating_sub(1));
    if i0 > i1 || j0 > j1 {
        return;
    }
    let gw = mid.grid_width;
    let m = &mid.data;
    let n = i1 - i0 + 1;
    flags.clear();
    flags.resize(n, 0);
    for j in j0..=j1 {
        let row = j * gw;
        // A branch-free first pass over the row (it vectorises): above the threshold and above
        // the four nearest neighbours in the same layer.
        {
            let centre = &m[row + i0 - 1..row + i1 + 2];
            let up = &m[row - gw + i0..row - gw + i1 + 1];
            let down = &m[row + gw + i0..row + gw + i1 + 1];
            for t in 0..n {
                let v = centre[t + 1];
                flags[t] = u8::from(
                    (v > threshold)
                        & (v > centre[t])
                        & (v > centre[t + 2])
                        & (v > up[t])
                        & (v > down[t]),
                );
            }
        }
        for (t, _) in flags.iter().enumerate().filter(|(_, f)| **f != 0) {
            let i = i0 + t;
            let k = row + i;
            let v = m[k];
            let (up, down) = (k - gw, k + gw);
            if v <= m[up - 1] || v <= m[up + 1] || v <= m[down - 1] || v <= m[down + 1] {
                continue;
            }
            let neighbours = [
                up - 1,
                up,
                up + 1,
                k - 1,
                k,
                k + 1,
                down - 1,
                down,
                down + 1,
            ];
            let is_max = neighbours
                .iter()
                .all(|&q| v > below.data[q] && v > above.data[q]);
            if is_max {
                // Strongest first, then in order of discovery (octave, layer, row, column): one
                // integer key. Responses are > 0, so their bits order like the values.
                let seq = out.len() as u32;
                out.push(Candidate {
                    key: (u64::from(v.to_bits()) << 32) | u64::from(u32::MAX - seq),
                    octave: octave as u16,
                    layer: layer as u16,
                    i: i as u32,
                    j: j as u32,
                });
            }
        }
    }
}

/// Fits a quadratic to the 3×3×3 neighbourhood and moves the maximum to its vertex; rejects
/// fits whose vertex lies a full sample or more away (the maximum belongs elsewhere).
fn refine(ii: &IntegralImage, layers: &[ResponseLayer], c: Candidate) -> Option<Detection> {
    let (k, i, j) = (c.layer as usize, c.i as usize, c.j as usize);
    let (b, m, a) = (&layers[k - 1], &layers[k], &layers[k + 1]);
    let v = m.at(i, j);
    let dx = (m.at(i + 1, j) - m.at(i - 1, j)) * 0.5;
    let dy = (m.at(i, j + 1) - m.at(i, j - 1)) * 0.5;
    let ds = (a.at(i, j) - b.at(i, j)) * 0.5;
    let dxx = m.at(i + 1, j) + m.at(i - 1, j) - 2.0 * v;
    let dyy = m.at(i, j + 1) + m.at(i, j - 1) - 2.0 * v;
    let dss = a.at(i, j) + b.at(i, j) - 2.0 * v;
    let dxy =
        (m.at(i + 1, j + 1) - m.at(i - 1, j + 1) - m.at(i + 1, j - 1) + m.at(i - 1, j - 1)) * 0.25;
    let dxs = (a.at(i + 1, j) - a.at(i - 1, j) - b.at(i + 1, j) + b.at(i - 1, j)) * 0.25;
    let dys = (a.at(i, j + 1) - a.at(i, j - 1) - b.at(i, j + 1) + b.at(i, j - 1)) * 0.25;
    let h = [[dxx, dxy, dxs], [dxy, dyy, dys], [dxs, dys, dss]];
    let offset = solve3(h, [-dx, -dy, -ds])?;
    if offset.iter().any(|o| !o.is_finite() || o.abs() >= 1.0) {
        return None;
    }
    let step = m.step as f32;
    let size_step = (a.filter_size - m.filter_size) as f32;
    let (px, py) = ((i * m.step) as isize, (j * m.step) as isize);
    let (lxx, lyy, _) = hessian_at(ii, px, py, m.filter_size);
    Some(Detection {
        x: (i as f32 + offset[0]) * step + 0.5,
        y: (j as f32 + offset[1]) * step + 0.5,
        filter_size: m.filter_size as f32 + offset[2] * size_step,
        response: v,
        laplacian_sign: if lxx + lyy >= 0.0 { 1 } else { -1 },
        octave: c.octave as u8,
    })
}

/// Solves the symmetric 3×3 system `h·x = g` by Cramer's rule; `None` when singular.
fn solve3(h: [[f32; 3]; 3], g: [f32; 3]) -> Option<[f32; 3]> {
    let det = |m: [[f32; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(h);
    if d.abs() <= f32::MIN_POSITIVE {
        return None;
    }
    let mut x = [0.0f32; 3];
    for (col, xc) in x.iter_mut().enumerate() {
        let mut m = h;
        for row in 0..3 {
            m[row][col] = g[row];
        }
        *xc = det(m) / d;
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filter_sizes_follow_the_paper() {
        let sizes: Vec<Vec<usize>> = (0..4)
            .map(|o| (0..4).map(|k| filter_size(o, k)).collect())
            .collect();
        assert_eq!(
            sizes,
            vec![
                vec![9, 15, 21, 27],
                vec![15, 27, 39, 51],
                vec![27, 51, 75, 99],
                vec![51, 99, 147, 195]
            ]
        );
    }

    #[test]
    fn the_3x3_solver_inverts_a_known_system() {
        let h = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.25], [0.5, 0.25, 2.0]];
        let x = [0.3f32, -0.2, 0.7];
        let g: Vec<f32> = (0..3)
            .map(|r| (0..3).map(|c| h[r][c] * x[c]).sum())
            .collect();
        let got = solve3(h, [g[0], g[1], g[2]]).unwrap();
        for (a, b) in got.iter().zip(x) {
            assert!((a - b).abs() < 1e-5);
        }
    }
}
