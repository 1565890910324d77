//! Guards the steering estimator (thesis Table 3.3) on pure shifts: a frame shifted by
//! k ∈ {−12, −3, 5, 15} px horizontally and vertically gives dx, dy within 0.5 px, with the signs
//! of CONVENTIONS.md (dx = mean(u_B − u_A), angle = atan2(−dy, dx)). Each frame carries its own
//! pixel noise, so that the keypoints of A and B are not copies of each other.

#[path = "vision_common/mod.rs"]
mod common;

use aibo_nav::vision::{Estimate, Motion, VisionModule, VisionParams};
use common::Affine;

const FACTOR: usize = 4;
const W: usize = 208;
const H: usize = 160;
const MARGIN: f32 = 20.0;

#[test]
fn shifted_frames_give_their_shift_with_the_conventions_signs() {
    let drawing = common::texture_scaled(W + 40, H + 40, 31, FACTOR);
    let view = |dx: f32, dy: f32| Affine::shift(dx - MARGIN, dy - MARGIN);
    let a = common::with_noise(
        &common::render(&drawing, FACTOR, view(0.0, 0.0), W, H, 1.0, 0.0),
        1.5,
        1,
    );
    for k in [-12.0f32, -3.0, 5.0, 15.0] {
        for (sx, sy) in [(k, 0.0), (0.0, k)] {
            let b = common::with_noise(
                &common::render(&drawing, FACTOR, view(sx, sy), W, H, 1.0, 0.0),
                1.5,
                2,
            );
            let mut module = VisionModule::new(VisionParams::default()).unwrap();
            module
                .step(&common::observation(0, &a), Motion::Turn)
                .unwrap();
            let step = module
                .step(&common::observation(1, &b), Motion::Turn)
                .unwrap();
            let Estimate::Steering(s) = step.estimate else {
                panic!("shift ({sx}, {sy}): no steering: {:?}", step.estimate);
            };
            println!(
                "shift ({sx:+}, {sy:+}): dx {:+.3} dy {:+.3} angle {:+.1}° |M| {:.3} ({} inliers, \
                 confidence {:.2}), Δex {:+.4} rad",
                s.dx_px,
                s.dy_px,
                s.angle_rad.to_degrees(),
                s.magnitude_px,
                s.inliers.len(),
                s.confidence,
                s.delta_ex_rad
            );
            assert!(
                (s.dx_px - sx).abs() <= 0.5,
                "shift ({sx}, {sy}): dx {}",
                s.dx_px
            );
            assert!(
                (s.dy_px - sy).abs() <= 0.5,
                "shift ({sx}, {sy}): dy {}",
                s.dy_px
            );
            let want_angle = (-sy).atan2(sx);
            assert!(
                (s.angle_rad - want_angle).abs() < 0.05,
                "angle {}",
                s.angle_rad
            );
            assert!((s.magnitude_px - k.abs()).abs() <= 0.5);
            // The scene moved right (dx > 0): its horizontal angle grew (Δex > 0); down: Δey > 0.
            // Δex ≈ atan(dx/fx) near the centre.
            if sx != 0.0 {
                assert_eq!(s.delta_ex_rad > 0.0, sx > 0.0);
                assert!((s.delta_ex_rad - (sx / 191.9).atan()).abs() < 0.1 * (sx / 191.9).abs());
            }
            if sy != 0.0 {
                assert_eq!(s.delta_ey_rad > 0.0, sy > 0.0);
            }
        }
    }
}
