//! Guards both heading estimators on a pure expansion: a textured frame zoomed by 5 % about
//! three points at least 30 px from the centre puts the vanishing point (the thesis's Table 3.1)
//! and the focus of expansion (the RANSAC baseline) within 3 px of each point.

#[path = "vision_common/mod.rs"]
mod common;

use aibo_nav::vision::{Estimate, EstimatorKind, Motion, VisionModule, VisionParams};
use common::Affine;

const FACTOR: usize = 4;
const W: usize = 208;
const H: usize = 160;

fn heading(estimator: EstimatorKind, a: &common::Image, b: &common::Image) -> ([f32; 2], usize) {
    let params = VisionParams {
        estimator,
        ..Default::default()
    };
    let mut module = VisionModule::new(params).unwrap();
    module
        .step(&common::observation(0, a), Motion::Forward)
        .unwrap();
    let step = module
        .step(&common::observation(1, b), Motion::Forward)
        .unwrap();
    let pair = step.pair.expect("a pair");
    match step.estimate {
        Estimate::Heading { point, .. } => (point, pair.inliers.len()),
        other => panic!("{estimator:?}: no heading: {other:?}"),
    }
}

#[test]
fn a_five_percent_zoom_puts_the_vanishing_point_on_its_centre() {
    // A view into a larger drawing, so that the zoom brings in real texture at the edges.
    let drawing = common::texture_scaled(W + 40, H + 40, 21, FACTOR);
    let view = Affine::shift(-20.0, -20.0);
    let a = common::render(&drawing, FACTOR, view, W, H, 1.0, 0.0);
    for centre in [(60.5f32, 52.0f32), (150.0, 112.5), (141.25, 44.0)] {
        let d = (centre.0 - 104.0).hypot(centre.1 - 80.0);
        assert!(
            d >= 30.0,
            "the centre must lie 30 px or more from the image centre"
        );
        let zoom = Affine::zoom_about(1.05, centre.0, centre.1);
        let map = Affine {
            a: zoom.a,
            t: [
                zoom.a[0][0] * view.t[0] + zoom.t[0],
                zoom.a[1][1] * view.t[1] + zoom.t[1],
            ],
        };
        let b = common::render(&drawing, FACTOR, map, W, H, 1.0, 0.0);
        for estimator in [EstimatorKind::Thesis, EstimatorKind::Ransac] {
            let (p, inliers) = heading(estimator, &a, &b);
            let err = (p[0] - centre.0).hypot(p[1] - centre.1);
            println!(
                "zoom about ({:.2}, {:.2}), {estimator:?}: ({:.2}, {:.2}), error {err:.2} px, {inliers} inliers",
                centre.0, centre.1, p[0], p[1]
            );
            assert!(err <= 3.0, "{estimator:?} about {centre:?}: {p:?}");
        }
    }
}
