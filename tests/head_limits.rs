//! Guards the head joints (aibo-ers7.md §1.5, §2.5): targets beyond the joint limits are clamped,
//! the encoders never leave the limits, and the joints move at the head pointer's speeds.

use aibo_nav::robot::HeadCommand;
use aibo_nav::sim::{HeadJoints, Simulator};
use aibo_nav::world::World;

mod common;

fn within(j: HeadJoints, w: &World) -> bool {
    let h = &w.head;
    let inside = |v: f64, (lo, hi): (f64, f64)| v >= lo && v <= hi;
    inside(j.tilt_rad, h.tilt_range_rad)
        && inside(j.pan_rad, h.pan_range_rad)
        && inside(j.nod_rad, h.nod_range_rad)
}

/// Runs `frames` frames checking the encoders after every physics step.
fn run_checked(sim: &mut Simulator, frames: u32) {
    let steps = frames * sim.world().physics.steps_per_frame;
    for _ in 0..steps {
        sim.step_physics();
        let j = sim.head_joints();
        assert!(within(j, sim.world()), "encoders outside the limits: {j:?}");
        let o = sim.observation().head;
        assert_eq!(
            (o.tilt_rad, o.pan_rad, o.nod_rad),
            (j.tilt_rad as f32, j.pan_rad as f32, j.nod_rad as f32)
        );
    }
}

#[test]
fn wire_values_beyond_the_range_are_clamped_to_the_joint_limits() {
    let world = common::world("empty");
    let mut sim = Simulator::new(&world, 0).unwrap();
    // Wire values beyond ±1: the server clamps them, then maps them.
    sim.apply_head(HeadCommand {
        tilt: -7.0,
        pan: 5.0,
        nod: 3.0,
    });
    run_checked(&mut sim, 30);
    let j = sim.head_joints();
    let h = &world.head;
    assert!((j.tilt_rad - h.tilt_range_rad.0).abs() < 1e-6, "{j:?}");
    assert!((j.pan_rad - h.pan_range_rad.1).abs() < 1e-6, "{j:?}");
    assert!((j.nod_rad - h.nod_range_rad.1).abs() < 1e-6, "{j:?}");
    // The other ends, and NaN holding the neutral pose.
    sim.apply_head(HeadCommand {
        tilt: 1.0,
        pan: -9.0,
        nod: f32::NAN,
    });
    run_checked(&mut sim, 30);
    let j = sim.head_joints();
    assert_eq!(j.tilt_rad, 0.0);
    assert!((j.pan_rad - h.pan_range_rad.0).abs() < 1e-6);
    assert_eq!(j.nod_rad, 0.0);
}

#[test]
fn a_world_with_narrower_limits_clamps_to_them() {
    let text = common::world_text("empty").replace(
        "head: ()",
        "head: (pan_range_deg: (-30.0, 20.0), tilt_range_deg: (-40.0, 0.0), nod_range_deg: (-5.0, 10.0))",
    );
    let world = common::parse(&text).unwrap();
    let mut sim = Simulator::new(&world, 0).unwrap();
    sim.apply_head(HeadCommand::from_angles_rad(
        (-70f32).to_radians(),
        80f32.to_radians(),
        40f32.to_radians(),
    ));
    run_checked(&mut sim, 30);
    let j = sim.head_joints();
    assert!((j.pan_rad.to_degrees() - 20.0).abs() < 1e-6, "{j:?}");
    assert!((j.tilt_rad.to_degrees() + 40.0).abs() < 1e-6, "{j:?}");
    assert!((j.nod_rad.to_degrees() - 10.0).abs() < 1e-6, "{j:?}");
    sim.apply_head(HeadCommand::from_angles_rad(0.0, -1.5, -0.25));
    run_checked(&mut sim, 30);
    let j = sim.head_joints();
    assert!((j.pan_rad.to_degrees() + 30.0).abs() < 1e-6, "{j:?}");
    assert!((j.nod_rad.to_degrees() + 5.0).abs() < 1e-6, "{j:?}");
}

#[test]
fn joints_move_at_the_head_pointer_speed_limits() {
    let world = common::world("empty");
    let mut sim = Simulator::new(&world, 0).unwrap();
    sim.apply_head(HeadCommand::from_angles_rad(
        (-60f32).to_radians(),
        (-80f32).to_radians(),
        0.0,
    ));
    // After 3 frames (0.1 s): tilt moved 0.1 × 3.185 rad/s, pan 0.1 × 5.78 rad/s.
    run_checked(&mut sim, 3);
    let j = sim.head_joints();
    assert!(
        (j.tilt_rad + 0.1 * world.head.tilt_speed_rad_per_s).abs() < 1e-6,
        "{j:?}"
    );
    assert!(
        (j.pan_rad + 0.1 * world.head.pan_speed_rad_per_s).abs() < 1e-6,
        "{j:?}"
    );
    // Pan reaches −80° after 80° / 331°/s ≈ 0.24 s, tilt −60° after ≈ 0.33 s.
    run_checked(&mut sim, 9);
    let j = sim.head_joints();
    assert!((j.pan_rad.to_degrees() + 80.0).abs() < 1e-4);
    assert!((j.tilt_rad.to_degrees() + 60.0).abs() < 1e-4);
}
