//! Guards SURF's localisation: Gaussian blobs of known size are found at their centre (±0.2 px,
//! which a half-pixel-centre error would break) and at the scale their size predicts (±15 %).
//!
//! The box filters are not Gaussians: the continuous response of the SURF filter of size L to a
//! Gaussian blob of standard deviation t peaks near L ≈ 5.2·t, not at the L = 7.5·t that
//! σ = 1.2·L/9 = t would need. The expected scale of each blob is therefore computed here from
//! the continuous integrals of the filter lobes over the blob (erf), independently of the
//! discrete implementation, and converted with σ = 1.2·L/9.

#[path = "vision_common/mod.rs"]
mod common;

use aibo_nav::vision::{Surf, SurfParams};

/// ∫ exp(−x²/2t²) dx over [a, b].
fn gauss_integral(a: f64, b: f64, t: f64) -> f64 {
    let k = t * std::f64::consts::SQRT_2;
    t * (std::f64::consts::PI / 2.0).sqrt() * (libm::erf(b / k) - libm::erf(a / k))
}

/// The filter size whose continuous, area-normalised Dxx·Dyy response to a centred Gaussian
/// blob of standard deviation `t` is largest (Dxy vanishes at the centre of a round blob).
fn peak_filter_size(t: f64) -> f64 {
    let response = |size: f64| {
        let (lobe, half) = (size / 3.0, size / 2.0);
        let rows = lobe - 0.5;
        let box_sum = |x0: f64, x1: f64, y0: f64, y1: f64| {
            gauss_integral(x0, x1, t) * gauss_integral(y0, y1, t)
        };
        let dxx =
            box_sum(-half, half, -rows, rows) - 3.0 * box_sum(-lobe / 2.0, lobe / 2.0, -rows, rows);
        (dxx / (size * size)).powi(2)
    };
    let mut best = (0.0, 0.0);
    let mut size = 6.0;
    while size < 400.0 {
        let r = response(size);
        if r > best.0 {
            best = (r, size);
        }
        size += 0.05;
    }
    best.1
}

#[test]
fn gaussian_blobs_are_found_at_their_centre_and_predicted_scale() {
    let (w, h) = (360usize, 240usize);
    let mut pixels = vec![110.0f32; w * h];
    // (centre, standard deviation, amplitude): bright and dark, at sub-pixel positions, over
    // the first three octaves.
    let blobs = [
        (40.3, 40.7, 2.6, 90.0),
        (110.55, 45.2, 3.4, -80.0),
        (190.1, 50.9, 4.4, 90.0),
        (280.75, 60.35, 6.0, -90.0),
        (70.6, 160.15, 8.0, 100.0),
        (200.2, 165.8, 11.0, -100.0),
    ];
    for &(x, y, s, a) in &blobs {
        common::add_blob(&mut pixels, w, h, x, y, s, a);
    }
    let img: Vec<u8> = pixels
        .iter()
        .map(|p| p.round().clamp(0.0, 255.0) as u8)
        .collect();
    let mut surf = Surf::new(SurfParams::default()).unwrap();
    let f = surf.extract_pixels(w, h, &img);
    for &(x, y, t, a) in &blobs {
        let expected_scale = (1.2 * peak_filter_size(t as f64) / 9.0) as f32;
        let best = f
            .keypoints
            .iter()
            .min_by(|p, q| {
                let dp = (p.x - x).hypot(p.y - y);
                let dq = (q.x - x).hypot(q.y - y);
                dp.total_cmp(&dq)
            })
            .expect("keypoints");
        let err = (best.x - x).hypot(best.y - y);
        println!(
            "blob t={t} at ({x}, {y}): keypoint ({:.3}, {:.3}) σ={:.3} (expected {expected_scale:.3}, \
             {:.3}·t) error {err:.3} px",
            best.x,
            best.y,
            best.scale,
            best.scale / t
        );
        assert!(err <= 0.2, "blob t={t}: position error {err} px");
        assert!(
            (best.scale / expected_scale - 1.0).abs() <= 0.15,
            "blob t={t}: scale {} against {expected_scale}",
            best.scale
        );
        // A bright blob has a negative trace (Dxx + Dyy < 0).
        let expected_sign = if a > 0.0 { -1 } else { 1 };
        assert_eq!(
            best.laplacian_sign, expected_sign,
            "blob t={t}: laplacian sign"
        );
    }
}
