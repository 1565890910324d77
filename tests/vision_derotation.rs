//! Guards the derotation of the RANSAC baseline: the head chain's rotation in `vision` is the one
//! of `sim::kinematics`, and a head pan measured between two frames of a forward motion is taken
//! out of the flow, so that the focus of expansion lands on the true heading (and does not
//! without derotation).

#[path = "vision_common/mod.rs"]
mod common;

use aibo_nav::robot::HeadAngles;
use aibo_nav::sim::{HeadJoints, body_from_camera};
use aibo_nav::vision::{
    CameraIntrinsics, Estimate, EstimatorKind, Motion, VisionModule, VisionParams,
    body_from_camera_rotation,
};
use nalgebra::Vector3;

#[test]
fn the_vision_head_chain_turns_like_the_simulators() {
    for (tilt, pan, nod) in [
        (0.0, 0.0, 0.0),
        (-0.4, 0.3, 0.2),
        (-1.1, -1.2, -0.2),
        (-0.1, 1.5, 0.7),
    ] {
        let sim = body_from_camera(HeadJoints {
            tilt_rad: tilt,
            pan_rad: pan,
            nod_rad: nod,
        })
        .rotation
        .to_rotation_matrix();
        let ours = body_from_camera_rotation(HeadAngles {
            tilt_rad: tilt as f32,
            pan_rad: pan as f32,
            nod_rad: nod as f32,
        });
        let diff = (sim.matrix().cast::<f32>() - ours.matrix()).abs().max();
        assert!(diff < 1e-5, "joints ({tilt}, {pan}, {nod}): {diff}");
    }
}

/// Frame B of a forward step towards `heading` (pixels of A) while the head pans left by
/// `pan_rad`: a zoom about the heading, seen through the turned camera.
fn forward_and_pan(drawing: &common::Image, heading: (f32, f32), pan_rad: f32) -> common::Image {
    let k = CameraIntrinsics::default();
    // B's pixel → its ray → the ray in A's attitude (the head turned left by `pan_rad`) →
    // A's pixel → the zoom about the heading undone → the drawing.
    let a_from_b = body_from_camera_rotation(HeadAngles::default()).inverse()
        * body_from_camera_rotation(HeadAngles {
            pan_rad,
            ..Default::default()
        });
    let zoom = 1.04f32;
    common::render_with(
        drawing,
        4,
        |u, v| {
            let r = a_from_b * Vector3::new((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
            let (ua, va) = (k.cx + k.fx * r.x / r.z, k.cy + k.fy * r.y / r.z);
            // Undo the zoom about the heading, then the view offset into the drawing.
            let (x, y) = (
                heading.0 + (ua - heading.0) / zoom,
                heading.1 + (va - heading.1) / zoom,
            );
            (x + 20.0, y + 20.0)
        },
        208,
        160,
    )
}

#[test]
fn a_measured_pan_is_taken_out_of_the_flow() {
    let drawing = common::texture_scaled(248, 200, 41, 4);
    let a = common::render_with(&drawing, 4, |u, v| (u + 20.0, v + 20.0), 208, 160);
    let heading = (130.0f32, 70.0f32);
    let pan = 1.5f32.to_radians();
    let b = forward_and_pan(&drawing, heading, pan);
    let mut obs_b = common::observation(1, &b);
    obs_b.head.pan_rad = pan;
    for derotate in [true, false] {
        let params = VisionParams {
            estimator: EstimatorKind::Ransac,
            derotate,
            ..Default::default()
        };
        let mut module = VisionModule::new(params).unwrap();
        module
            .step(&common::observation(0, &a), Motion::Forward)
            .unwrap();
        let step = module.step(&obs_b, Motion::Forward).unwrap();
        let err = match step.estimate {
            Estimate::Heading { point, .. } => (point[0] - heading.0).hypot(point[1] - heading.1),
            _ => f32::INFINITY,
        };
        println!(
            "derotate {derotate}: {:?}, error {err:.2} px",
            step.estimate
        );
        if derotate {
            assert!(err <= 3.0, "derotated: {err} px");
        } else {
            assert!(
                err > 10.0,
                "without derotation the pan should throw the focus off: {err} px"
            );
        }
    }
}
