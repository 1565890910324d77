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
//! replaced), so with an unlimited budget the search is exact; and since a cell's bound is never
//! below its parent's, the leaves come out in the order of their boxes' distances to the query:
//! a budget of m leaves scans the m leaves nearest to the query.
//!
//! ```text
//!   queue: min-heap of (bound², cell)       cell: (node, dim, |q_dim − split|, parent cell)
//!   pop ─▶ bound² ≥ k-th best? stop ─▶ descend near sides, queue far sides ─▶ leaf (+1)
//!                                        leaves' points ─▶ distances four at a time (1×4 kernel)
//! ```
//!
//! **The budget and the leaf size.** The budget counts leaves, as `CvFeatureTree`'s `emax` does.
//! `CvFeatureTree`'s leaves hold one descriptor (`leaf_size` 1 here), so its 250 leaves are 250
//! descriptors. The default here is leaves of at most 8 descriptors: a median split leaves 4 to
//! 8 in each (on a frame's sign groups of 115–170 descriptors, 5.5 on average), so 250 leaves
//! are some 1,400 descriptors, at most 2,000. What a leaf costs beyond its distances (a pop and
//! a push of the queue, a descent, mostly jumps the CPU cannot predict) is paid per leaf, not
//! per descriptor: on a frame pair, leaves of 8 take a third of the time of leaves of 1
//! (README). On a frame's groups either budget covers the whole tree: every leaf is visited (in
//! 128 dimensions a cell's bound seldom reaches the 5th neighbour's distance, so the bound
//! rarely ends the search early) and the neighbours are exact; the budget binds on larger sets
//! (`tests/kdtree_agreement.rs` pools 5,000 descriptors in leaves of 1).

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use serde::{Deserialize, Serialize};

use super::dot::{DotKernel, KernelTask, with_best_kernel};
use super::matching::{DescriptorGroups, NearestTwo, distance_from_dot, dot, scatter};

/// Parameters of the tree and of its search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct KdTreeParams {
    /// Most leaves scanned per query (default: 250, the thesis's `CvFeatureTree` budget; see
    /// the module's notes for what a leaf holds).
    pub max_leaves: usize,
    /// Nearest neighbours sought per query (default: 5, as the thesis); the ratio test reads
    /// the first two.
    pub neighbours: usize,
    /// Most points in a leaf (default: 8, so a leaf holds 4 to 8; 1 gives the leaves of one
    /// descriptor of Beis & Lowe and `CvFeatureTree`, at three times the cost on a frame pair).
    pub leaf_size: usize,
}

impl Default for KdTreeParams {
    fn default() -> Self {
        Self {
            max_leaves: 250,
            neighbours: 5,
            leaf_size: 8,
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
    /// Adds the costs of another batch of searches.
    pub fn merge(&mut self, other: &SearchStats) {
        self.queries += other.queries;
        self.leaves_visited += other.leaves_visited;
        self.max_leaves_per_query = self.max_leaves_per_query.max(other.max_leaves_per_query);
        self.distances += other.distances;
    }

    fn add(&mut self, leaves: usize, distances: usize) {
        self.queries += 1;
        self.leaves_visited += leaves;
        self.max_leaves_per_query = self.max_leaves_per_query.max(leaves);
        self.distances += distances;
    }
}

/// A cell queued for later: the far side of a split passed on the way down, with the offset of
/// the query from it along the split dimension. Its `parent` links to the record of the cell it
/// was split from, so that the chain of records from a cell up to the root holds the offsets of
/// the query from the cell's box along every dimension split on the way (the latest per
/// dimension first).
#[derive(Debug, Clone, Copy)]
struct Cell {
    node: u32,
    dim: u32,
    offset: f32,
    parent: u32,
    /// The dimensions split on in the chain (dimension d as bit d mod 128): where a split's
    /// dimension is not among them, its old offset is 0 and the chain need not be read.
    dims: u128,
}

/// The bit of dimension `d` in [`Cell::dims`].
#[inline(always)]
fn dim_bit(d: u32) -> u128 {
    1u128 << (d % 128)
}

/// No cell: the end of a chain.
const NO_CELL: u32 = u32::MAX;

/// The heap key of a queued cell: its bound² (non-negative, so its bits order as the number)
/// above the index of its record, so that the smallest bound pops first and equal bounds in
/// the order they were queued.
#[inline(always)]
fn heap_key(bound2: f32, cell: u32) -> u64 {
    let b = if bound2 > 0.0 { bound2 } else { 0.0 };
    (u64::from(b.to_bits()) << 32) | u64::from(cell)
}

/// Reusable memory of a search.
#[derive(Debug, Clone, Default)]
pub struct SearchScratch {
    /// Queued cells by [`heap_key`], the smallest on top.
    heap: BinaryHeap<Reverse<u64>>,
    /// The records of queued cells (and of their ancestors' offsets).
    cells: Vec<Cell>,
    /// Points of visited leaves whose distances are not computed yet.
    pending: Vec<u32>,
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
        let mut sums = vec![0.0f32; 2 * dim];
        tree.build_node(descriptors, &mut order, 0, n, leaf_size, &mut sums);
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
        sums: &mut [f32],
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
        // The dimension of highest variance: n²·variance = n·Σv² − (Σv)², compared in f32
        // (every kernel sums each dimension in the same order, so the tree is the same).
        let (sum, sum2) = sums.split_at_mut(dim);
        with_best_kernel(ColumnSums {
            data,
            rows: &order[start..end],
            sum,
            sum2,
        });
        let count = (end - start) as f32;
        let mut split_dim = 0usize;
        let mut best_var = f32::NEG_INFINITY;
        for (d, (&s, &s2)) in sum.iter().zip(sum2.iter()).enumerate() {
            let var = count * s2 - s * s;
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
        let left = self.build_node(data, order, start, start + mid, leaf_size, sums);
        let right = self.build_node(data, order, start + mid, end, leaf_size, sums);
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
    ///
    /// The leaves come out of the queue in the order of their bounds, whatever the distances
    /// found; the distances of their points are computed four at a time (the query read once
    /// for four rows), so the k-th best distance that prunes the queue and ends the search may
    /// not yet count up to three points already visited. That can only keep a cell that a
    /// fresh distance would have dropped, never drop one it would have kept: the search visits
    /// the leaves that one computing every distance at once would visit, in the same order, and
    /// at most continues past the point where that one would have stopped with its neighbours
    /// exact (never past the budget); the neighbours are the same.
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
            cells,
            pending,
            results,
        } = scratch;
        heap.clear();
        cells.clear();
        pending.clear();
        results.clear();
        if self.nodes.is_empty() || k == 0 || max_leaves == 0 {
            return (results, 0, 0);
        }
        let query_norm = kernel.dot(query, query);
        let mut leaves = 0usize;
        let mut distances = 0usize;
        // The k-th best distance among the points scanned so far.
        let mut worst = f32::INFINITY;
        let (mut node, mut bound2, mut chain, mut dims) = (0u32, 0.0f32, NO_CELL, 0u128);
        loop {
            // Down to the leaf of the query in this cell, queueing the far sides.
            loop {
                let n = self.nodes[node as usize];
                if n.dim == LEAF {
                    // The leaf's rows are contiguous: blocks of four at once, the rest pending.
                    let mut p = n.a;
                    while p + 4 <= n.b {
                        self.scan4(
                            kernel,
                            query,
                            query_norm,
                            [p, p + 1, p + 2, p + 3],
                            k,
                            results,
                        );
                        p += 4;
                    }
                    distances += (p - n.a) as usize;
                    pending.extend(p..n.b);
                    leaves += 1;
                    break;
                }
                let diff = query[n.dim as usize] - n.value;
                let (near, far) = if diff < 0.0 { (n.a, n.b) } else { (n.b, n.a) };
                // The far cell: the offset along the split dimension becomes |diff|.
                let bit = dim_bit(n.dim);
                let old = if dims & bit == 0 {
                    0.0
                } else {
                    offset_in(cells, chain, n.dim)
                };
                let far_bound2 = bound2 - old * old + diff * diff;
                if far_bound2 < worst {
                    let id = cells.len() as u32;
                    cells.push(Cell {
                        node: far,
                        dim: n.dim,
                        offset: diff.abs(),
                        parent: chain,
                        dims: dims | bit,
                    });
                    heap.push(Reverse(heap_key(far_bound2, id)));
                }
                node = near;
            }
            if pending.len() >= 4 {
                distances += self.scan(kernel, query, query_norm, pending, false, k, results);
            }
            if results.len() == k {
                worst = results[k - 1].dist2;
            }
            if leaves >= max_leaves {
                break;
            }
            let Some(Reverse(key)) = heap.pop() else {
                break;
            };
            bound2 = f32::from_bits((key >> 32) as u32);
            if bound2 >= worst {
                // Every other queued cell is at least as far: nothing closer remains.
                break;
            }
            chain = key as u32;
            let cell = &cells[chain as usize];
            (node, dims) = (cell.node, cell.dims);
        }
        distances += self.scan(kernel, query, query_norm, pending, true, k, results);
        (results, leaves, distances)
    }

    /// Computes the distances of the pending points four at a time, and of the last one to
    /// three one at a time where `all` (else they stay pending), and takes them into `results`;
    /// returns how many distances it computed. Each distance has the same bits either way.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn scan<K: DotKernel>(
        &self,
        kernel: K,
        query: &[f32],
        query_norm: f32,
        pending: &mut Vec<u32>,
        all: bool,
        k: usize,
        results: &mut Vec<Neighbour>,
    ) -> usize {
        let dim = self.dim;
        let row = |p: u32| &self.points[p as usize * dim..(p as usize + 1) * dim];
        let full = if all {
            pending.len()
        } else {
            pending.len() / 4 * 4
        };
        let mut i = 0;
        while i + 4 <= full {
            let ps = [pending[i], pending[i + 1], pending[i + 2], pending[i + 3]];
            self.scan4(kernel, query, query_norm, ps, k, results);
            i += 4;
        }
        while i < full {
            let p = pending[i];
            let dist2 = distance_from_dot(
                query_norm,
                self.norms[p as usize],
                kernel.dot(query, row(p)),
            );
            insert(
                results,
                k,
                Neighbour {
                    index: self.indices[p as usize],
                    dist2,
                },
            );
            i += 1;
        }
        pending.drain(..full);
        full
    }

    /// Takes the four points `ps` into `results`, their distances from one 1×4 kernel call.
    #[inline(always)]
    fn scan4<K: DotKernel>(
        &self,
        kernel: K,
        query: &[f32],
        query_norm: f32,
        ps: [u32; 4],
        k: usize,
        results: &mut Vec<Neighbour>,
    ) {
        let dim = self.dim;
        let d = kernel.dot_1x4(
            query,
            ps.map(|p| &self.points[p as usize * dim..(p as usize + 1) * dim]),
        );
        for (&p, &dot) in ps.iter().zip(&d) {
            let dist2 = distance_from_dot(query_norm, self.norms[p as usize], dot);
            insert(
                results,
                k,
                Neighbour {
                    index: self.indices[p as usize],
                    dist2,
                },
            );
        }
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

/// The sums of every dimension's values and of their squares over some rows of `data`, each
/// summed over the rows in order (a loop that vectorises across dimensions, compiled for the
/// best instruction set by [`with_best_kernel`]; the kernel itself is not used).
struct ColumnSums<'a> {
    data: &'a [f32],
    rows: &'a [u32],
    sum: &'a mut [f32],
    sum2: &'a mut [f32],
}

impl KernelTask for ColumnSums<'_> {
    type Output = ();

    #[inline(always)]
    fn run<K: DotKernel>(self, _kernel: K) {
        let dim = self.sum.len();
        self.sum.fill(0.0);
        self.sum2.fill(0.0);
        for &r in self.rows {
            let p = &self.data[r as usize * dim..(r as usize + 1) * dim];
            for ((s, s2), &v) in self.sum.iter_mut().zip(self.sum2.iter_mut()).zip(p) {
                *s += v;
                *s2 += v * v;
            }
        }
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
fn offset_in(cells: &[Cell], mut link: u32, dim: u32) -> f32 {
    while link != NO_CELL {
        let c = cells[link as usize];
        if c.dim == dim {
            return c.offset;
        }
        link = c.parent;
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

/// One tree per matching group of a frame (the groups' descriptors, `dim` values each).
pub fn build_group_trees(groups: &DescriptorGroups, dim: usize, leaf_size: usize) -> Vec<KdTree> {
    groups
        .groups
        .iter()
        .map(|g| KdTree::build(&g.descriptors, dim, leaf_size))
        .collect()
}

/// The KD-tree counterpart of `nearest_two_both_ways_grouped`: A's two nearest neighbours in B
/// and B's in A, group by group (`trees_a`, `trees_b` from [`build_group_trees`]), indexed by
/// frame feature, with what the searches cost.
pub fn nearest_two_both_ways_trees(
    a: &DescriptorGroups,
    b: &DescriptorGroups,
    trees_a: &[KdTree],
    trees_b: &[KdTree],
    params: &KdTreeParams,
    scratch: &mut SearchScratch,
) -> (Vec<NearestTwo>, Vec<NearestTwo>, SearchStats) {
    let mut a_to_b = vec![NearestTwo::NONE; a.len];
    let mut b_to_a = vec![NearestTwo::NONE; b.len];
    let mut stats = SearchStats::default();
    for (g, (ga, gb)) in a.groups.iter().zip(&b.groups).enumerate() {
        let (ab, s1) = trees_b[g].nearest_two_all(&ga.descriptors, params, scratch);
        let (ba, s2) = trees_a[g].nearest_two_all(&gb.descriptors, params, scratch);
        scatter(&ab, &ga.indices, &gb.indices, &mut a_to_b);
        scatter(&ba, &gb.indices, &ga.indices, &mut b_to_a);
        stats.merge(&s1);
        stats.merge(&s2);
    }
    (a_to_b, b_to_a, stats)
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
        for leaf_size in [1, 8] {
            let tree = KdTree::build(&train, dim, leaf_size);
            for budget in [1, 7, 50] {
                let params = KdTreeParams {
                    max_leaves: budget,
                    neighbours: 5,
                    leaf_size,
                };
                let (_, stats) =
                    tree.nearest_two_all(&queries, &params, &mut SearchScratch::default());
                assert!(stats.max_leaves_per_query <= budget, "{stats:?}");
                assert_eq!(
                    stats.max_leaves_per_query, budget,
                    "random data should use the whole budget"
                );
            }
        }
    }

    /// The leaves of `tree` with their boxes' squared distances to `q` (in f64), nearest first.
    fn leaves_by_box_distance(tree: &KdTree, q: &[f32]) -> Vec<(f64, Node)> {
        fn walk(
            tree: &KdTree,
            id: u32,
            lo: &mut [f32],
            hi: &mut [f32],
            q: &[f32],
            out: &mut Vec<(f64, Node)>,
        ) {
            let n = tree.nodes[id as usize];
            if n.dim == LEAF {
                let d2 = q
                    .iter()
                    .zip(lo.iter().zip(hi.iter()))
                    .map(|(&v, (&l, &h))| {
                        let off = (f64::from(l) - f64::from(v)).max(f64::from(v) - f64::from(h));
                        off.max(0.0).powi(2)
                    })
                    .sum();
                out.push((d2, n));
                return;
            }
            let d = n.dim as usize;
            let old_hi = std::mem::replace(&mut hi[d], n.value);
            walk(tree, n.a, lo, hi, q, out);
            hi[d] = old_hi;
            let old_lo = std::mem::replace(&mut lo[d], n.value);
            walk(tree, n.b, lo, hi, q, out);
            lo[d] = old_lo;
        }
        let dim = tree.dim();
        let (mut lo, mut hi) = (vec![f32::NEG_INFINITY; dim], vec![f32::INFINITY; dim]);
        let mut out = Vec::new();
        walk(tree, 0, &mut lo, &mut hi, q, &mut out);
        out.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.a.cmp(&y.1.a)));
        out
    }

    #[test]
    fn a_budget_of_m_leaves_finds_the_neighbours_among_the_m_nearest_leaves() {
        // Best-bin-first: the leaves come out in the order of their boxes' distances, so the
        // neighbours found within m leaves are the nearest points of the m nearest boxes.
        let dim = 16;
        let train = random_descriptors(600, dim, 6);
        let queries = random_descriptors(40, dim, 7);
        let k = 5;
        let mut scratch = SearchScratch::default();
        for leaf_size in [1, 3, 8] {
            let tree = KdTree::build(&train, dim, leaf_size);
            for budget in [1, 2, 5, 17, 60] {
                for q in queries.chunks_exact(dim) {
                    let qn = dot(q, q);
                    let mut want: Vec<Neighbour> = Vec::new();
                    for (_, leaf) in leaves_by_box_distance(&tree, q).iter().take(budget) {
                        for p in leaf.a as usize..leaf.b as usize {
                            let d = dot(q, &tree.points[p * dim..(p + 1) * dim]);
                            let n = Neighbour {
                                index: tree.indices[p],
                                dist2: distance_from_dot(qn, tree.norms[p], d),
                            };
                            insert(&mut want, k, n);
                        }
                    }
                    let (got, leaves, _) = tree.knn(q, k, budget, &mut scratch);
                    assert!(leaves <= budget);
                    assert_eq!(got, &want[..], "leaf size {leaf_size}, budget {budget}");
                }
            }
        }
    }

    #[test]
    fn every_kernel_finds_the_same_neighbours_with_the_same_bits() {
        let dim = 128;
        let train = random_descriptors(300, dim, 8);
        let queries = random_descriptors(60, dim, 9);
        let params = KdTreeParams {
            max_leaves: 20,
            neighbours: 5,
            leaf_size: 3,
        };
        let tree = KdTree::build(&train, dim, params.leaf_size);
        let mut scratch = SearchScratch::default();
        let (fast, _) = tree.nearest_two_all(&queries, &params, &mut scratch);
        for (q, f) in queries.chunks_exact(dim).zip(&fast) {
            let (found, _, _) = tree.knn(q, params.neighbours, params.max_leaves, &mut scratch);
            assert_eq!(
                (f.best, f.best_dist2.to_bits()),
                (found[0].index, found[0].dist2.to_bits())
            );
            assert_eq!(f.second_dist2.to_bits(), found[1].dist2.to_bits());
        }
    }

    #[test]
    fn heap_keys_order_by_bound_then_by_queueing() {
        let bounds = [0.0f32, 1e-30, 1e-3, 0.25, 0.2500001, 3.0, f32::INFINITY];
        for w in bounds.windows(2) {
            assert!(heap_key(w[0], 7) < heap_key(w[1], 0), "{w:?}");
        }
        assert!(heap_key(0.5, 1) < heap_key(0.5, 2));
        // Rounding below zero counts as zero.
        assert_eq!(heap_key(-1e-9, 3), heap_key(0.0, 3));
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
