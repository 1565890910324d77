//! Exhaustive nearest-neighbour search over flat descriptor arrays (thesis §4.1, "exhaustive
//! search").
//!
//! Descriptors are rows of one flat `f32` array (`n × dim`). The squared Euclidean distance is
//! computed as |a|² + |b|² − 2·a·b, the dot products in eight independent lanes reduced in a
//! fixed order, one query against four rows at a time (register blocking), so the loop
//! vectorises and gives the same bits on every x86-64 machine whatever the vector width: the
//! AVX2 path runs the same operations in the same order as the SSE2 one (no fused multiply-add:
//! Rust does not contract `a * b + c`). The KD-tree computes its distances the same way, so the
//! two searches agree to the bit.
//!
//! For the mutual check both directions are needed; [`nearest_two_both_ways`] fills the whole
//! distance matrix once and reads the nearest neighbours of the rows and of the columns from it.

#[cfg(not(target_arch = "x86_64"))]
use super::dot::Portable;
#[cfg(target_arch = "x86_64")]
use super::dot::Sse2;
use super::dot::{DotKernel, KernelTask, with_best_kernel};

/// The two nearest neighbours of one query: the best match and the distance of the runner-up,
/// for the ratio test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NearestTwo {
    /// Index of the nearest train descriptor (`u32::MAX` when the train set is empty).
    pub best: u32,
    /// Squared distance to it (`f32::INFINITY` when there is none).
    pub best_dist2: f32,
    /// Squared distance to the second nearest (`f32::INFINITY` when there is none).
    pub second_dist2: f32,
}

impl NearestTwo {
    /// No neighbour found yet.
    pub const NONE: Self = Self {
        best: u32::MAX,
        best_dist2: f32::INFINITY,
        second_dist2: f32::INFINITY,
    };

    /// Takes candidate `index` at squared distance `d2` into account. Ties keep the lower index
    /// when candidates arrive in increasing index order.
    #[inline(always)]
    pub fn offer(&mut self, index: u32, d2: f32) {
        if d2 < self.best_dist2 {
            self.second_dist2 = self.best_dist2;
            self.best_dist2 = d2;
            self.best = index;
        } else if d2 < self.second_dist2 {
            self.second_dist2 = d2;
        }
    }

    /// Whether a best neighbour exists.
    pub fn is_some(&self) -> bool {
        self.best != u32::MAX
    }
}

/// Squared Euclidean distance between two descriptors of equal length, summed directly.
#[inline(always)]
pub fn squared_distance(a: &[f32], b: &[f32]) -> f32 {
    debug_assert_eq!(a.len(), b.len());
    let mut lanes = [0.0f32; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..8 {
            let d = x[k] - y[k];
            lanes[k] += d * d;
        }
    }
    let mut tail = 0.0f32;
    for (x, y) in ra.iter().zip(rb) {
        let d = x - y;
        tail += d * d;
    }
    reduce(lanes) + tail
}

/// The lanes' sum in a fixed order.
#[inline(always)]
fn reduce(l: [f32; 8]) -> f32 {
    ((l[0] + l[4]) + (l[1] + l[5])) + ((l[2] + l[6]) + (l[3] + l[7]))
}

/// The dot product of two descriptors, in the order every kernel of [`super::dot`] uses.
#[inline]
pub fn dot(a: &[f32], b: &[f32]) -> f32 {
    #[cfg(target_arch = "x86_64")]
    return Sse2.dot(a, b);
    #[cfg(not(target_arch = "x86_64"))]
    return Portable.dot(a, b);
}

/// Squared distance from the norms and the dot product: |a|² + |b|² − 2·a·b (never below 0).
#[inline(always)]
pub fn distance_from_dot(norm_a: f32, norm_b: f32, dot: f32) -> f32 {
    ((norm_a + norm_b) - 2.0 * dot).max(0.0)
}

/// The two nearest train descriptors of every query, by exhaustive search.
pub fn nearest_two(queries: &[f32], train: &[f32], dim: usize) -> Vec<NearestTwo> {
    nearest_two_both_ways(queries, train, dim).0
}

/// The two nearest neighbours in both directions: for each row of `a` among `b`, and for each
/// row of `b` among `a`, from one pass over the distance matrix.
pub fn nearest_two_both_ways(
    a: &[f32],
    b: &[f32],
    dim: usize,
) -> (Vec<NearestTwo>, Vec<NearestTwo>) {
    assert!(dim > 0, "descriptor length must be positive");
    with_best_kernel(BothWays { a, b, dim })
}

struct BothWays<'a> {
    a: &'a [f32],
    b: &'a [f32],
    dim: usize,
}

impl KernelTask for BothWays<'_> {
    type Output = (Vec<NearestTwo>, Vec<NearestTwo>);

    #[inline(always)]
    fn run<K: DotKernel>(self, kernel: K) -> Self::Output {
        let (a, b, dim) = (self.a, self.b, self.dim);
        // Plain loops, no closures: a closure would be compiled without the kernel's
        // instruction set, and its calls into the kernel would not inline.
        let mut norms_a = Vec::with_capacity(a.len() / dim);
        for d in a.chunks_exact(dim) {
            norms_a.push(kernel.dot(d, d));
        }
        let mut norms_b = Vec::with_capacity(b.len() / dim);
        for d in b.chunks_exact(dim) {
            norms_b.push(kernel.dot(d, d));
        }
        let nb = norms_b.len();
        let mut a_to_b = Vec::with_capacity(norms_a.len());
        let mut b_to_a = vec![NearestTwo::NONE; nb];
        let rows: Vec<&[f32]> = b.chunks_exact(dim).collect();
        let blocks = nb / 4 * 4;
        for (i, (q, &nq)) in a.chunks_exact(dim).zip(&norms_a).enumerate() {
            let mut n = NearestTwo::NONE;
            let mut j = 0;
            while j < blocks {
                let d = kernel.dot_1x4(q, [rows[j], rows[j + 1], rows[j + 2], rows[j + 3]]);
                for (k, &dk) in d.iter().enumerate() {
                    let d2 = distance_from_dot(nq, norms_b[j + k], dk);
                    n.offer((j + k) as u32, d2);
                    b_to_a[j + k].offer(i as u32, d2);
                }
                j += 4;
            }
            for j in blocks..nb {
                let d2 = distance_from_dot(nq, norms_b[j], kernel.dot(q, rows[j]));
                n.offer(j as u32, d2);
                b_to_a[j].offer(i as u32, d2);
            }
            a_to_b.push(n);
        }
        (a_to_b, b_to_a)
    }
}

/// The nearest train descriptor of every query (one way), by exhaustive search: the same
/// distances, hence the same neighbours, as [`nearest_two`]'s best (`second_dist2` is left
/// infinite), without the reverse direction's bookkeeping. For many queries against a few
/// train rows (words of a dictionary, k-means centres), the train norms are computed once.
pub fn nearest_one(queries: &[f32], train: &[f32], dim: usize) -> Vec<NearestTwo> {
    assert!(dim > 0, "descriptor length must be positive");
    with_best_kernel(OneWay {
        queries,
        train,
        dim,
    })
}

struct OneWay<'a> {
    queries: &'a [f32],
    train: &'a [f32],
    dim: usize,
}

impl KernelTask for OneWay<'_> {
    type Output = Vec<NearestTwo>;

    #[inline(always)]
    fn run<K: DotKernel>(self, kernel: K) -> Self::Output {
        let (queries, train, dim) = (self.queries, self.train, self.dim);
        let mut norms = Vec::with_capacity(train.len() / dim);
        for d in train.chunks_exact(dim) {
            norms.push(kernel.dot(d, d));
        }
        let rows: Vec<&[f32]> = train.chunks_exact(dim).collect();
        let nb = rows.len();
        let blocks = nb / 4 * 4;
        let mut out = Vec::with_capacity(queries.len() / dim);
        for q in queries.chunks_exact(dim) {
            let nq = kernel.dot(q, q);
            let mut n = NearestTwo::NONE;
            let mut j = 0;
            while j < blocks {
                let d = kernel.dot_1x4(q, [rows[j], rows[j + 1], rows[j + 2], rows[j + 3]]);
                for (k, &dk) in d.iter().enumerate() {
                    let d2 = distance_from_dot(nq, norms[j + k], dk);
                    if d2 < n.best_dist2 {
                        n.best_dist2 = d2;
                        n.best = (j + k) as u32;
                    }
                }
                j += 4;
            }
            for (j, row) in rows.iter().enumerate().skip(blocks) {
                let d2 = distance_from_dot(nq, norms[j], kernel.dot(q, row));
                if d2 < n.best_dist2 {
                    n.best_dist2 = d2;
                    n.best = j as u32;
                }
            }
            out.push(n);
        }
        out
    }
}

/// A frame's descriptors in groups that are matched only among themselves: by the sign of the
/// Laplacian (Bay et al. 2008, §4.3, "fast indexing for matching": a dark blob on a light
/// background never matches a light blob on a dark one, and half the comparisons are saved), or
/// one group of all.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DescriptorGroups {
    /// The groups: original keypoint indices and their descriptors, contiguous.
    pub groups: Vec<DescriptorGroup>,
    /// Keypoints in all groups.
    pub len: usize,
}

/// One group of [`DescriptorGroups`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DescriptorGroup {
    /// Index of each descriptor in the frame's features.
    pub indices: Vec<u32>,
    /// The descriptors, `indices.len() × dim`.
    pub descriptors: Vec<f32>,
}

impl DescriptorGroups {
    /// The groups of `features`: by the sign of the Laplacian when `by_sign`, else one.
    pub fn new(features: &super::surf::Features, by_sign: bool) -> Self {
        let n_groups = if by_sign { 2 } else { 1 };
        let mut groups = vec![DescriptorGroup::default(); n_groups];
        for (k, kp) in features.keypoints.iter().enumerate() {
            let g = if by_sign && kp.laplacian_sign > 0 {
                1
            } else {
                0
            };
            groups[g].indices.push(k as u32);
            groups[g]
                .descriptors
                .extend_from_slice(features.descriptor(k));
        }
        Self {
            groups,
            len: features.len(),
        }
    }
}

/// [`nearest_two_both_ways`] within matching groups: each descriptor's neighbours are sought in
/// the other frame's group of the same kind only; indices are the frames' own.
pub fn nearest_two_both_ways_grouped(
    a: &DescriptorGroups,
    b: &DescriptorGroups,
    dim: usize,
) -> (Vec<NearestTwo>, Vec<NearestTwo>) {
    let mut a_to_b = vec![NearestTwo::NONE; a.len];
    let mut b_to_a = vec![NearestTwo::NONE; b.len];
    for (ga, gb) in a.groups.iter().zip(&b.groups) {
        let (ab, ba) = nearest_two_both_ways(&ga.descriptors, &gb.descriptors, dim);
        scatter(&ab, &ga.indices, &gb.indices, &mut a_to_b);
        scatter(&ba, &gb.indices, &ga.indices, &mut b_to_a);
    }
    (a_to_b, b_to_a)
}

/// Writes group results (query `i` of the group is `queries[i]`, neighbour `j` is `train[j]`)
/// into the frame-indexed `out`.
pub fn scatter(found: &[NearestTwo], queries: &[u32], train: &[u32], out: &mut [NearestTwo]) {
    for (n, &q) in found.iter().zip(queries) {
        let mut m = *n;
        if m.is_some() {
            m.best = train[m.best as usize];
        }
        out[q as usize] = m;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_one_agrees_with_nearest_two() {
        let q: Vec<f32> = (0..7 * 16)
            .map(|i| ((i * 37 % 101) as f32 / 101.0) - 0.5)
            .collect();
        let t: Vec<f32> = (0..9 * 16)
            .map(|i| ((i * 53 % 97) as f32 / 97.0) - 0.5)
            .collect();
        let one = nearest_one(&q, &t, 16);
        let two = nearest_two(&q, &t, 16);
        for (a, b) in one.iter().zip(&two) {
            assert_eq!(
                (a.best, a.best_dist2.to_bits()),
                (b.best, b.best_dist2.to_bits())
            );
        }
    }

    #[test]
    fn squared_distance_matches_the_definition_for_any_length() {
        for len in [1usize, 7, 8, 13, 64, 128] {
            let a: Vec<f32> = (0..len).map(|k| (k as f32 * 0.37).sin()).collect();
            let b: Vec<f32> = (0..len).map(|k| (k as f32 * 0.11).cos()).collect();
            let want: f64 = a
                .iter()
                .zip(&b)
                .map(|(x, y)| ((x - y) as f64).powi(2))
                .sum();
            assert!(
                (squared_distance(&a, &b) as f64 - want).abs() < 1e-5,
                "len {len}"
            );
        }
    }

    #[test]
    fn nearest_two_finds_the_best_and_the_runner_up() {
        let train = [0.0f32, 0.0, 1.0, 0.0, 0.0, 3.0, 0.9, 0.1];
        let got = nearest_two(&[1.0, 0.0], &train, 2);
        assert_eq!(got[0].best, 1);
        assert!((got[0].best_dist2 - 0.0).abs() < 1e-7);
        assert!((got[0].second_dist2 - 0.02).abs() < 1e-6);
        assert_eq!(nearest_two(&[1.0, 0.0], &[], 2)[0], NearestTwo::NONE);
    }

    #[test]
    fn grouped_search_is_search_within_each_group() {
        use crate::vision::{Features, Keypoint};
        let kp = |sign: i8| Keypoint {
            x: 0.0,
            y: 0.0,
            scale: 1.0,
            orientation_rad: 0.0,
            response: 1.0,
            laplacian_sign: sign,
            octave: 0,
        };
        let make = |d: &[[f32; 2]], s: &[i8]| Features {
            width: 1,
            height: 1,
            keypoints: s.iter().map(|&x| kp(x)).collect(),
            descriptors: d.iter().flatten().copied().collect(),
            descriptor_len: 2,
        };
        let a = make(&[[0.0, 0.0], [1.0, 1.0]], &[1, -1]);
        let b = make(&[[0.1, 0.0], [1.0, 0.9], [0.0, 0.05]], &[-1, 1, 1]);
        let (ab, ba) = nearest_two_both_ways_grouped(
            &DescriptorGroups::new(&a, true),
            &DescriptorGroups::new(&b, true),
            2,
        );
        // a0 (+) sees only b1, b2 (+); a1 (−) only b0 (−).
        assert_eq!((ab[0].best, ab[1].best), (2, 0));
        assert_eq!((ba[0].best, ba[1].best, ba[2].best), (1, 0, 0));
        assert!(ab[1].second_dist2.is_infinite());
        let (all_ab, _) = nearest_two_both_ways_grouped(
            &DescriptorGroups::new(&a, false),
            &DescriptorGroups::new(&b, false),
            2,
        );
        assert_eq!(all_ab, nearest_two(&a.descriptors, &b.descriptors, 2));
    }

    #[test]
    fn the_dot_form_agrees_with_the_direct_distance() {
        let a: Vec<f32> = (0..128).map(|k| (k as f32 * 0.37).sin() * 0.1).collect();
        let b: Vec<f32> = (0..128).map(|k| (k as f32 * 0.11).cos() * 0.1).collect();
        let d = distance_from_dot(dot(&a, &a), dot(&b, &b), dot(&a, &b));
        assert!((d - squared_distance(&a, &b)).abs() < 1e-5);
    }

    #[test]
    fn both_ways_agrees_with_two_one_way_searches() {
        let a: Vec<f32> = (0..5 * 16)
            .map(|k| ((k * 7919) % 101) as f32 / 101.0)
            .collect();
        let b: Vec<f32> = (0..9 * 16)
            .map(|k| ((k * 104_729) % 97) as f32 / 97.0)
            .collect();
        let (ab, ba) = nearest_two_both_ways(&a, &b, 16);
        assert_eq!(ab, nearest_two(&a, &b, 16));
        assert_eq!(ba, nearest_two(&b, &a, 16));
        // The portable kernel gives the same bits as the dispatched one.
        let portable = BothWays {
            a: &a,
            b: &b,
            dim: 16,
        }
        .run(super::super::dot::Portable);
        assert_eq!((ab, ba), portable);
    }
}
