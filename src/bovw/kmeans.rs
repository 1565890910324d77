//! k-means over descriptors: k-means++ seeding (Arthur & Vassilvitskii 2007), then Lloyd's
//! iterations until no descriptor changes its cluster, all deterministic from one
//! `rand_chacha` stream.
//!
//! ```text
//!   seeding:  c₀ = a descriptor drawn uniformly; cᵢ = a descriptor drawn with probability
//!             ∝ D(x)², its squared distance to the nearest centre so far
//!   Lloyd:    assign every descriptor to its nearest centre (exhaustive, the vision module's
//!             dot-product kernels: the same bits on every x86-64 CPU) ─▶ centres := means
//!             (summed in f64, in descriptor order) ─▶ repeat until no assignment changes or
//!             `max_iterations`
//!   empty:    a cluster left without members takes the descriptor farthest from its centre
//!             (lowest index on ties), so that k words always come out
//! ```
//!
//! The assignment step runs on rayon's threads, one descriptor per task with nothing shared, so
//! the result does not depend on the number of threads; every sum is sequential.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::vision::{NearestTwo, nearest_one};

/// Parameters of the clustering.
#[derive(Debug, Clone, PartialEq)]
pub struct KMeansParams {
    /// Clusters, the dictionary's words (default: 50, thesis §3.3).
    pub clusters: usize,
    /// Most Lloyd iterations (default: 100); the clustering usually settles well before.
    pub max_iterations: usize,
}

impl Default for KMeansParams {
    fn default() -> Self {
        Self {
            clusters: 50,
            max_iterations: 100,
        }
    }
}

/// A clustering of a set of descriptors.
#[derive(Debug, Clone, PartialEq)]
pub struct Clustering {
    /// Centres, `clusters × dim` values.
    pub centroids: Vec<f32>,
    /// The cluster of every descriptor and its squared distance to that cluster's centre.
    pub assignment: Vec<NearestTwo>,
    /// Lloyd iterations run.
    pub iterations: usize,
    /// Whether the assignment settled (no change) within `max_iterations`.
    pub converged: bool,
}

/// Nearest centre of every descriptor, in parallel (each independent of the others).
pub(crate) fn assign(data: &[f32], centroids: &[f32], dim: usize) -> Vec<NearestTwo> {
    const CHUNK: usize = 256;
    data.par_chunks(CHUNK * dim)
        .flat_map_iter(|chunk| nearest_one(chunk, centroids, dim))
        .collect()
}

/// k-means++ seeding: `k` distinct descriptors as the first centres.
fn seed_centres(data: &[f32], dim: usize, k: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let n = data.len() / dim;
    let row = |i: usize| &data[i * dim..(i + 1) * dim];
    let mut centres = Vec::with_capacity(k * dim);
    let first = rng.random_range(0..n);
    centres.extend_from_slice(row(first));
    let mut d2: Vec<f32> = assign(data, &centres, dim)
        .iter()
        .map(|a| a.best_dist2)
        .collect();
    while centres.len() < k * dim {
        let total: f64 = d2.iter().map(|&d| f64::from(d)).sum();
        let pick = if total > 0.0 {
            let target = rng.random::<f64>() * total;
            let mut acc = 0.0f64;
            let mut pick = None;
            for (i, &d) in d2.iter().enumerate() {
                acc += f64::from(d);
                if d > 0.0 && acc > target {
                    pick = Some(i);
                    break;
                }
            }
            // Rounding can leave the target just past the sum: the last descriptor with weight.
            pick.or_else(|| d2.iter().rposition(|&d| d > 0.0))
                .unwrap_or(0)
        } else {
            // Fewer distinct descriptors than clusters: repeat one (its cluster stays empty and
            // is refilled below, so it ends a duplicate word).
            rng.random_range(0..n)
        };
        let c = row(pick).to_vec();
        centres.extend_from_slice(&c);
        let fresh = assign(data, &c, dim);
        for (d, f) in d2.iter_mut().zip(&fresh) {
            *d = d.min(f.best_dist2);
        }
    }
    centres
}

/// Clusters `data` (`n × dim` values, `n ≥ clusters ≥ 1`) into `params.clusters` clusters.
///
/// # Panics
///
/// When `data` holds fewer descriptors than clusters, or `dim` is 0: the caller checks (a bug).
pub fn kmeans(data: &[f32], dim: usize, params: &KMeansParams, rng: &mut ChaCha8Rng) -> Clustering {
    assert!(
        dim > 0 && data.len().is_multiple_of(dim),
        "bad descriptor layout"
    );
    let n = data.len() / dim;
    let k = params.clusters;
    assert!(k >= 1 && n >= k, "{n} descriptors cannot make {k} clusters");
    let mut centroids = seed_centres(data, dim, k, rng);
    let mut assignment = assign(data, &centroids, dim);
    let mut iterations = 0;
    let mut converged = false;
    let mut sums = vec![0.0f64; k * dim];
    let mut counts = vec![0usize; k];
    while iterations < params.max_iterations {
        iterations += 1;
        // Update: centres := means of their members.
        sums.iter_mut().for_each(|s| *s = 0.0);
        counts.iter_mut().for_each(|c| *c = 0);
        for (i, a) in assignment.iter().enumerate() {
            let c = a.best as usize;
            counts[c] += 1;
            for (s, &x) in sums[c * dim..(c + 1) * dim]
                .iter_mut()
                .zip(&data[i * dim..(i + 1) * dim])
            {
                *s += f64::from(x);
            }
        }
        for c in 0..k {
            if counts[c] > 0 {
                let inv = 1.0 / counts[c] as f64;
                for (m, &s) in centroids[c * dim..(c + 1) * dim]
                    .iter_mut()
                    .zip(&sums[c * dim..(c + 1) * dim])
                {
                    *m = (s * inv) as f32;
                }
            }
        }
        refill_empty(data, dim, &mut centroids, &counts, &assignment);
        // Assignment.
        let next = assign(data, &centroids, dim);
        let changed = next.iter().zip(&assignment).any(|(a, b)| a.best != b.best);
        assignment = next;
        if !changed {
            converged = true;
            break;
        }
    }
    Clustering {
        centroids,
        assignment,
        iterations,
        converged,
    }
}

/// Gives each empty cluster the descriptor farthest from its own centre (one per empty
/// cluster, each taken once; ties to the lower index).
fn refill_empty(
    data: &[f32],
    dim: usize,
    centroids: &mut [f32],
    counts: &[usize],
    assignment: &[NearestTwo],
) {
    let empty: Vec<usize> = (0..counts.len()).filter(|&c| counts[c] == 0).collect();
    if empty.is_empty() {
        return;
    }
    let mut order: Vec<usize> = (0..assignment.len()).collect();
    order.sort_by(|&a, &b| {
        assignment[b]
            .best_dist2
            .total_cmp(&assignment[a].best_dist2)
            .then(a.cmp(&b))
    });
    for (c, &i) in empty.iter().zip(&order) {
        centroids[c * dim..(c + 1) * dim].copy_from_slice(&data[i * dim..(i + 1) * dim]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// Three tight blobs in 8 dimensions.
    fn blobs() -> Vec<f32> {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let mut out = Vec::new();
        for i in 0..300 {
            let centre = (i % 3) as f32 * 10.0;
            for _ in 0..8 {
                out.push(centre + rng.random_range(-0.5..0.5f32));
            }
        }
        out
    }

    #[test]
    fn kmeans_finds_well_separated_blobs() {
        let data = blobs();
        let params = KMeansParams {
            clusters: 3,
            max_iterations: 50,
        };
        let c = kmeans(&data, 8, &params, &mut ChaCha8Rng::seed_from_u64(0));
        assert!(c.converged);
        // Every blob is one cluster.
        for i in 0..300 {
            assert_eq!(c.assignment[i].best, c.assignment[i % 3].best);
        }
        let mut firsts: Vec<u32> = (0..3).map(|i| c.assignment[i].best).collect();
        firsts.sort();
        firsts.dedup();
        assert_eq!(firsts.len(), 3);
    }

    #[test]
    fn the_same_seed_gives_the_same_bits() {
        let data = blobs();
        let params = KMeansParams {
            clusters: 7,
            max_iterations: 50,
        };
        let a = kmeans(&data, 8, &params, &mut ChaCha8Rng::seed_from_u64(4));
        let b = kmeans(&data, 8, &params, &mut ChaCha8Rng::seed_from_u64(4));
        let bits = |c: &Clustering| c.centroids.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a), bits(&b));
    }

    #[test]
    fn duplicates_still_give_k_clusters() {
        // Two distinct points, four clusters: the seeding repeats, the refill keeps k centres.
        let data: Vec<f32> = (0..10).flat_map(|i| [(i % 2) as f32, 0.0]).collect();
        let params = KMeansParams {
            clusters: 4,
            max_iterations: 10,
        };
        let c = kmeans(&data, 2, &params, &mut ChaCha8Rng::seed_from_u64(1));
        assert_eq!(c.centroids.len(), 8);
        assert!(c.centroids.iter().all(|v| v.is_finite()));
    }
}
