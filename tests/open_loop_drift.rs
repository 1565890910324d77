//! Guards what makes open-loop walking useless (thesis §1, §3.2) with the default walk errors in
//! `worlds/empty.ron`, over seeds 0–19: a 2 m "straight" ends more than 10 cm off its line in at
//! least 14 episodes, and a "90°" turn misses by more than 5° in at least 8 (a 10 % turn-gain
//! error alone misses by that much in about 60 % of turns). Closed-loop vision must fix this.
//!
//! "The line" and "90°" are the ones the robot was set up for: the world's start pose, before
//! the start perturbation (±2 cm, ±3°), which is part of what open loop cannot correct. The
//! tests also print the errors measured from each episode's own perturbed start.

mod common;

const SEEDS: u64 = 20;

#[test]
fn straight_walks_drift_more_than_ten_centimetres_in_most_episodes() {
    let world = common::world("empty");
    let nominal = (world.start.x_m, world.start.y_m, world.start.yaw_rad);
    let (mut offsets, mut own) = (Vec::new(), Vec::new());
    for seed in 0..SEEDS {
        let (_, outcome, sim) =
            common::drive_script(&world, seed, "walk 1,0,0 for 12.5s; walk 0,0,0 for 1s");
        let end = outcome.final_ground_truth.unwrap();
        offsets.push(common::lateral_offset_m(nominal, end.x_m, end.y_m));
        own.push(common::lateral_offset_m(sim.start_pose(), end.x_m, end.y_m));
    }
    let drifted = offsets.iter().filter(|o| o.abs() > 0.10).count();
    let own_drifted = own.iter().filter(|o| o.abs() > 0.10).count();
    eprintln!(
        "lateral offsets after 2 m (m): {offsets:.3?}: {drifted} of {SEEDS} beyond 10 cm \
         ({own_drifted} from their own perturbed start)"
    );
    assert!(
        drifted >= 14,
        "only {drifted} of {SEEDS} drifted beyond 10 cm"
    );
    // Not a constant bias: drifts go both ways.
    assert!(offsets.iter().any(|&o| o > 0.0) && offsets.iter().any(|&o| o < 0.0));
}

#[test]
fn ninety_degree_turns_miss_by_more_than_five_degrees_often() {
    let world = common::world("empty");
    let value = std::f64::consts::FRAC_PI_2 / (world.walk.max_turn_rad_per_s * 0.8);
    let script = format!("walk 0,0,{value:.6} for 800ms; walk 0,0,0 for 1s");
    let (mut errors, mut own) = (Vec::new(), Vec::new());
    for seed in 0..SEEDS {
        let (_, outcome, sim) = common::drive_script(&world, seed, &script);
        let end = outcome.final_ground_truth.unwrap();
        let turned = common::angle_diff(end.yaw_rad, world.start.yaw_rad).to_degrees();
        errors.push(turned - 90.0);
        let own_turn = common::angle_diff(end.yaw_rad, sim.start_pose().2).to_degrees();
        own.push(own_turn - 90.0);
    }
    let missed = errors.iter().filter(|e| e.abs() > 5.0).count();
    let own_missed = own.iter().filter(|e| e.abs() > 5.0).count();
    eprintln!(
        "turn errors (°): {errors:.2?}: {missed} of {SEEDS} beyond 5° \
         ({own_missed} from their own perturbed start)"
    );
    assert!(
        missed >= 8,
        "only {missed} of {SEEDS} turns missed by more than 5°"
    );
    assert!(errors.iter().any(|&e| e > 0.0) && errors.iter().any(|&e| e < 0.0));
}
