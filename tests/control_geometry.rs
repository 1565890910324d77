//! Guards the head chain the turn control repeats from `sim::kinematics` (control may not
//! import the simulator): the same constants, and the same camera position and axes for any
//! head pose; and the turning pose levelling the camera on the world's body pitch.

use aibo_nav::control::{
    CAMERA_IN_NOD_M, IR_BEHIND_CAMERA_M, NECK_LENGTH_M, TILT_JOINT_IN_BODY_M, TurnGeometry,
    ViewingPose,
};
use aibo_nav::experiments::action_params_for_world;
use aibo_nav::robot::HeadAngles;
use aibo_nav::sim::{self, HeadJoints, body_from_camera};
use nalgebra::{Rotation3, Vector3};

mod common;

#[test]
fn the_constants_are_the_simulators() {
    assert_eq!(TILT_JOINT_IN_BODY_M, sim::TILT_JOINT_IN_BODY_M);
    assert_eq!(NECK_LENGTH_M, sim::NECK_LENGTH_M);
    assert_eq!(CAMERA_IN_NOD_M, sim::CAMERA_IN_NOD_M);
    assert!((IR_BEHIND_CAMERA_M - (CAMERA_IN_NOD_M[0] - sim::NEAR_IR_IN_NOD_M[0])).abs() < 1e-4);
}

#[test]
fn the_camera_is_where_the_simulator_puts_it() {
    let geometry = TurnGeometry::default();
    let pitch = Rotation3::from_axis_angle(&Vector3::y_axis(), geometry.body_pitch_rad);
    for &(tilt, pan, nod) in &[
        (0.0f32, 0.0f32, 0.0f32),
        (0.0, 80.0, 12.0),
        (-20.0, -45.0, 30.0),
        (-5.0, 30.0, -10.0),
    ] {
        let head = HeadAngles {
            tilt_rad: tilt.to_radians(),
            pan_rad: pan.to_radians(),
            nod_rad: nod.to_radians(),
        };
        let c = geometry.camera(head);
        let sim_camera = body_from_camera(HeadJoints {
            tilt_rad: head.tilt_rad as f64,
            pan_rad: head.pan_rad as f64,
            nod_rad: head.nod_rad as f64,
        });
        let position = pitch * sim_camera.translation.vector;
        assert!(
            (c.position_m - position).norm() < 1e-6,
            "{:?}",
            (tilt, pan, nod)
        );
        // Optical frame: +z forward, +x image right, +y image down.
        let axis = |v: Vector3<f64>| pitch * (sim_camera.rotation * v);
        assert!((c.forward - axis(Vector3::z())).norm() < 1e-6);
        assert!((c.right - axis(Vector3::x())).norm() < 1e-6);
        assert!((c.up + axis(Vector3::y())).norm() < 1e-6);
    }
}

#[test]
fn a_world_with_another_body_pitch_gets_a_level_camera_for_turning() {
    let default = action_params_for_world(&common::world("tmaze"));
    assert_eq!(default.turn_pose, ViewingPose::turning());
    let text = common::world_text("tmaze").replace("robot: (),", "robot: (body_pitch_deg: 8.0),");
    let world = common::parse(&text).expect("world with an 8° body pitch");
    let params = action_params_for_world(&world);
    assert!((params.turn.geometry.body_pitch_rad - 8f64.to_radians()).abs() < 1e-12);
    let pose = params.turn_pose;
    assert!(
        (f64::from(pose.nod_rad) - 8f64.to_radians()).abs() < 1e-6,
        "{pose:?}"
    );
    let camera = params.turn.geometry.camera(HeadAngles {
        tilt_rad: pose.tilt_rad,
        pan_rad: 0.0,
        nod_rad: pose.nod_rad,
    });
    assert!(
        camera.forward.z.abs() < 1e-6,
        "optical axis {:?}",
        camera.forward
    );
}
