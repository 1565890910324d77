//! Correspondences: nearest-neighbour matches that pass the ratio test and the mutual check
//! (Lowe 2004, §7.1; thesis §3.2 and §4.1), optionally inside a spatial window.
//!
//! A is the previous frame, B the current one (CONVENTIONS.md). A raw match is the nearest
//! neighbour in B of a descriptor of A. It becomes a correspondence when
//!
//! - its distance is below `ratio` times the distance of the second nearest (the ratio test,
//!   0.8), and
//! - the descriptor of B, searched for in A, finds the same descriptor of A back (the mutual
//!   check).
//!
//! [`WindowPairs`] holds, for every keypoint of A, the keypoints of B inside a square window
//! about it with their descriptor distances. Guided re-matching (the thesis's refinement inside
//! a 50×50 box, Tables 3.1 and 3.3) runs the same two tests over those candidates only, further
//! filtered by a geometric predicate (directed at a vanishing-point hypothesis, or of an angle
//! like the dominant one).
//!
//! The thesis's correspondence ratio is correspondences ÷ features of the image with fewer
//! features (§4, p. 48).

use serde::{Deserialize, Serialize};

use super::dot::{DotKernel, KernelTask, with_best_kernel};
use super::matching::{NearestTwo, distance_from_dot};
use super::surf::Features;

/// Parameters of the correspondence tests.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CorrespondenceParams {
    /// Ratio test: best distance below this times the second best (default: 0.8, Lowe's value).
    pub ratio: f32,
    /// Keep only mutual nearest neighbours (default: true).
    pub mutual: bool,
    /// Search B only inside a square of this side about each keypoint of A (pixels); `None` for
    /// the whole image (default: none, as the thesis's first matching).
    pub window_px: Option<f32>,
    /// Largest descriptor distance (Euclidean, unit-length descriptors) of a match made inside a
    /// window (default: 0.5). Among the few candidates of a window the ratio test has few
    /// rivals and passes by chance; between frames of one scene, correspondences lie below
    /// 0.25 (90 %), between unrelated frames guided matches lie near 0.8.
    pub window_max_distance: f32,
    /// Match only keypoints of the same sign of the Laplacian (default: true; Bay et al. 2008,
    /// §4.3: a dark blob on a light background never matches a light blob on a dark one, and
    /// half the comparisons are saved).
    pub same_laplacian_sign: bool,
}

impl Default for CorrespondenceParams {
    fn default() -> Self {
        Self {
            ratio: 0.8,
            mutual: true,
            window_px: None,
            window_max_distance: 0.5,
            same_laplacian_sign: true,
        }
    }
}

/// A correspondence between keypoint `a` of A and keypoint `b` of B.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Correspondence {
    /// Index into A's features.
    pub a: u32,
    /// Index into B's features.
    pub b: u32,
    /// Squared descriptor distance.
    pub dist2: f32,
}

/// Whether a best distance passes the ratio test against the second best.
#[inline]
pub fn passes_ratio(n: &NearestTwo, ratio: f32) -> bool {
    n.is_some() && (n.second_dist2.is_infinite() || n.best_dist2 < ratio * ratio * n.second_dist2)
}

/// Correspondences from the two nearest neighbours of every descriptor of A in B (`a_to_b`) and,
/// for the mutual check, the nearest neighbour of every descriptor of B in A (`b_to_a`), in the
/// order of A.
pub fn correspondences(
    a_to_b: &[NearestTwo],
    b_to_a: &[NearestTwo],
    params: &CorrespondenceParams,
) -> Vec<Correspondence> {
    a_to_b
        .iter()
        .enumerate()
        .filter(|(_, n)| passes_ratio(n, params.ratio))
        .filter(|(a, n)| {
            !params.mutual
                || b_to_a
                    .get(n.best as usize)
                    .is_some_and(|back| back.best as usize == *a)
        })
        .map(|(a, n)| Correspondence {
            a: a as u32,
            b: n.best,
            dist2: n.best_dist2,
        })
        .collect()
}

/// The thesis's correspondence ratio: correspondences ÷ features of the image with fewer
/// features (0 when either has none).
pub fn correspondence_ratio(correspondences: usize, features_a: usize, features_b: usize) -> f64 {
    let fewer = features_a.min(features_b);
    if fewer == 0 {
        0.0
    } else {
        correspondences as f64 / fewer as f64
    }
}

/// For every keypoint of A, the keypoints of B inside a square window about it, with their
/// descriptor distances (compressed rows: the candidates of `a` are `start[a]..start[a + 1]`).
#[derive(Debug, Clone, Default)]
pub struct WindowPairs {
    start: Vec<u32>,
    b: Vec<u32>,
    dist2: Vec<f32>,
    count_b: usize,
}

impl WindowPairs {
    /// The candidates of every keypoint of `fa` among `fb` inside a square of side `side_px`
    /// centred on it; with `same_laplacian_sign` (as `CorrespondenceParams` has it) only those
    /// whose sign of the Laplacian agrees, the only ones a correspondence may join (no distance
    /// is computed for the others).
    pub fn new(fa: &Features, fb: &Features, side_px: f32, same_laplacian_sign: bool) -> Self {
        let half = side_px * 0.5;
        let mut pairs = Self {
            start: Vec::with_capacity(fa.len() + 1),
            b: Vec::new(),
            dist2: Vec::new(),
            count_b: fb.len(),
        };
        pairs.start.push(0);
        // Bucket B by cells of the window's size, so each query reads at most 3×3 cells.
        let cell = side_px.max(1.0);
        let cols = ((fb.width as f32 / cell).ceil() as usize).max(1) + 1;
        let rows = ((fb.height as f32 / cell).ceil() as usize).max(1) + 1;
        let cell_of = |x: f32, y: f32| {
            let c = ((x / cell).floor().max(0.0) as usize).min(cols - 1);
            let r = ((y / cell).floor().max(0.0) as usize).min(rows - 1);
            (c, r)
        };
        let mut bucket_start = vec![0u32; cols * rows + 1];
        for k in &fb.keypoints {
            let (c, r) = cell_of(k.x, k.y);
            bucket_start[r * cols + c + 1] += 1;
        }
        for i in 1..bucket_start.len() {
            bucket_start[i] += bucket_start[i - 1];
        }
        let mut fill = bucket_start.clone();
        let mut bucket = vec![0u32; fb.len()];
        for (j, k) in fb.keypoints.iter().enumerate() {
            let (c, r) = cell_of(k.x, k.y);
            let slot = &mut fill[r * cols + c];
            bucket[*slot as usize] = j as u32;
            *slot += 1;
        }
        let mut candidates: Vec<u32> = Vec::new();
        for ka in &fa.keypoints {
            let (c0, r0) = cell_of(ka.x - half, ka.y - half);
            let (c1, r1) = cell_of(ka.x + half, ka.y + half);
            candidates.clear();
            for r in r0..=r1 {
                for c in c0..=c1 {
                    let cell = r * cols + c;
                    for &j in &bucket[bucket_start[cell] as usize..bucket_start[cell + 1] as usize]
                    {
                        let kb = &fb.keypoints[j as usize];
                        if (kb.x - ka.x).abs() <= half
                            && (kb.y - ka.y).abs() <= half
                            && (!same_laplacian_sign || kb.laplacian_sign == ka.laplacian_sign)
                        {
                            candidates.push(j);
                        }
                    }
                }
            }
            candidates.sort_unstable();
            pairs.b.extend_from_slice(&candidates);
            pairs.start.push(pairs.b.len() as u32);
        }
        pairs.dist2 = with_best_kernel(WindowDistances {
            fa,
            fb,
            start: &pairs.start,
            b: &pairs.b,
        });
        pairs
    }

    /// Number of candidate pairs.
    pub fn len(&self) -> usize {
        self.b.len()
    }

    /// Whether keypoint `a` of A has any candidate in its window.
    pub fn has_candidates(&self, a: usize) -> bool {
        self.start[a + 1] > self.start[a]
    }

    /// Whether there are no candidate pairs.
    pub fn is_empty(&self) -> bool {
        self.b.is_empty()
    }

    /// Correspondences among the candidate pairs that `accept(a, b)` admits and whose distance is
    /// at most `window_max_distance` (the signs of the Laplacian were sorted out when the window
    /// was built): the ratio test and the mutual check run over the admitted candidates only.
    pub fn correspond(
        &self,
        params: &CorrespondenceParams,
        mut accept: impl FnMut(u32, u32) -> bool,
    ) -> Vec<Correspondence> {
        let na = self.start.len() - 1;
        let mut a_to_b = vec![NearestTwo::NONE; na];
        let mut b_to_a = vec![NearestTwo::NONE; self.count_b];
        let max2 = params.window_max_distance * params.window_max_distance;
        for (a, n) in a_to_b.iter_mut().enumerate() {
            let range = self.start[a] as usize..self.start[a + 1] as usize;
            let (bs, ds) = (&self.b[range.clone()], &self.dist2[range]);
            for (&b, &d2) in bs.iter().zip(ds) {
                if d2 <= max2 && accept(a as u32, b) {
                    n.offer(b, d2);
                    b_to_a[b as usize].offer(a as u32, d2);
                }
            }
        }
        correspondences(&a_to_b, &b_to_a, params)
    }
}

/// The descriptor distances of the candidate pairs, as exhaustive search computes them (so the
/// same pair has the same distance to the bit).
struct WindowDistances<'a> {
    fa: &'a Features,
    fb: &'a Features,
    start: &'a [u32],
    b: &'a [u32],
}

impl KernelTask for WindowDistances<'_> {
    type Output = Vec<f32>;

    #[inline(always)]
    fn run<K: DotKernel>(self, kernel: K) -> Vec<f32> {
        // Plain loops, no closures (see `super::dot`).
        let mut norms_b = Vec::with_capacity(self.fb.len());
        for j in 0..self.fb.len() {
            let d = self.fb.descriptor(j);
            norms_b.push(kernel.dot(d, d));
        }
        let mut out = Vec::with_capacity(self.b.len());
        for a in 0..self.start.len() - 1 {
            let q = self.fa.descriptor(a);
            let nq = kernel.dot(q, q);
            let cand = &self.b[self.start[a] as usize..self.start[a + 1] as usize];
            let mut k = 0;
            while k + 4 <= cand.len() {
                let rows = [
                    self.fb.descriptor(cand[k] as usize),
                    self.fb.descriptor(cand[k + 1] as usize),
                    self.fb.descriptor(cand[k + 2] as usize),
                    self.fb.descriptor(cand[k + 3] as usize),
                ];
                let d = kernel.dot_1x4(q, rows);
                for r in 0..4 {
                    out.push(distance_from_dot(nq, norms_b[cand[k + r] as usize], d[r]));
                }
                k += 4;
            }
            while k < cand.len() {
                let j = cand[k] as usize;
                out.push(distance_from_dot(
                    nq,
                    norms_b[j],
                    kernel.dot(q, self.fb.descriptor(j)),
                ));
                k += 1;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn n2(best: u32, d1: f32, d2: f32) -> NearestTwo {
        NearestTwo {
            best,
            best_dist2: d1,
            second_dist2: d2,
        }
    }

    use crate::vision::test_support::features;

    #[test]
    fn the_window_holds_the_keypoints_inside_it_and_of_the_same_sign() {
        let fa = features(&[([20.0, 20.0], 1), ([150.0, 100.0], 1), ([60.0, 60.0], -1)]);
        let fb = features(&[
            ([24.0, 17.0], 1),   // inside a0's window (side 10: ±5 px)
            ([26.0, 20.0], 1),   // 6 px away: outside
            ([62.0, 58.0], 1),   // inside a2's window, but of the other sign
            ([58.0, 61.0], -1),  // inside a2's window, same sign
            ([150.0, 105.0], 1), // on a1's window's edge: inside
        ]);
        let w = WindowPairs::new(&fa, &fb, 10.0, true);
        assert_eq!(w.len(), 3);
        assert!(!w.is_empty());
        assert!(w.has_candidates(0) && w.has_candidates(1) && w.has_candidates(2));
        // Without the sign, a2 also sees b2.
        assert_eq!(WindowPairs::new(&fa, &fb, 10.0, false).len(), 4);
        // A keypoint far from every other has none; an empty B gives an empty window.
        let lone = features(&[([20.0, 20.0], 1), ([100.0, 140.0], 1)]);
        let w = WindowPairs::new(&lone, &fb, 10.0, true);
        assert!(w.has_candidates(0) && !w.has_candidates(1));
        assert_eq!(w.len(), 1);
        let w = WindowPairs::new(&fa, &features(&[]), 10.0, true);
        assert!(w.is_empty() && !w.has_candidates(0));
        assert_eq!(w.len(), 0);
    }

    #[test]
    fn the_ratio_test_is_strict_at_its_bound() {
        // Lowe's test accepts d1 < ratio · d2 (here on squared distances: ratio² = 0.25).
        assert!(
            !passes_ratio(&n2(0, 1.0, 4.0), 0.5),
            "at the bound: refused"
        );
        assert!(passes_ratio(&n2(0, 0.99, 4.0), 0.5), "below it: kept");
        assert!(!passes_ratio(&n2(0, 1.01, 4.0), 0.5), "above it: refused");
        assert!(
            passes_ratio(&n2(0, 5.0, f32::INFINITY), 0.5),
            "no second: kept"
        );
        assert!(
            !passes_ratio(&NearestTwo::NONE, 0.5),
            "no neighbour: refused"
        );
    }

    #[test]
    fn the_ratio_test_and_the_mutual_check_filter_matches() {
        // a0 → b1 clear and mutual; a1 → b0 ambiguous; a2 → b2 clear but b2 prefers a0.
        let a_to_b = [n2(1, 0.01, 0.5), n2(0, 0.30, 0.32), n2(2, 0.02, 0.9)];
        let b_to_a = [n2(1, 0.3, 0.4), n2(0, 0.01, 0.2), n2(0, 0.015, 0.02)];
        let p = CorrespondenceParams::default();
        let got: Vec<(u32, u32)> = correspondences(&a_to_b, &b_to_a, &p)
            .iter()
            .map(|c| (c.a, c.b))
            .collect();
        assert_eq!(got, vec![(0, 1)]);
        let no_mutual = CorrespondenceParams { mutual: false, ..p };
        let got: Vec<(u32, u32)> = correspondences(&a_to_b, &b_to_a, &no_mutual)
            .iter()
            .map(|c| (c.a, c.b))
            .collect();
        assert_eq!(got, vec![(0, 1), (2, 2)]);
    }

    #[test]
    fn the_correspondence_ratio_divides_by_the_smaller_set() {
        assert_eq!(correspondence_ratio(30, 100, 60), 0.5);
        assert_eq!(correspondence_ratio(3, 0, 60), 0.0);
    }
}
