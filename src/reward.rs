//! The reward of an action (thesis §2.5), from the zenith tracker's output only: never from the
//! simulator's ground truth, and never part of the learner's state.
//!
//! The thesis gives no formula. This one:
//!
//! ```text
//!   goal reached (tracked body origin within goal_radius_m of the goal's centre)   r = +1
//!   left the workspace (tracked body origin outside it)                             r = −1
//!   the tracker lost the robot after the action, or had lost it before              r =  0
//!   otherwise                                                                       r = F = γ·Φ(s′) − Φ(s)
//!
//!   Φ(s) = c − ( w_d · min(d, d_cap) + w_ϕ · ϕ/π ),    Φ = 0 at terminal states (goal, outside)
//! ```
//!
//! with d the tracked distance to the goal, ϕ ∈ [0, π] the angle between the heading and the
//! line to the goal (Figure 3.10), c the offset (default 1, so Φ ∈ [0, 1]) and γ the learner's
//! discount (passed in; the world file holds only the weights, the offset and the radius). Why:
//!
//! - Shaping by a potential (Ng, Harada & Russell 1999) keeps the optimal policy of the task
//!   "reach the goal, stay inside": along any path that ends in a terminal state the discounted
//!   shaping terms telescope to −Φ(start), whatever the path (`tests/tracking_reward.rs`).
//! - Φ rises as the robot nears and faces the goal, so the shaping term is positive for an
//!   action that brings it nearer or turns it towards the goal: with the defaults (w_d = 1/3 per
//!   metre, w_ϕ = 0.1) 0.3 m straight at the goal is worth about +0.1, and a quarter turn to face
//!   it +0.05, small beside the ±1 at the ends.
//! - The cap d_cap (2.7 m) bounds Φ to [0, 1] (w_d·d_cap + w_ϕ = 1 = c), so every shaping
//!   term, and so every reward, lies in [−1, 1] with no clamping (which would break the
//!   telescoping).
//! - The offset c does not change which policy is best, but it sets the sign of what an action
//!   that changes nothing (a vetoed FORWARD, a push against a wall) earns: γΦ − Φ = −(1 − γ)Φ.
//!   With Φ ≤ 0 (c = 0) such a step *pays* (1 − γ)|Φ|, about as much as a step of progress at
//!   γ = 0.8, and a learner that bootstraps (λ < 1) settles on walking into a wall: measured on
//!   the tuning seeds, NAC's policy went to 95 % FORWARD with 85 % of them vetoed. With Φ ≥ 0
//!   standing still costs a little, and progress pays.
//! - A terminal transition is worth exactly its ±1 (its shaping term, −Φ(s) ≤ 0, is reported in
//!   [`Reward::shaping`] but not added, which keeps the reward in [−1, 1]): the return then
//!   differs from Ng et al.'s by γ^(T−1)·Φ(s_(T−1)), the potential of the last state before the
//!   end, which only adds to the goal's +1 (0.9 at 0.3 m facing it) and takes away from the
//!   workspace's −1 at most Φ < 1, so leaving stays worse than any path that stays inside. A
//!   learner that wants the exact form adds `shaping` at terminal transitions itself.
//! - While the tracker reports `lost`, nothing is known of the state: the reward is 0 (and three
//!   `lost` actions in a row end the experiment as truncated, the learner's rule).

pub use crate::world::RewardParams;

use crate::tracking::{Track, TrackStatus};

/// The reward of one action.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reward {
    /// The reward, in [−1, 1].
    pub value: f64,
    /// The tracked body origin reached the goal (the experiment ends, terminated).
    pub goal_reached: bool,
    /// The tracked body origin left the workspace (the experiment ends, terminated).
    pub left_workspace: bool,
    /// The tracker reports the robot lost after the action (the reward is 0).
    pub lost: bool,
    /// The shaping term F = γ·Φ(s′) − Φ(s) of the transition, also at a terminal one (where
    /// Φ(s′) = 0); 0 when either state is unknown.
    pub shaping: f64,
}

/// Whether the track shows the goal reached: the robot's body origin within `goal_radius_m` of
/// the goal's centre (the robot not lost).
pub fn goal_reached(params: &RewardParams, track: &Track) -> bool {
    track.status != TrackStatus::Lost && track.distance_m.is_some_and(|d| d <= params.goal_radius_m)
}

/// Whether the track shows the robot outside the workspace (the robot not lost).
pub fn left_workspace(track: &Track) -> bool {
    track.status != TrackStatus::Lost && track.in_workspace == Some(false)
}

/// Whether the track is a terminal state of the learning (the goal reached, or outside the
/// workspace).
pub fn is_terminal(params: &RewardParams, track: &Track) -> bool {
    goal_reached(params, track) || left_workspace(track)
}

/// The potential Φ of a tracked state: c − (w_d·min(d, d_cap) + w_ϕ·ϕ/π), in [0, 1] with the
/// defaults; 0 at terminal states, and 0 where the distance or ϕ is unknown (lost, or the goal
/// not found).
pub fn potential(params: &RewardParams, track: &Track) -> f64 {
    if track.status == TrackStatus::Lost || is_terminal(params, track) {
        return 0.0;
    }
    match (track.distance_m, track.phi_rad) {
        (Some(d), Some(phi)) => {
            params.potential_offset
                - (params.distance_weight_per_m * d.min(params.distance_cap_m)
                    + params.heading_weight * phi / std::f64::consts::PI)
        }
        _ => 0.0,
    }
}

/// Whether Φ of the track is known (the robot tracked and the goal found).
fn potential_known(track: &Track) -> bool {
    track.status != TrackStatus::Lost && track.distance_m.is_some() && track.phi_rad.is_some()
}

/// The reward of the action that led from the state tracked in `before` to that in `after`,
/// with the learner's discount `gamma` (see the module docs for the formula and why).
pub fn reward(params: &RewardParams, before: &Track, after: &Track, gamma: f64) -> Reward {
    let lost = after.status == TrackStatus::Lost;
    let known = potential_known(before) && (potential_known(after) || is_terminal(params, after));
    let shaping = if known && !lost {
        gamma * potential(params, after) - potential(params, before)
    } else {
        0.0
    };
    let goal = goal_reached(params, after);
    let outside = !goal && left_workspace(after);
    // Unknown potentials (a lost or goal-less `before`) leave `shaping` at 0.
    let value = if lost {
        0.0
    } else if goal {
        1.0
    } else if outside {
        -1.0
    } else {
        shaping
    };
    Reward {
        value,
        goal_reached: goal,
        left_workspace: outside,
        lost,
        shaping,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tracking::{GoalTrack, RobotTrack};
    use crate::world::Workspace;

    fn track_at(x: f64, y: f64, heading_rad: f64) -> Track {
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
            x_m: 1.2,
            y_m: 0.85,
        };
        Track::of(TrackStatus::Found, robot, Some(goal), &Workspace::default())
    }

    #[test]
    fn a_step_of_thirty_centimetres_straight_at_the_goal_is_worth_about_a_tenth() {
        let p = RewardParams::default();
        let before = track_at(0.0, 0.85, 0.0);
        let after = track_at(0.3, 0.85, 0.0);
        let r = reward(&p, &before, &after, 0.99);
        assert!((r.value - 0.1).abs() < 0.015, "{r:?}");
        assert!(!r.goal_reached && !r.left_workspace && !r.lost);
    }

    #[test]
    fn lost_is_worth_nothing() {
        let p = RewardParams::default();
        let before = track_at(0.0, 0.85, 0.0);
        let r = reward(&p, &before, &Track::lost(before.goal), 0.99);
        assert_eq!((r.value, r.lost), (0.0, true));
        let r = reward(&p, &Track::lost(before.goal), &before, 0.99);
        assert_eq!((r.value, r.lost), (0.0, false));
    }
}
