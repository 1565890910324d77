//! Guards the reward (src/reward.rs): higher nearer the goal and facing it; the goal bonus and
//! the workspace penalty fire at their thresholds; 0 while lost; every reward in [−1, 1]; and the
//! discounted shaping terms along any path that ends in a terminal state telescope to
//! −Φ(start).

use aibo_nav::reward::{RewardParams, potential, reward};
use aibo_nav::tracking::{GoalTrack, RobotTrack, Track, TrackStatus};
use aibo_nav::world::Workspace;
use proptest::prelude::*;

const GOAL: (f64, f64) = (1.2, 0.85);

fn at(x: f64, y: f64, heading_rad: f64) -> Track {
    let robot = RobotTrack {
        x_px: 0.0,
        y_px: 0.0,
        x_m: x,
        y_m: y,
        heading_rad,
    };
    let goal = GoalTrack {
        x_px: 0.0,
        y_px: 0.0,
        x_m: GOAL.0,
        y_m: GOAL.1,
    };
    Track::of(TrackStatus::Found, robot, Some(goal), &Workspace::default())
}

/// Facing the goal from (x, y).
fn facing(x: f64, y: f64) -> Track {
    at(x, y, (GOAL.1 - y).atan2(GOAL.0 - x))
}

#[test]
fn the_potential_is_higher_nearer_the_goal_and_facing_it() {
    let p = RewardParams::default();
    assert!(potential(&p, &facing(0.0, 0.85)) > potential(&p, &facing(-1.0, 0.85)));
    assert!(potential(&p, &facing(0.0, 0.0)) > potential(&p, &facing(-1.2, 0.0)));
    let facing_it = facing(0.0, 0.85);
    let sideways = at(0.0, 0.85, std::f64::consts::FRAC_PI_2);
    let away = at(0.0, 0.85, std::f64::consts::PI);
    assert!(potential(&p, &facing_it) > potential(&p, &sideways));
    assert!(potential(&p, &sideways) > potential(&p, &away));
    // So stepping closer, or turning towards it, is rewarded; the opposite is penalised.
    assert!(reward(&p, &facing(-1.0, 0.85), &facing(-0.7, 0.85), 0.99).value > 0.0);
    assert!(reward(&p, &facing(-0.7, 0.85), &facing(-1.0, 0.85), 0.99).value < 0.0);
    assert!(reward(&p, &away, &facing_it, 0.99).value > 0.0);
    let r = reward(&p, &facing(-1.0, 0.85), &facing(-0.7, 0.85), 0.99);
    assert!(
        (r.value - 0.1).abs() < 0.02,
        "0.3 m straight at the goal: {r:?}"
    );
}

#[test]
fn the_goal_bonus_fires_within_the_radius_and_not_beyond() {
    let p = RewardParams::default();
    let before = facing(0.6, 0.85);
    let inside = facing(GOAL.0 - 0.299, GOAL.1);
    let outside = facing(GOAL.0 - 0.301, GOAL.1);
    let r = reward(&p, &before, &inside, 0.99);
    assert!(r.goal_reached && r.value == 1.0, "{r:?}");
    let r = reward(&p, &before, &outside, 0.99);
    assert!(!r.goal_reached && r.value < 1.0 && r.value > 0.0, "{r:?}");
    assert_eq!(potential(&p, &inside), 0.0, "Φ = 0 at a terminal state");
}

#[test]
fn the_workspace_penalty_fires_at_its_edge() {
    let p = RewardParams::default();
    let ws = Workspace::default();
    let before = facing(-1.5, 0.0);
    let inside = facing(ws.min_x_m + 0.001, 0.0);
    let outside = facing(ws.min_x_m - 0.001, 0.0);
    let r = reward(&p, &before, &inside, 0.99);
    assert!(!r.left_workspace && r.value > -1.0, "{r:?}");
    let r = reward(&p, &before, &outside, 0.99);
    assert!(r.left_workspace && r.value == -1.0, "{r:?}");
    assert!(
        r.shaping < 0.0,
        "the terminal shaping term is −Φ(s) ≤ 0: {r:?}"
    );
}

#[test]
fn an_action_that_changes_nothing_costs_a_little_and_progress_pays() {
    // Φ ∈ [0, 1] (the default offset 1): a vetoed FORWARD or a push against a wall earns
    // γΦ − Φ = −(1 − γ)Φ < 0, so walking into a wall is no local optimum for a learner that
    // bootstraps; 0.3 m of progress still pays about +0.1.
    let p = RewardParams::default();
    for gamma in [0.8, 0.95, 0.99] {
        for s in [facing(-1.2, 0.0), facing(0.6, 0.85), at(1.2, 0.0, 0.0)] {
            let r = reward(&p, &s, &s, gamma);
            assert!(r.value < 0.0 && r.value > -0.21, "γ {gamma}: {r:?}");
        }
    }
    // At the discounts of the robust preset and the thesis's first two, 0.3 m of progress pays
    // (at the thesis's γ = 0.8 the cost of a step, 0.2·Φ′, can equal it: 1/(1 − γ) = 5 steps
    // is a short horizon for this shaping).
    for gamma in [0.95, 0.99] {
        let r = reward(&p, &facing(-0.6, 0.85), &facing(-0.3, 0.85), gamma);
        assert!(r.value > 0.05, "γ {gamma}: {r:?}");
    }
    let legacy = RewardParams {
        potential_offset: 0.0,
        ..RewardParams::default()
    };
    let s = facing(-1.2, 0.0);
    assert!(
        reward(&legacy, &s, &s, 0.8).value > 0.0,
        "with Φ ≤ 0 standing still would pay"
    );
}

#[test]
fn lost_is_worth_nothing_and_held_counts() {
    let p = RewardParams::default();
    let before = facing(0.0, 0.85);
    let r = reward(&p, &before, &Track::lost(before.goal), 0.99);
    assert!(r.lost && r.value == 0.0 && r.shaping == 0.0);
    let mut held = facing(0.3, 0.85);
    held.status = TrackStatus::Held;
    assert!(reward(&p, &before, &held, 0.99).value > 0.0);
}

fn path_strategy() -> impl Strategy<Value = Vec<(f64, f64, f64)>> {
    prop::collection::vec((-1.6f64..1.6, -1.2f64..1.2, -3.1f64..3.1), 1..30)
}

proptest! {
    #[test]
    fn shaping_telescopes_to_minus_the_start_potential(
        path in path_strategy(),
        gamma in 0.5f64..1.0,
        end_at_goal in any::<bool>(),
    ) {
        let p = RewardParams::default();
        // The path's states, then a terminal one: at the goal, or out of the workspace.
        let mut states: Vec<Track> = path
            .iter()
            .map(|&(x, y, h)| at(x, y, h))
            .filter(|t| !aibo_nav::reward::is_terminal(&p, t))
            .collect();
        prop_assume!(!states.is_empty());
        states.push(if end_at_goal { facing(GOAL.0 - 0.1, GOAL.1) } else { facing(-1.9, 0.0) });
        let mut sum = 0.0;
        let mut discount = 1.0;
        for w in states.windows(2) {
            let r = reward(&p, &w[0], &w[1], gamma);
            prop_assert!((-1.0..=1.0).contains(&r.value), "{r:?}");
            sum += discount * r.shaping;
            discount *= gamma;
        }
        let expected = -potential(&p, &states[0]);
        prop_assert!((sum - expected).abs() < 1e-9, "{sum} ≠ {expected}");
    }
}
