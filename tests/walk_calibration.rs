//! Guards the walk's calibration with every random error off (`--no-noise`, `worlds/empty.ron`):
//! a 2 m "straight" ends less than 1 cm off its line and a 90° turn held for the right time ends
//! within 0.5°, so that any drift seen with noise on comes from the modelled errors.

mod common;

/// Frames of a command held for `seconds` (the script rounds to whole frames).
fn frames(seconds: f64) -> u32 {
    (seconds * 30.0).round() as u32
}

#[test]
fn straight_walk_of_two_metres_stays_within_a_centimetre_of_its_line() {
    let world = common::world("empty").without_noise();
    let walk = &world.walk;
    // With symmetric acceleration ramps the distance is speed × hold time; 12.5 s at 160 mm/s.
    let hold_s = 2.0 / walk.max_forward_m_per_s;
    assert_eq!(frames(hold_s) as f64 / 30.0, hold_s);
    let script = format!("walk 1,0,0 for {hold_s}s; walk 0,0,0 for 1s");
    let (_, outcome, sim) = common::drive_script(&world, 0, &script);
    let start = sim.start_pose();
    assert_eq!(
        start,
        (world.start.x_m, world.start.y_m, world.start.yaw_rad)
    );
    let end = outcome.final_ground_truth.unwrap();
    let off = common::lateral_offset_m(start, end.x_m, end.y_m);
    let along = end.x_m - start.0;
    assert!(off.abs() < 0.01, "{off} m off the line");
    assert!((along - 2.0).abs() < 0.01, "walked {along} m");
    assert!(!end.in_contact && end.contact_onsets == 0);
}

#[test]
fn ninety_degree_turn_held_for_the_right_time_ends_within_half_a_degree() {
    let world = common::world("empty").without_noise();
    let walk = &world.walk;
    // Hold for a whole number of frames (0.8 s) at the turn value that makes that 90°.
    let hold_s = 0.8;
    let value = std::f64::consts::FRAC_PI_2 / (walk.max_turn_rad_per_s * hold_s);
    assert!(value < 1.0);
    let script = format!("walk 0,0,{value:.6} for {hold_s}s; walk 0,0,0 for 1s");
    let (_, outcome, sim) = common::drive_script(&world, 0, &script);
    let end = outcome.final_ground_truth.unwrap();
    let turned = common::angle_diff(end.yaw_rad, sim.start_pose().2).to_degrees();
    assert!((turned - 90.0).abs() < 0.5, "turned {turned}°");
    // Turning in place: the body centre stays put.
    let moved = (end.x_m - world.start.x_m).hypot(end.y_m - world.start.y_m);
    assert!(moved < 0.005, "moved {moved} m");
}

#[test]
fn right_turn_at_full_rate_and_strafe_are_calibrated_too() {
    let world = common::world("empty").without_noise();
    let walk = &world.walk;
    // Full-rate right turn for 1 s: −2.03 rad.
    let (_, outcome, _) = common::drive_script(&world, 0, "walk 0,0,-1 for 1s; walk 0,0,0 for 1s");
    let end = outcome.final_ground_truth.unwrap();
    let expected = aibo_nav::sim::wrap_angle(-walk.max_turn_rad_per_s);
    assert!((end.yaw_rad - expected).abs().to_degrees() < 0.5);
    // Full strafe left for 2 s (then stop): 206 mm to the left, no turn.
    let (_, outcome, _) = common::drive_script(&world, 0, "walk 0,1,0 for 2s; walk 0,0,0 for 1s");
    let end = outcome.final_ground_truth.unwrap();
    assert!(
        (end.y_m - 2.0 * walk.max_strafe_m_per_s).abs() < 0.002,
        "{}",
        end.y_m
    );
    assert!(end.yaw_rad.abs().to_degrees() < 0.1);
}
