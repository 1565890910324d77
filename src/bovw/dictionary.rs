//! The dictionary of visual words and its file (thesis §3.3: "for each cluster: centroid,
//! standard deviation and distance to most separated element").
//!
//! File layout (little-endian), version 1:
//!
//! ```text
//!   0        8 bytes   magic "AIBOBOVW"
//!   8        u32       format version (1)
//!   12       u32       H, length of the header
//!   16       H bytes   header, JSON: {"words", "descriptor_len", "provenance": {…}}
//!   16 + H   payload   per word: centroid (descriptor_len × f32), std (f32), max distance
//!                      (f32), members (u32)
//!   end − 32 32 bytes  SHA-256 of everything before it
//! ```
//!
//! A file is refused, with its name, when it is shorter than its header says (truncated),
//! longer, has another magic, version or checksum, or holds values that cannot be a dictionary
//! (no words, a descriptor length other than 64 or 128, non-finite numbers). Saving writes a
//! temporary file beside the target and renames it, so a reader never sees half a file.

use std::io::Write;
use std::path::{Path, PathBuf};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::kmeans::{KMeansParams, assign, kmeans};

/// The file's first bytes.
pub const MAGIC: &[u8; 8] = b"AIBOBOVW";
/// The format version this code writes and reads.
pub const FORMAT_VERSION: u32 = 1;
const CHECKSUM_LEN: usize = 32;
const PREAMBLE_LEN: usize = 16;
/// Largest header accepted (bytes): a header is a few hundred.
const MAX_HEADER_LEN: usize = 1 << 20;

/// Where a dictionary came from: the world and the build.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Provenance {
    /// The world's name.
    pub world: String,
    /// SHA-256 (hex) of the world file and the texture files it names.
    pub world_hash: String,
    /// The dictionary's own seed (not a run's seed).
    pub seed: u64,
    /// Images rendered.
    pub images: usize,
    /// SURF features clustered.
    pub features: usize,
    /// The graphics adapter that rendered the images (views, hence bytes, depend on it).
    pub adapter: String,
    /// Lloyd iterations the clustering ran.
    pub iterations: usize,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Header {
    words: usize,
    descriptor_len: usize,
    provenance: Provenance,
}

/// A dictionary of visual words.
#[derive(Debug, Clone, PartialEq)]
pub struct Dictionary {
    descriptor_len: usize,
    centroids: Vec<f32>,
    std_dev: Vec<f32>,
    max_distance: Vec<f32>,
    members: Vec<u32>,
    provenance: Provenance,
    version: u32,
}

/// Why a dictionary could not be read, written or made.
#[derive(Debug, thiserror::Error)]
pub enum DictionaryError {
    /// The file could not be read or written.
    #[error("{}: {action}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What was being done ("cannot read the dictionary").
        action: &'static str,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Not a dictionary file at all.
    #[error("{}: not an aibo-nav dictionary (no AIBOBOVW magic at byte 0)", path.display())]
    Magic {
        /// The file.
        path: PathBuf,
    },
    /// A format version this code does not read.
    #[error("{}: dictionary format version {found}, this build reads version {supported}", path.display())]
    Version {
        /// The file.
        path: PathBuf,
        /// The file's version.
        found: u32,
        /// The version read here.
        supported: u32,
    },
    /// Shorter or longer than its header says.
    #[error(
        "{}: dictionary is {actual} bytes, its header says {expected} ({}); the file is truncated or was cut or appended to",
        path.display(),
        if actual < expected { "truncated" } else { "too long" }
    )]
    Length {
        /// The file.
        path: PathBuf,
        /// Bytes the header implies.
        expected: usize,
        /// Bytes found.
        actual: usize,
    },
    /// The header is not what the format says.
    #[error("{}: bad dictionary header: {message}", path.display())]
    Header {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The checksum does not match: the file was corrupted.
    #[error("{}: dictionary checksum mismatch (the file is corrupt)", path.display())]
    Checksum {
        /// The file.
        path: PathBuf,
    },
    /// The numbers cannot be a dictionary.
    #[error("{}: invalid dictionary: {message}", path.display())]
    Invalid {
        /// The file (empty for a dictionary made in memory).
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Too few descriptors to make the words.
    #[error("{descriptors} descriptors cannot make a dictionary of {words} words")]
    TooFewDescriptors {
        /// Descriptors given.
        descriptors: usize,
        /// Words asked for.
        words: usize,
    },
}

impl Dictionary {
    /// A dictionary from its parts: `centroids` holds `words × descriptor_len` values, the other
    /// arrays one value per word. Refused when the lengths disagree, the descriptor length is
    /// not 64 or 128, or a value is not finite (or a distance negative).
    pub fn new(
        descriptor_len: usize,
        centroids: Vec<f32>,
        std_dev: Vec<f32>,
        max_distance: Vec<f32>,
        members: Vec<u32>,
        provenance: Provenance,
    ) -> Result<Self, DictionaryError> {
        let d = Self {
            descriptor_len,
            centroids,
            std_dev,
            max_distance,
            members,
            provenance,
            version: FORMAT_VERSION,
        };
        d.check().map_err(|message| DictionaryError::Invalid {
            path: PathBuf::new(),
            message,
        })?;
        Ok(d)
    }

    fn check(&self) -> Result<(), String> {
        if !matches!(self.descriptor_len, 64 | 128) {
            return Err(format!(
                "descriptor length {} (SURF's are 64 or 128)",
                self.descriptor_len
            ));
        }
        let words = self.std_dev.len();
        if words == 0 {
            return Err("no words".into());
        }
        if self.centroids.len() != words * self.descriptor_len
            || self.max_distance.len() != words
            || self.members.len() != words
        {
            return Err(format!(
                "{} centroid values, {} deviations, {} distances, {} member counts for {words} words of {} values",
                self.centroids.len(),
                self.std_dev.len(),
                self.max_distance.len(),
                self.members.len(),
                self.descriptor_len
            ));
        }
        if let Some(i) = self.centroids.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "word {}: centroid value {} is not finite",
                i / self.descriptor_len,
                i % self.descriptor_len
            ));
        }
        for (w, (&s, &m)) in self.std_dev.iter().zip(&self.max_distance).enumerate() {
            if !(s.is_finite() && s >= 0.0 && m.is_finite() && m >= 0.0) {
                return Err(format!(
                    "word {w}: standard deviation {s} or max distance {m} is not a finite number ≥ 0"
                ));
            }
        }
        Ok(())
    }

    /// Clusters descriptors (`n × descriptor_len` values) into `words` words with k-means
    /// (k-means++ seeding from `seed`'s `bovw_kmeans` stream) and measures each word: its
    /// members' standard deviation (the root mean square of their distances to the centroid)
    /// and the distance of its most separated member. `provenance.features` and
    /// `provenance.iterations` are filled in here.
    pub fn from_descriptors(
        descriptors: &[f32],
        descriptor_len: usize,
        words: usize,
        seed: u64,
        mut provenance: Provenance,
    ) -> Result<Self, DictionaryError> {
        let n = descriptors.len().checked_div(descriptor_len).unwrap_or(0);
        if words == 0 || n < words {
            return Err(DictionaryError::TooFewDescriptors {
                descriptors: n,
                words,
            });
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(super::stream_id("bovw_kmeans"));
        let params = KMeansParams {
            clusters: words,
            ..KMeansParams::default()
        };
        let clustering = kmeans(descriptors, descriptor_len, &params, &mut rng);
        // The members and their distances as the histogram measures them (the same kernel).
        let assignment = assign(descriptors, &clustering.centroids, descriptor_len);
        let mut sum_d2 = vec![0.0f64; words];
        let mut max_d2 = vec![0.0f32; words];
        let mut members = vec![0u32; words];
        for a in &assignment {
            let w = a.best as usize;
            sum_d2[w] += f64::from(a.best_dist2);
            max_d2[w] = max_d2[w].max(a.best_dist2);
            members[w] += 1;
        }
        let std_dev = sum_d2
            .iter()
            .zip(&members)
            .map(|(&s, &m)| {
                if m > 0 {
                    (s / f64::from(m)).sqrt() as f32
                } else {
                    0.0
                }
            })
            .collect();
        let max_distance = max_d2.iter().map(|d| d.sqrt()).collect();
        provenance.features = n;
        provenance.iterations = clustering.iterations;
        Self::new(
            descriptor_len,
            clustering.centroids,
            std_dev,
            max_distance,
            members,
            provenance,
        )
    }

    /// Number of words.
    pub fn words(&self) -> usize {
        self.std_dev.len()
    }

    /// Values per descriptor (and per centroid).
    pub fn descriptor_len(&self) -> usize {
        self.descriptor_len
    }

    /// All centroids, `words × descriptor_len` values.
    pub fn centroids(&self) -> &[f32] {
        &self.centroids
    }

    /// The centroid of word `w`.
    pub fn centroid(&self, w: usize) -> &[f32] {
        &self.centroids[w * self.descriptor_len..(w + 1) * self.descriptor_len]
    }

    /// Standard deviation of each word's members: √(mean of their squared distances to the
    /// centroid).
    pub fn std_dev(&self) -> &[f32] {
        &self.std_dev
    }

    /// Distance from each word's centroid to its most separated member: a feature counts for a
    /// word only closer than this (thesis §3.3).
    pub fn max_distance(&self) -> &[f32] {
        &self.max_distance
    }

    /// Members of each word in the clustered set.
    pub fn members(&self) -> &[u32] {
        &self.members
    }

    /// Where it came from.
    pub fn provenance(&self) -> &Provenance {
        &self.provenance
    }

    /// The format version it was read with (or will be written with).
    pub fn version(&self) -> u32 {
        self.version
    }

    /// The file's bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let header = serde_json::to_vec(&Header {
            words: self.words(),
            descriptor_len: self.descriptor_len,
            provenance: self.provenance.clone(),
        })
        .expect("the header serialises");
        let mut out = Vec::with_capacity(
            PREAMBLE_LEN + header.len() + payload_len(self.words(), self.descriptor_len) + 32,
        );
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&(header.len() as u32).to_le_bytes());
        out.extend_from_slice(&header);
        for w in 0..self.words() {
            for v in self.centroid(w) {
                out.extend_from_slice(&v.to_le_bytes());
            }
            out.extend_from_slice(&self.std_dev[w].to_le_bytes());
            out.extend_from_slice(&self.max_distance[w].to_le_bytes());
            out.extend_from_slice(&self.members[w].to_le_bytes());
        }
        let sum = Sha256::digest(&out);
        out.extend_from_slice(&sum);
        out
    }

    /// A dictionary from a file's bytes; `path` names the file in errors.
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Self, DictionaryError> {
        let p = || path.to_path_buf();
        if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
            return Err(DictionaryError::Magic { path: p() });
        }
        if bytes.len() < PREAMBLE_LEN {
            return Err(DictionaryError::Length {
                path: p(),
                expected: PREAMBLE_LEN,
                actual: bytes.len(),
            });
        }
        let u32_at =
            |o: usize| u32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
        let version = u32_at(8);
        if version != FORMAT_VERSION {
            return Err(DictionaryError::Version {
                path: p(),
                found: version,
                supported: FORMAT_VERSION,
            });
        }
        let header_len = u32_at(12) as usize;
        if header_len > MAX_HEADER_LEN {
            return Err(DictionaryError::Header {
                path: p(),
                message: format!("header of {header_len} bytes (at most {MAX_HEADER_LEN})"),
            });
        }
        let header_end = PREAMBLE_LEN + header_len;
        if bytes.len() < header_end {
            return Err(DictionaryError::Length {
                path: p(),
                expected: header_end + CHECKSUM_LEN,
                actual: bytes.len(),
            });
        }
        let header: Header =
            serde_json::from_slice(&bytes[PREAMBLE_LEN..header_end]).map_err(|e| {
                DictionaryError::Header {
                    path: p(),
                    message: format!("{e} (the JSON at bytes {PREAMBLE_LEN}…{header_end})"),
                }
            })?;
        if !matches!(header.descriptor_len, 64 | 128) || header.words == 0 || header.words > 1 << 20
        {
            return Err(DictionaryError::Header {
                path: p(),
                message: format!(
                    "{} words of descriptor length {} (expected 1 or more words of 64 or 128)",
                    header.words, header.descriptor_len
                ),
            });
        }
        let expected = header_end + payload_len(header.words, header.descriptor_len) + CHECKSUM_LEN;
        if bytes.len() != expected {
            return Err(DictionaryError::Length {
                path: p(),
                expected,
                actual: bytes.len(),
            });
        }
        let body = &bytes[..expected - CHECKSUM_LEN];
        if Sha256::digest(body).as_slice() != &bytes[expected - CHECKSUM_LEN..] {
            return Err(DictionaryError::Checksum { path: p() });
        }
        let (words, dim) = (header.words, header.descriptor_len);
        let mut centroids = Vec::with_capacity(words * dim);
        let (mut std_dev, mut max_distance, mut members) = (
            Vec::with_capacity(words),
            Vec::with_capacity(words),
            Vec::with_capacity(words),
        );
        let f32_at = |o: usize| f32::from_bits(u32_at(o));
        let mut o = header_end;
        for _ in 0..words {
            for _ in 0..dim {
                centroids.push(f32_at(o));
                o += 4;
            }
            std_dev.push(f32_at(o));
            max_distance.push(f32_at(o + 4));
            members.push(u32_at(o + 8));
            o += 12;
        }
        let d = Self {
            descriptor_len: dim,
            centroids,
            std_dev,
            max_distance,
            members,
            provenance: header.provenance,
            version,
        };
        d.check()
            .map_err(|message| DictionaryError::Invalid { path: p(), message })?;
        Ok(d)
    }

    /// Reads a dictionary file.
    pub fn load(path: &Path) -> Result<Dictionary, DictionaryError> {
        let bytes = std::fs::read(path).map_err(|source| DictionaryError::Io {
            path: path.to_path_buf(),
            action: "cannot read the dictionary",
            source,
        })?;
        Self::from_bytes(&bytes, path)
    }

    /// Writes the dictionary to `path` atomically: a temporary file beside it, then a rename.
    pub fn save(&self, path: &Path) -> Result<(), DictionaryError> {
        let io = |action, source| DictionaryError::Io {
            path: path.to_path_buf(),
            action,
            source,
        };
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "dictionary".into());
        let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
        let result = (|| {
            let mut f = std::fs::File::create(&tmp)?;
            f.write_all(&self.to_bytes())?;
            f.sync_all()?;
            std::fs::rename(&tmp, path)
        })();
        if let Err(e) = result {
            let _ = std::fs::remove_file(&tmp);
            return Err(io("cannot write the dictionary", e));
        }
        Ok(())
    }
}

fn payload_len(words: usize, descriptor_len: usize) -> usize {
    words * (descriptor_len * 4 + 12)
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn provenance() -> Provenance {
        Provenance {
            world: "test".into(),
            world_hash: "00".into(),
            seed: 0,
            images: 0,
            features: 0,
            adapter: "none".into(),
            iterations: 0,
        }
    }

    fn small() -> Dictionary {
        let dim = 64;
        let centroids = (0..3 * dim).map(|i| (i as f32 * 0.37).sin()).collect();
        Dictionary::new(
            dim,
            centroids,
            vec![0.1, 0.2, 0.3],
            vec![0.5, 0.6, 0.7],
            vec![4, 5, 6],
            provenance(),
        )
        .unwrap()
    }

    #[test]
    fn bytes_round_trip_exactly() {
        let d = small();
        let bytes = d.to_bytes();
        let back = Dictionary::from_bytes(&bytes, Path::new("x.bovw")).unwrap();
        assert_eq!(back, d);
        assert_eq!(back.to_bytes(), bytes);
    }

    #[test]
    fn a_flipped_payload_bit_fails_the_checksum() {
        let mut bytes = small().to_bytes();
        let n = bytes.len();
        bytes[n - 40] ^= 1;
        let err = Dictionary::from_bytes(&bytes, Path::new("x.bovw")).unwrap_err();
        assert!(matches!(err, DictionaryError::Checksum { .. }), "{err}");
    }

    #[test]
    fn parts_that_disagree_are_refused() {
        let err = Dictionary::new(
            64,
            vec![0.0; 64],
            vec![0.1, 0.2],
            vec![1.0],
            vec![1],
            provenance(),
        )
        .unwrap_err();
        assert!(err.to_string().contains("for 2 words"), "{err}");
        let err = Dictionary::new(
            32,
            vec![0.0; 32],
            vec![0.1],
            vec![1.0],
            vec![1],
            provenance(),
        )
        .unwrap_err();
        assert!(err.to_string().contains("descriptor length 32"), "{err}");
    }
}
