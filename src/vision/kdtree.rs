//! A KD-tree over descriptors with approximate best-bin-first search under a budget of visited
//! leaves (Beis & Lowe 1997), as the thesis's OpenCV `CvFeatureTree` (250 leaves, 5 nearest
//! neighbours; §4, p. 47).
//!
//! Build: a node splits its points at the median of the dimension of highest variance (ties to
//! the lower dimension, median ties by index, so the tree is a function of its input), until a
//! node holds at most `leaf_size` points. Points are stored again in leaf order, so a leaf's
//! descriptors are contiguous.
//!
//! Search: descend to the query's leaf, queueing every branch not taken with the lower bound of
//! its cell's distance to the query; then pop the closest queued cell, descend again, and so on,
//! until `max_leaves` leaves have been scanned or no queued cell can hold anything closer than
//! the k-th neighbour found. The bound is exact for the cell's box (the incremental distance of
//! Arya & Mount 1993: a far child's bound is its parent's with the offset in the split dimension
//! replaced), so with an unlimited budget the search is exact.
//!
//! ```text
//!   queue: min-heap of (bound², node, offsets)      offsets: a chain (dim, |q_dim − split|)
//!   pop ─▶ bound² ≥ k-th best? skip ─▶ descend near sides, queue far sides ─▶ scan leaf (+1)
//! ```

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use serde::{Deserialize, Serialize};

use super::dot::{DotKernel, KernelTask, with_best_kernel};
use super::matching::{NearestTwo, distance_from_dot, dot};

/// Parameters of the tree and of its search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct KdTreeParams {
    /// Most leaves scanned per query (default: 250, the thesis's `CvFeatureTree` budget).
    pub max_leaves: usize,
    /// Nearest neighbours sought per query (default: 5, as the thesis); the ratio test reads
    /// the first two.
    pub neighbours: usize,
    /// Most points in a leaf (default: 1, as the trees of Beis & Lowe and `CvFeatureTree`).
    pub leaf_size: usize,
}

impl Default for KdTreeParams {
    fn default() -> Self {
        Self {
            max_leaves: 250,
            neighbours: 5,
            leaf_size: 1,
        }
    }
}

/// A node: an inner node splits at `value` along `dim`; a leaf (`dim == LEAF`) holds the
/// points `a..b` of the reordered arrays.
#[derive(Debug, Clone, Copy)]
struct Node {
    dim: u32,
    value: f32,
    /// Left child, or the first point of a leaf.
    a: u32,
    /// Right child, or one past the last point of a leaf.
    b: u32,
}

const LEAF: u32 = u32::MAX;

/// A KD-tree over a set of descriptors.
#[derive(Debug, Clone)]
pub struct KdTree {
    dim: usize,
    nodes: Vec<Node>,
    /// Descriptors in leaf order.
    points: Vec<f32>,
    /// Original index of each reordered descriptor.
    indices: Vec<u32>,
    /// Squared norm of each reordered descriptor (distances as in exhaustive search).
    norms: Vec<f32>,
    leaf_count: usize,
}

/// One neighbour found by a search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Neighbour {
    /// Index of the descriptor in the set the tree was built on.
    pub index: u32,
    /// Squared Euclidean distance.
    pub dist2: f32,
}

/// What one or many searches cost.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SearchStats {
    /// Queries answered.
    pub queries: usize,
    /// Leaves scanned, over all queries.
    pub leaves_visited: usize,
    /// Most leaves scanned by any one query: never more than the budget.
    pub max_leaves_per_query: usize,
    /// Descriptor distances computed, over all queries.
    pub distances: usize,
}

impl SearchStats {
    fn add(&mut self, leaves: usize, distances: usize) {
        self.queries += 1;
        self.leaves_visited += leaves;
        self.max_leaves_per_query = self.max_leaves_per_query.max(leaves);
        self.distances += distances;
    }
}

#[derive(Debug, Clone, Copy)]
struct Queued {
    bound2: f32,
    node: u32,
    offsets: u32,
}

impl PartialEq for Queued {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Queued {}
impl PartialOrd for Queued {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Queued {
    /// Reversed, so that `BinaryHeap` pops the smallest bound (then the lowest node).
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .bound2
            .total_cmp(&self.bound2)
            .then(other.node.cmp(&self.node))
    }
}

/// Reusable memory of a search.
#[derive(Debug, Clone, Default)]
pub struct SearchScratch {
    heap: BinaryHeap<Queued>,
    /// Offset chains: (dim, offset, parent), parent `u32::MAX` at the root.
    offsets: Vec<(u32, f32, u32)>,
    results: Vec<Neighbour>,
}

impl KdTree {
    /// Builds a tree over `descriptors` (`n × dim`, flat) with leaves of at most `leaf_size`
    /// points (at least 1).
    pub fn build(descriptors: &[f32], dim: usize, leaf_size: usize) -> Self {
        assert!(dim > 0, "descriptor length must be positive");
        let n = descriptors.len() / dim;
        let leaf_size = leaf_size.max(1);
        let mut order: Vec<u32> = (0..n as u32).collect();
        let mut tree = Self {
            dim,
            nodes: Vec::with_capacity(2 * n / leaf_size + 1),
            points: Vec::with_capacity(n * dim),
            indices: Vec::with_capacity(n),
            norms: Vec::with_capacity(n),
            leaf_count: 0,
        };
        if n == 0 {
            return tree;
        }
        let mut stats = vec![(0.0f64, 0.0f64); dim];
        tree.build_node(descriptors, &mut order, 0, n, leaf_size, &mut stats);
        tree
    }

    /// Builds the node over `order[start..end]` and returns its index.
    fn build_node(
        &mut self,
        data: &[f32],
        order: &mut [u32],
        start: usize,
        end: usize,
        leaf_size: usize,
        stats: &mut [(f64, f64)],
    ) -> u32 {
        let id = self.nodes.len() as u32;
        let dim = self.dim;
        if end - start <= leaf_size {
            let first = self.indices.len() as u32;
            for &k in &order[start..end] {
                let p = &data[k as usize * dim..(k as usize + 1) * dim];
                self.indices.push(k);
                self.norms.push(Scalar.dot(p, p));
                self.points.extend_from_slice(p);
            }
            self.nodes.push(Node {
                dim: LEAF,
                value: 0.0,
                a: first,
                b: self.indices.len() as u32,
            });
            self.leaf_count += 1;
            return id;
        }
        // The dimension of highest variance.
        stats.fill((0.0, 0.0));
        for &k in &order[start..end] {
            let p = &data[k as usize * dim..(k as usize + 1) * dim];
            for (s, &v) in stats.iter_mut().zip(p) {
                let v = f64::from(v);
                s.0 += v;
                s.1 += v * v;
            }
        }
        let count = (end - start) as f64;
        let mut split_dim = 0usize;
        let mut best_var = f64::NEG_INFINITY;
        for (d, &(sum, sum2)) in stats.iter().enumerate() {
            let var = sum2 / count - (sum / count).powi(2);
            if var > best_var {
                best_var = var;
                split_dim = d;
            }
        }
        let mid = (end - start) / 2;
        let key = |k: &u32| (data[*k as usize * dim + split_dim], *k);
        order[start..end].select_nth_unstable_by(mid, |x, y| {
            let (a, b) = (key(x), key(y));
            a.0.total_cmp(&b.0).then(a.1.cmp(&b.1))
        });
        let value = key(&order[start + mid]).0;
        self.nodes.push(Node {
            dim: split_dim as u32,
            value,
            a: 0,
            b: 0,
        });
        let left = self.build_node(data, order, start, start + mid, leaf_size, stats);
        let right = self.build_node(data, order, start + mid, end, leaf_size, stats);
        let node = &mut self.nodes[id as usize];
        node.a = left;
        node.b = right;
        id
    }

    /// Number of descriptors in the tree.
    pub fn len(&self) -> usize {
        self.indices.len()
    }

    /// Whether the tree is empty.
    pub fn is_empty(&self) -> bool {
        self.indices.is_empty()
    }

    /// Number of leaves.
    pub fn leaf_count(&self) -> usize {
        self.leaf_count
    }

    /// Descriptor length.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The `k` nearest neighbours of `query` found within `max_leaves` leaves, nearest first
    /// (ties by index), in `scratch`'s result buffer; returns them with the number of leaves
    /// scanned and distances computed.
    pub fn knn<'s>(
        &self,
        query: &[f32],
        k: usize,
        max_leaves: usize,
        scratch: &'s mut SearchScratch,
    ) -> (&'s [Neighbour], usize, usize) {
        self.knn_with(Scalar, query, k, max_leaves, scratch)
    }

    /// [`Self::knn`] with a dot-product kernel.
    #[inline(always)]
    fn knn_with<'s, K: DotKernel>(
        &self,
        kernel: K,
        query: &[f32],
        k: usize,
        max_leaves: usize,
        scratch: &'s mut SearchScratch,
    ) -> (&'s [Neighbour], usize, usize) {
        debug_assert_eq!(query.len(), self.dim);
        let SearchScratch {
            heap,
            offsets,
            results,
        } = scratch;
        heap.clear();
        offsets.clear();
        results.clear();
        if self.nodes.is_empty() || k == 0 || max_leaves == 0 {
            return (results, 0, 0);
        }
        let dim = self.dim;
        let query_norm = kernel.dot(query, query);
        let mut leaves = 0usize;
        let mut distances = 0usize;
        heap.push(Queued {
            bound2: 0.0,
            node: 0,
            offsets: u32::MAX,
        });
        while let Some(entry) = heap.pop() {
            if leaves >= max_leaves {
                break;
            }
            let worst = if results.len() == k {
                results[k - 1].dist2
            } else {
                f32::INFINITY
            };
            if entry.bound2 >= worst {
                // Every other queued cell is at least as far: nothing closer remains.
                break;
            }
            let (mut node, bound2, chain) = (entry.node, entry.bound2, entry.offsets);
            loop {
                let n = self.nodes[node as usize];
                if n.dim == LEAF {
                    for p in n.a..n.b {
                        let p = p as usize;
                        let d = kernel.dot(query, &self.points[p * dim..(p + 1) * dim]);
                        let d2 = distance_from_dot(query_norm, self.norms[p], d);
                        insert(
                            results,
                            k,
                            Neighbour {
                                index: self.indices[p],
                                dist2: d2,
                            },
                        );
                    }
                    distances += (n.b - n.a) as usize;
                    leaves += 1;
                    break;
                }
                let diff = query[n.dim as usize] - n.value;
                let (near, far) = if diff < 0.0 { (n.a, n.b) } else { (n.b, n.a) };
                // The far cell: the offset along the split dimension becomes |diff|.
                let old = offset_in(offsets, chain, n.dim);
                let far_bound2 = bound2 - old * old + diff * diff;
                let worst = if results.len() == k {
                    results[k - 1].dist2
                } else {
                    f32::INFINITY
                };
                if far_bound2 < worst {
                    offsets.push((n.dim, diff.abs(), chain));
                    heap.push(Queued {
                        bound2: far_bound2,
                        node: far,
                        offsets: (offsets.len() - 1) as u32,
                    });
                }
                node = near;
            }
        }
        (results, leaves, distances)
    }

    /// The two nearest neighbours of every query (rows of `queries`), with what the searches
    /// cost.
    pub fn nearest_two_all(
        &self,
        queries: &[f32],
        params: &KdTreeParams,
        scratch: &mut SearchScratch,
    ) -> (Vec<NearestTwo>, SearchStats) {
        with_best_kernel(AllQueries {
            tree: self,
            queries,
            params,
            scratch,
        })
    }
}

/// The plain dot product of [`super::matching::dot`] as a kernel.
#[derive(Debug, Clone, Copy)]
struct Scalar;

impl DotKernel for Scalar {
    #[inline(always)]
    fn dot(self, a: &[f32], b: &[f32]) -> f32 {
        dot(a, b)
    }
    #[inline(always)]
    fn dot_1x4(self, q: &[f32], t: [&[f32]; 4]) -> [f32; 4] {
        t.map(|r| dot(q, r))
    }
}

struct AllQueries<'a> {
    tree: &'a KdTree,
    queries: &'a [f32],
    params: &'a KdTreeParams,
    scratch: &'a mut SearchScratch,
}

impl KernelTask for AllQueries<'_> {
    type Output = (Vec<NearestTwo>, SearchStats);

    #[inline(always)]
    fn run<K: DotKernel>(self, kernel: K) -> Self::Output {
        // Plain loops, no closures: a closure would be compiled without the kernel's
        // instruction set, and its calls into the kernel would not inline.
        let mut stats = SearchStats::default();
        let k = self.params.neighbours.max(2);
        let mut out = Vec::with_capacity(self.queries.len() / self.tree.dim.max(1));
        for q in self.queries.chunks_exact(self.tree.dim) {
            let (found, leaves, distances) =
                self.tree
                    .knn_with(kernel, q, k, self.params.max_leaves, self.scratch);
            stats.add(leaves, distances);
            let mut n = NearestTwo::NONE;
            for f in found.iter().take(2) {
                n.offer(f.index, f.dist2);
            }
            out.push(n);
        }
        (out, stats)
    }
}

/// The offset along `dim` recorded in the chain starting at `link` (0 when none is).
#[inline]
fn offset_in(offsets: &[(u32, f32, u32)], mut link: u32, dim: u32) -> f32 {
    while link != u32::MAX {
        let (d, off, parent) = offsets[link as usize];
        if d == dim {
            return off;
        }
        link = parent;
    }
    0.0
}

/// Inserts `n` into the sorted list of at most `k` neighbours (ties: lower index first).
#[inline]
fn insert(results: &mut Vec<Neighbour>, k: usize, n: Neighbour) {
    let before = |a: &Neighbour, b: &Neighbour| {
        a.dist2 < b.dist2 || (a.dist2 == b.dist2 && a.index < b.index)
    };
    if results.len() == k {
        if !before(&n, &results[k - 1]) {
            return;
        }
        results.pop();
    }
    let pos = results
        .iter()
        .position(|r| before(&n, r))
        .unwrap_or(results.len());
    results.insert(pos, n);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vision::matching::nearest_two;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random_descriptors(n: usize, dim: usize, seed: u64) -> Vec<f32> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n * dim)
            .map(|_| rng.random_range(0.0..1.0f32))
            .collect()
    }

    #[test]
    fn with_an_unlimited_budget_the_search_is_exact() {
        let dim = 16;
        let train = random_descriptors(300, dim, 1);
        let queries = random_descriptors(50, dim, 2);
        for leaf_size in [1, 4, 16] {
            let tree = KdTree::build(&train, dim, leaf_size);
            let params = KdTreeParams {
                max_leaves: usize::MAX,
                neighbours: 2,
                leaf_size,
            };
            let (got, stats) =
                tree.nearest_two_all(&queries, &params, &mut SearchScratch::default());
            assert_eq!(
                got,
                nearest_two(&queries, &train, dim),
                "leaf size {leaf_size}"
            );
            // Pruning: fewer distances than brute force would compute.
            assert!(
                stats.distances < 300 * 50,
                "leaf size {leaf_size}: {stats:?}"
            );
        }
    }

    #[test]
    fn every_point_is_in_exactly_one_leaf() {
        let dim = 8;
        let train = random_descriptors(101, dim, 3);
        let tree = KdTree::build(&train, dim, 3);
        let mut seen = tree.indices.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..101).collect::<Vec<u32>>());
        assert!(
            tree.nodes
                .iter()
                .filter(|n| n.dim == LEAF)
                .all(|n| n.b - n.a <= 3 && n.b > n.a)
        );
    }

    #[test]
    fn the_leaf_budget_is_never_exceeded() {
        let dim = 32;
        let train = random_descriptors(2000, dim, 4);
        let queries = random_descriptors(200, dim, 5);
        let tree = KdTree::build(&train, dim, 1);
        for budget in [1, 7, 50] {
            let params = KdTreeParams {
                max_leaves: budget,
                neighbours: 5,
                leaf_size: 1,
            };
            let (_, stats) = tree.nearest_two_all(&queries, &params, &mut SearchScratch::default());
            assert!(stats.max_leaves_per_query <= budget, "{stats:?}");
            assert_eq!(
                stats.max_leaves_per_query, budget,
                "random data should use the whole budget"
            );
        }
    }

    #[test]
    fn an_empty_tree_finds_nothing() {
        let tree = KdTree::build(&[], 4, 1);
        let mut scratch = SearchScratch::default();
        let (found, leaves, _) = tree.knn(&[0.0; 4], 3, 10, &mut scratch);
        assert!(found.is_empty());
        assert_eq!(leaves, 0);
    }
}
