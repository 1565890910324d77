//! The state: a Bag of Visual Words over SURF features, plus the IR sensors (thesis §2.3, §3.3;
//! Tables 4.6–4.8).
//!
//! ```text
//!   descriptors of many views ─▶ kmeans (k-means++, Lloyd) ─▶ Dictionary (file: dictionary)
//!   frame ─▶ SURF ─▶ histogram (nearest word, distance rule, ÷ largest count)
//!                   └▶ StateEncoder: [histogram, IR near, IR far, IR chest] / ‖·‖₂ ∈ R^(words+3)
//!   retrieval: cosine similarity between histograms (most_similar)
//! ```
//!
//! Depends only on [`crate::vision`] and [`crate::robot`] (CONVENTIONS.md, "Module layering"):
//! nothing here renders. Building a dictionary from rendered views, and the cache of the world's
//! default dictionary, live above, in `experiments::dictionary`.

mod dictionary;
mod histogram;
mod kmeans;
mod state;

pub use dictionary::{Dictionary, DictionaryError, FORMAT_VERSION, MAGIC, Provenance};
pub use histogram::{
    assign_words, cosine_similarity, most_similar, normalise_by_largest, word_counts,
};
pub use kmeans::{Clustering, KMeansParams, kmeans};
pub use state::{BovwError, IrRanges, StateEncoder, l2_normalise};

/// The id of a named random sub-stream (FNV-1a, 64 bits), as the rest of the crate names its
/// streams (ARCHITECTURE.md, "Random streams").
pub const fn stream_id(name: &str) -> u64 {
    let bytes = name.as_bytes();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut i = 0;
    while i < bytes.len() {
        h ^= bytes[i] as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
        i += 1;
    }
    h
}
