//! Guards the histogram's distance rule (a feature counts for its nearest word only closer than
//! that word's most separated member) and the state vector (unit norm, words + 3 values, the IR
//! sensors in their slots, defined and never NaN without an image or without features).

use aibo_nav::bovw::{
    Dictionary, Provenance, StateEncoder, assign_words, cosine_similarity, normalise_by_largest,
    word_counts,
};
use aibo_nav::robot::{GrayFrame, HeadAngles, IrReadings, Observation};
use aibo_nav::vision::{Features, Keypoint, SurfParams};

const DIM: usize = 128;

fn provenance() -> Provenance {
    Provenance {
        world: "hand-made".into(),
        world_hash: String::new(),
        seed: 0,
        images: 0,
        features: 0,
        adapter: String::new(),
        iterations: 0,
    }
}

/// Word w's centroid: 1 in dimension w, 0 elsewhere.
fn unit(w: usize) -> Vec<f32> {
    let mut v = vec![0.0; DIM];
    v[w] = 1.0;
    v
}

/// Three words along the first three axes; word 0 reaches 0.5, word 1 0.3, word 2 0.8.
fn dictionary() -> Dictionary {
    let centroids = (0..3).flat_map(unit).collect();
    Dictionary::new(
        DIM,
        centroids,
        vec![0.2, 0.1, 0.4],
        vec![0.5, 0.3, 0.8],
        vec![10, 10, 10],
        provenance(),
    )
    .unwrap()
}

/// A descriptor `d` away from word w's centroid, along dimension 10 (far from every other
/// word).
fn at_distance(w: usize, d: f32) -> Vec<f32> {
    let mut v = unit(w);
    v[10] = d;
    v
}

fn features(descriptors: &[Vec<f32>]) -> Features {
    let k = Keypoint {
        x: 1.0,
        y: 1.0,
        scale: 1.2,
        orientation_rad: 0.0,
        response: 1.0,
        laplacian_sign: 1,
        octave: 0,
    };
    Features {
        width: 208,
        height: 160,
        keypoints: vec![k; descriptors.len()],
        descriptors: descriptors.concat(),
        descriptor_len: DIM,
    }
}

fn observation(image: Option<GrayFrame>, ir: IrReadings) -> Observation {
    Observation {
        frame: 0,
        timestamp_ms: 0,
        head: HeadAngles::default(),
        ir,
        accel_m_per_s2: [0.0, 0.0, -9.81],
        image,
    }
}

#[test]
fn a_feature_counts_only_closer_than_its_word_s_most_separated_member() {
    let d = dictionary();
    let descriptors = [
        at_distance(0, 0.45), // word 0, within 0.5: counts
        at_distance(0, 0.55), // word 0, beyond 0.5: does not
        at_distance(1, 0.25), // word 1, within 0.3: counts
        at_distance(1, 0.35), // word 1, beyond 0.3 (though within word 0's reach): does not
        at_distance(2, 0.75), // word 2, within 0.8: counts
        at_distance(2, 0.10), // word 2: counts
    ];
    let words = assign_words(&d, &descriptors.concat());
    assert_eq!(words, vec![Some(0), None, Some(1), None, Some(2), Some(2)]);
    assert_eq!(word_counts(&d, &descriptors.concat()), vec![1, 1, 2]);
    // Divided by the largest count: no idf.
    assert_eq!(normalise_by_largest(&[1, 1, 2]), vec![0.5, 0.5, 1.0]);
    let mut encoder = StateEncoder::new(d, SurfParams::default()).unwrap();
    assert_eq!(
        encoder.histogram(&features(&descriptors)),
        vec![0.5, 0.5, 1.0]
    );
}

#[test]
fn the_state_has_unit_norm_and_the_sensors_in_their_slots() {
    let mut encoder = StateEncoder::new(dictionary(), SurfParams::default()).unwrap();
    assert_eq!(encoder.state_len(), 6);
    // near 275 mm → 0.5 of 50–500, far 1500 → 1 of 200–1500, chest 500 → 0.5 of 100–900.
    let ir = IrReadings {
        near_mm: 275.0,
        far_mm: 1500.0,
        chest_mm: 500.0,
    };
    let f = features(&[
        at_distance(0, 0.1),
        at_distance(0, 0.2),
        at_distance(2, 0.1),
    ]);
    let x = encoder.encode_features(&f, &ir);
    assert_eq!(x.len(), 6);
    let raw = [1.0f32, 0.0, 0.5, 0.5, 1.0, 0.5];
    let norm = raw.iter().map(|v| v * v).sum::<f32>().sqrt();
    for (got, want) in x.iter().zip(raw.iter().map(|v| v / norm)) {
        assert!((got - want).abs() < 1e-6, "{x:?}");
    }
    let n: f32 = x.iter().map(|v| v * v).sum();
    assert!((n - 1.0).abs() < 1e-6);
    // Readings beyond a range clamp to its ends.
    let far = IrReadings {
        near_mm: 9000.0,
        far_mm: 10.0,
        chest_mm: f32::NAN,
    };
    let x = encoder.encode_features(&features(&[]), &far);
    assert_eq!(&x[3..], &[1.0 / 2f32.sqrt(), 0.0, 1.0 / 2f32.sqrt()]);
}

#[test]
fn an_empty_image_or_no_image_gives_a_defined_state_never_nan() {
    let mut encoder = StateEncoder::new(dictionary(), SurfParams::default()).unwrap();
    let ir = IrReadings {
        near_mm: 500.0,
        far_mm: 200.0,
        chest_mm: 100.0,
    };
    // A flat image has no features; no image has none either: the histogram is all zeros and
    // the IR alone is normalised.
    let flat = GrayFrame::new(208, 160, vec![90; 208 * 160]).unwrap();
    for image in [Some(flat), None] {
        let x = encoder.encode(&observation(image, ir));
        assert_eq!(x, vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
    }
    // Every sensor at its minimum as well: the zero vector, not NaN.
    let minima = IrReadings {
        near_mm: 50.0,
        far_mm: 200.0,
        chest_mm: 100.0,
    };
    let x = encoder.encode(&observation(None, minima));
    assert_eq!(x, vec![0.0; 6]);
    assert_eq!(cosine_similarity(&x, &x), 0.0);
}

#[test]
fn a_dictionary_of_another_descriptor_length_is_refused_by_the_encoder() {
    let surf64 = SurfParams {
        extended: false,
        ..SurfParams::default()
    };
    let err = StateEncoder::new(dictionary(), surf64).unwrap_err();
    assert!(err.to_string().contains("128 values"), "{err}");
}
