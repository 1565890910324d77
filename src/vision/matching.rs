//! Exhaustive nearest-neighbour search over flat descriptor arrays (thesis §4.1, "exhaustive
//! search").
//!
//! Descriptors are rows of one flat `f32` array (`n × dim`). The distance is the squared
//! Euclidean one, summed in eight independent lanes and reduced in a fixed order, so the loop
//! vectorises and gives the same bits on every x86-64 machine whatever the vector width (no
//! fused multiply-add: Rust does not contract `a * b + c`).
//!
//! For the mutual check both directions are needed; [`nearest_two_both_ways`] fills the whole
//! distance matrix once and reads the nearest neighbours of the rows and of the columns from it.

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

/// Squared Euclidean distance between two descriptors of equal length.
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
    ((lanes[0] + lanes[4]) + (lanes[1] + lanes[5]))
        + ((lanes[2] + lanes[6]) + (lanes[3] + lanes[7]))
        + tail
}

/// The two nearest train descriptors of every query, by exhaustive search.
pub fn nearest_two(queries: &[f32], train: &[f32], dim: usize) -> Vec<NearestTwo> {
    assert!(dim > 0, "descriptor length must be positive");
    queries
        .chunks_exact(dim)
        .map(|q| {
            let mut n = NearestTwo::NONE;
            for (j, t) in train.chunks_exact(dim).enumerate() {
                n.offer(j as u32, squared_distance(q, t));
            }
            n
        })
        .collect()
}

/// The two nearest neighbours in both directions: for each row of `a` among `b`, and for each
/// row of `b` among `a`, from one pass over the distance matrix.
pub fn nearest_two_both_ways(
    a: &[f32],
    b: &[f32],
    dim: usize,
) -> (Vec<NearestTwo>, Vec<NearestTwo>) {
    assert!(dim > 0, "descriptor length must be positive");
    let nb = b.len() / dim;
    let mut a_to_b = Vec::with_capacity(a.len() / dim);
    let mut b_to_a = vec![NearestTwo::NONE; nb];
    for (i, q) in a.chunks_exact(dim).enumerate() {
        let mut n = NearestTwo::NONE;
        for (j, (t, back)) in b.chunks_exact(dim).zip(b_to_a.iter_mut()).enumerate() {
            let d2 = squared_distance(q, t);
            n.offer(j as u32, d2);
            back.offer(i as u32, d2);
        }
        a_to_b.push(n);
    }
    (a_to_b, b_to_a)
}

#[cfg(test)]
mod tests {
    use super::*;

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
    }
}
