//! Guards the walls: a robot walking at full speed into a wall for 10 s never overlaps it (its
//! collider is checked after every physics step), is reported in contact, and slides along a
//! wall it meets at an angle instead of sticking or passing through.

use aibo_nav::robot::WalkCommand;
use aibo_nav::sim::Simulator;

mod common;

/// Steps `sim` for `seconds` with `cmd` re-sent every second; returns the smallest clearance
/// seen after any physics step.
fn push(sim: &mut Simulator, cmd: WalkCommand, seconds: f64) -> f64 {
    let steps = (seconds / sim.world().physics.timestep_s).round() as usize;
    let per_second = (1.0 / sim.world().physics.timestep_s).round() as usize;
    let mut min_clearance = f64::INFINITY;
    for k in 0..steps {
        if k % per_second == 0 {
            sim.apply_walk(cmd);
        }
        sim.step_physics();
        min_clearance = min_clearance.min(sim.wall_clearance_m());
    }
    min_clearance
}

#[test]
fn full_speed_into_a_wall_for_ten_seconds_never_overlaps_it() {
    for seed in [0, 1] {
        let mut sim = Simulator::new(&common::world("tmaze"), seed).unwrap();
        // In the stem, facing its closed end (the wall at x = −1.5), 20 cm away.
        sim.set_pose(-1.15, 0.0, std::f64::consts::PI);
        let clearance = push(&mut sim, WalkCommand::new(1.0, 0.0, 0.0), 10.0);
        assert!(clearance > 0.0, "seed {seed}: overlap of {} m", -clearance);
        let truth = sim.ground_truth();
        assert!(truth.in_contact, "seed {seed}: pushing but not in contact");
        assert!(truth.contact_onsets >= 1);
        // The nose is at the wall's face (x = −1.49), within the contact skin and a millimetre.
        let nose_x = truth.x_m
            + (sim.world().robot.length_m / 2.0 + sim.world().robot.footprint_center_x_m)
                * truth.yaw_rad.cos();
        assert!(
            (nose_x + 1.49).abs() < 0.006,
            "seed {seed}: nose at {nose_x}"
        );
    }
}

#[test]
fn full_speed_into_a_corner_while_turning_never_overlaps() {
    let mut sim = Simulator::new(&common::world("tmaze"), 2).unwrap();
    // In the crossbar, heading for the corner at (1.5, 1.15), turning.
    sim.set_pose(1.2, 0.6, 1.0);
    let clearance = push(&mut sim, WalkCommand::new(1.0, 0.3, 0.4), 10.0);
    assert!(clearance > 0.0, "overlap of {} m", -clearance);
    assert!(sim.ground_truth().contact_onsets >= 1);
}

#[test]
fn a_wall_met_at_an_angle_is_slid_along() {
    let world = common::world("tmaze").without_noise();
    let mut sim = Simulator::new(&world, 0).unwrap();
    // In the stem, heading 30° to the left of +x, towards the upper wall (y = 0.3).
    sim.set_pose(-1.0, 0.0, 30f64.to_radians());
    let clearance = push(&mut sim, WalkCommand::new(1.0, 0.0, 0.0), 10.0);
    assert!(clearance > 0.0, "overlap of {} m", -clearance);
    let truth = sim.ground_truth();
    assert!(truth.in_contact);
    // 1.6 m walked: it got to the wall in well under a metre, then kept moving along +x.
    assert!(truth.x_m > -0.2, "stuck at x = {}", truth.x_m);
    assert!(truth.y_m < 0.3, "passed the wall: y = {}", truth.y_m);
}

#[test]
fn a_free_walk_down_the_stem_touches_nothing() {
    let world = common::world("tmaze").without_noise();
    let (_, outcome, _) = common::drive_script(&world, 0, "walk 1,0,0 for 10s");
    let end = outcome.final_ground_truth.unwrap();
    assert_eq!(end.contact_onsets, 0);
    assert_eq!(outcome.contact_frames, 0);
    assert!(end.x_m > 0.35);
}
