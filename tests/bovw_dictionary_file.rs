//! Guards the dictionary file: it round-trips exactly, the same seed gives the same bytes and
//! another seed other bytes, and a truncated file, one with the wrong descriptor length, a
//! corrupted one and a random file are each refused with an error naming the file.

use std::path::Path;

use aibo_nav::bovw::{Dictionary, DictionaryError, Provenance};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn provenance() -> Provenance {
    Provenance {
        world: "random".into(),
        world_hash: "00".into(),
        seed: 0,
        images: 3,
        features: 0,
        adapter: "none".into(),
        iterations: 0,
    }
}

/// 600 descriptors of `dim` values around 12 random centres.
fn descriptors(dim: usize) -> Vec<f32> {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let centres: Vec<Vec<f32>> = (0..12)
        .map(|_| (0..dim).map(|_| rng.random_range(-1.0..1.0f32)).collect())
        .collect();
    (0..600)
        .flat_map(|i| {
            centres[i % 12]
                .iter()
                .map(|c| c + rng.random_range(-0.05..0.05f32))
                .collect::<Vec<_>>()
        })
        .collect()
}

fn build(dim: usize, seed: u64) -> Dictionary {
    let mut p = provenance();
    p.seed = seed;
    Dictionary::from_descriptors(&descriptors(dim), dim, 10, seed, p).unwrap()
}

#[test]
fn the_same_seed_gives_identical_files_and_another_seed_others() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, c) = (
        dir.path().join("a.bovw"),
        dir.path().join("b.bovw"),
        dir.path().join("c.bovw"),
    );
    build(128, 0).save(&a).unwrap();
    build(128, 0).save(&b).unwrap();
    build(128, 1).save(&c).unwrap();
    let bytes = |p: &Path| std::fs::read(p).unwrap();
    assert_eq!(bytes(&a), bytes(&b));
    assert_ne!(bytes(&a), bytes(&c));
    let back = Dictionary::load(&a).unwrap();
    assert_eq!(back, build(128, 0));
    assert_eq!((back.words(), back.descriptor_len()), (10, 128));
    assert_eq!(back.provenance().features, 600);
    // Every member lies within its word's reach, and the std never exceeds it.
    for w in 0..back.words() {
        assert!(back.std_dev()[w] <= back.max_distance()[w]);
    }
    // No temporary file is left beside the target.
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(names.len(), 3);
}

fn refused(path: &Path) -> String {
    let err = Dictionary::load(path).unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains(&path.display().to_string()),
        "the error does not name the file: {text}"
    );
    text
}

#[test]
fn a_truncated_dictionary_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("truncated.bovw");
    let bytes = build(128, 0).to_bytes();
    for keep in [10, 100, bytes.len() / 2, bytes.len() - 1] {
        std::fs::write(&path, &bytes[..keep]).unwrap();
        let text = refused(&path);
        assert!(
            text.contains("truncated") || text.contains("header"),
            "{keep} bytes: {text}"
        );
    }
}

#[test]
fn a_dictionary_with_the_wrong_descriptor_length_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("wrong-length.bovw");
    // A 64-value dictionary whose header claims 128 values per word.
    let bytes = build(64, 0).to_bytes();
    let key = b"\"descriptor_len\":64";
    let at = bytes.windows(key.len()).position(|w| w == key).unwrap() + key.len() - 2;
    let mut patched = bytes.clone();
    patched[at..at + 2].copy_from_slice(b"99");
    std::fs::write(&path, &patched).unwrap();
    let text = refused(&path);
    assert!(text.contains("descriptor length 99"), "{text}");
    patched = bytes;
    patched.splice(at..at + 2, b"128".iter().copied());
    // The header's length field no longer matches either: fix it, so only the length is wrong.
    let header_len = u32::from_le_bytes(patched[12..16].try_into().unwrap()) + 1;
    patched[12..16].copy_from_slice(&header_len.to_le_bytes());
    std::fs::write(&path, &patched).unwrap();
    let text = refused(&path);
    assert!(text.contains("truncated"), "{text}");
    // And a well-formed 64-value dictionary meets SURF's 128 values in the encoder.
    let err = aibo_nav::bovw::StateEncoder::new(build(64, 0), Default::default()).unwrap_err();
    assert!(err.to_string().contains("64 values"), "{err}");
}

#[test]
fn a_corrupt_or_random_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("corrupt.bovw");
    let mut bytes = build(128, 0).to_bytes();
    let n = bytes.len();
    bytes[n / 2] ^= 0x40;
    std::fs::write(&path, &bytes).unwrap();
    assert!(refused(&path).contains("checksum"));
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for len in [0usize, 7, 64, 5000] {
        let random: Vec<u8> = (0..len).map(|_| rng.random()).collect();
        let path = dir.path().join(format!("random-{len}.bin"));
        std::fs::write(&path, &random).unwrap();
        assert!(refused(&path).contains("not an aibo-nav dictionary"));
    }
    // Magic right, the rest random.
    let mut random: Vec<u8> = (0..2000).map(|_| rng.random()).collect();
    random[..8].copy_from_slice(aibo_nav::bovw::MAGIC);
    random[8..12].copy_from_slice(&1u32.to_le_bytes());
    std::fs::write(&path, &random).unwrap();
    let err = Dictionary::load(&path).unwrap_err();
    assert!(
        matches!(
            err,
            DictionaryError::Header { .. } | DictionaryError::Length { .. }
        ),
        "{err}"
    );
    // A missing file names it too.
    refused(&dir.path().join("missing.bovw"));
}
