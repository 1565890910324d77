//! Histograms of visual words (thesis §2.3, §3.3): each feature goes to its nearest word and
//! counts only if it lies closer to that word's centroid than the word's most separated member;
//! term frequency, normalised by the largest count; no idf (§2.3: the robot has no library of
//! documents at run time, only its current image).
//!
//! The nearest word is found by exhaustive search with the vision module's dot-product kernels:
//! at 25–200 words that is faster than the KD-tree (`benches/bovw.rs`, README), and exact.

use crate::vision::nearest_one;

use super::Dictionary;

/// The word of each descriptor (`n × descriptor_len` values), `None` where the nearest word's
/// most separated member is not farther than the descriptor (the distance rule).
///
/// # Panics
///
/// When the descriptors' layout does not fit the dictionary's descriptor length (a bug: the
/// encoder checks the SURF setting against the dictionary once).
pub fn assign_words(dictionary: &Dictionary, descriptors: &[f32]) -> Vec<Option<u32>> {
    let dim = dictionary.descriptor_len();
    assert_eq!(
        descriptors.len() % dim,
        0,
        "descriptors do not have the dictionary's length {dim}"
    );
    let max = dictionary.max_distance();
    nearest_one(descriptors, dictionary.centroids(), dim)
        .iter()
        .map(|n| {
            let w = n.best as usize;
            (n.is_some() && n.best_dist2 < max[w] * max[w]).then_some(n.best)
        })
        .collect()
}

/// Occurrences of each word among the descriptors, under the distance rule.
pub fn word_counts(dictionary: &Dictionary, descriptors: &[f32]) -> Vec<u32> {
    let mut counts = vec![0u32; dictionary.words()];
    for w in assign_words(dictionary, descriptors).into_iter().flatten() {
        counts[w as usize] += 1;
    }
    counts
}

/// Counts divided by the largest (term frequency as thesis §3.3 computes it), in [0, 1]; all
/// zeros when nothing counted.
pub fn normalise_by_largest(counts: &[u32]) -> Vec<f32> {
    let largest = counts.iter().copied().max().unwrap_or(0);
    if largest == 0 {
        return vec![0.0; counts.len()];
    }
    let inv = 1.0 / largest as f32;
    counts.iter().map(|&c| c as f32 * inv).collect()
}

/// Cosine similarity of two vectors (the thesis's Table 4.7 similarity); 0 when either is all
/// zeros.
pub fn cosine_similarity(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len(), "histograms of different lengths");
    let (mut ab, mut aa, mut bb) = (0.0f64, 0.0f64, 0.0f64);
    for (&x, &y) in a.iter().zip(b) {
        let (x, y) = (f64::from(x), f64::from(y));
        ab += x * y;
        aa += x * x;
        bb += y * y;
    }
    if aa == 0.0 || bb == 0.0 {
        return 0.0;
    }
    (ab / (aa.sqrt() * bb.sqrt())) as f32
}

/// The `top` entries of `database` most similar to `query` by cosine similarity: (index,
/// similarity), most similar first, ties to the lower index.
pub fn most_similar(query: &[f32], database: &[Vec<f32>], top: usize) -> Vec<(usize, f32)> {
    let mut scored: Vec<(usize, f32)> = database
        .iter()
        .enumerate()
        .map(|(i, h)| (i, cosine_similarity(query, h)))
        .collect();
    scored.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    scored.truncate(top);
    scored
}
