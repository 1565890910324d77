//! Odometry as the robot would do it, without ground truth: the walk's *commanded* velocity
//! integrated over the observations' timestamps, through the acceleration limit the walk applies
//! (Tekkotsu's walk reports the same kind of dead reckoning). It measures how far a FORWARD or
//! BACKWARD has gone, and plans the commands of the open-loop actions.
//!
//! ```text
//!   command in force (normalised) × max speed = target ─▶ |dv| ≤ a·dt ─▶ v ─▶ ∫ v dt = distance
//!   stop when distance + v²/(2a) + v·dt/2 ≥ extent (the ramp down covers v²/(2a))
//!   turn command × max turn rate = target ─▶ |dω| ≤ α·dt ─▶ ω (whether the walk is still)
//! ```
//!
//! It knows nothing of the walk's speed-gain error or slips (σ 5 % in the simulator): a real
//! robot would not either, so the extent walked is the commanded one, and the vision corrects
//! the direction only.

use crate::robot::{WALK_MAX_BACKWARD_M_PER_S, WALK_MAX_FORWARD_M_PER_S, WALK_MAX_TURN_RAD_PER_S};

/// The walk's figures that the odometry assumes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OdometryParams {
    /// Speed of a forward value of +1 (default: 0.160 m/s, the stock ERS-7 walk).
    pub max_forward_m_per_s: f64,
    /// Speed of a forward value of −1 (default: 0.156 m/s).
    pub max_backward_m_per_s: f64,
    /// Turn rate of a turn value of ±1 (default: 2.03 rad/s).
    pub max_turn_rad_per_s: f64,
    /// The walk's linear acceleration limit (default: 0.5 m/s², the simulator's assumption:
    /// no source gives Tekkotsu's).
    pub accel_m_per_s2: f64,
    /// The walk's angular acceleration limit (default: 6 rad/s², likewise an assumption).
    pub turn_accel_rad_per_s2: f64,
}

impl Default for OdometryParams {
    fn default() -> Self {
        Self {
            max_forward_m_per_s: WALK_MAX_FORWARD_M_PER_S,
            max_backward_m_per_s: WALK_MAX_BACKWARD_M_PER_S,
            max_turn_rad_per_s: WALK_MAX_TURN_RAD_PER_S,
            accel_m_per_s2: 0.5,
            turn_accel_rad_per_s2: 6.0,
        }
    }
}

/// Dead reckoning of the forward motion from the commands, and the turn rate they ramp to.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkOdometry {
    params: OdometryParams,
    speed_m_per_s: f64,
    distance_m: f64,
    turn_rate_rad_per_s: f64,
}

impl WalkOdometry {
    /// Standing still, nothing walked.
    pub fn new(params: OdometryParams) -> Self {
        Self {
            params,
            speed_m_per_s: 0.0,
            distance_m: 0.0,
            turn_rate_rad_per_s: 0.0,
        }
    }

    /// Advances by `dt_s` with `forward` and `turn` (the normalised forward and turn commands
    /// in force).
    pub fn advance(&mut self, dt_s: f64, forward: f32, turn: f32) {
        let p = &self.params;
        let target_rad_per_s = turn.clamp(-1.0, 1.0) as f64 * p.max_turn_rad_per_s;
        let max_dw = p.turn_accel_rad_per_s2 * dt_s;
        self.turn_rate_rad_per_s +=
            (target_rad_per_s - self.turn_rate_rad_per_s).clamp(-max_dw, max_dw);
        let f = (forward as f64).clamp(-1.0, 1.0);
        let target = if f >= 0.0 {
            f * p.max_forward_m_per_s
        } else {
            f * p.max_backward_m_per_s
        };
        let v0 = self.speed_m_per_s;
        let max_dv = p.accel_m_per_s2 * dt_s;
        let dv = (target - v0).clamp(-max_dv, max_dv);
        // Within the interval the speed ramps, then holds: integrate the two pieces exactly.
        let ramp_s = if max_dv > 0.0 {
            dt_s * dv.abs() / max_dv
        } else {
            0.0
        };
        let v1 = v0 + dv;
        self.distance_m += 0.5 * (v0 + v1) * ramp_s + v1 * (dt_s - ramp_s);
        self.speed_m_per_s = v1;
    }

    /// Signed distance walked (metres, > 0 forward).
    pub fn distance_m(&self) -> f64 {
        self.distance_m
    }

    /// Signed speed now (m/s).
    pub fn speed_m_per_s(&self) -> f64 {
        self.speed_m_per_s
    }

    /// Signed turn rate now (rad/s, > 0 counter-clockwise).
    pub fn turn_rate_rad_per_s(&self) -> f64 {
        self.turn_rate_rad_per_s
    }

    /// How far the walk goes on after a stop command now (metres, unsigned).
    pub fn stopping_distance_m(&self) -> f64 {
        self.speed_m_per_s * self.speed_m_per_s / (2.0 * self.params.accel_m_per_s2)
    }

    /// Whether a stop sent now lands closest to `extent_m` (unsigned) of the walk: stopping a
    /// frame later would add about `speed·dt` more.
    pub fn should_stop(&self, extent_m: f64, dt_s: f64) -> bool {
        self.distance_m.abs() + self.stopping_distance_m() + 0.5 * self.speed_m_per_s.abs() * dt_s
            >= extent_m
    }
}

/// A command held for whole frames, then a stop: the open-loop actions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NominalHold {
    /// Frames to hold the command.
    pub frames: u32,
    /// The command's magnitude (normalised, ≤ the requested one).
    pub magnitude: f32,
}

/// Plans a hold of whole frames (`frame_s` each) that covers `extent` (metres or radians) on the
/// nominal walk (maximum speed `max_speed` per unit command, acceleration limit `accel`), at a
/// magnitude of at most `magnitude`: the fewest frames that reach the extent, and the magnitude
/// lowered so that it is reached exactly. Held for T at speed v, a ramped walk covers v·T when
/// T ≥ v/a (the ramp up loses what the ramp down adds) and a·T² otherwise.
pub fn nominal_hold(
    extent: f64,
    max_speed: f64,
    accel: f64,
    magnitude: f32,
    frame_s: f64,
) -> NominalHold {
    let extent = extent.abs();
    let v = max_speed * (magnitude as f64).clamp(0.0, 1.0);
    if extent <= 0.0 || v <= 0.0 || frame_s <= 0.0 {
        return NominalHold {
            frames: 0,
            magnitude: 0.0,
        };
    }
    let covered = |v: f64, t: f64| if t >= v / accel { v * t } else { accel * t * t };
    let mut frames = 1u32;
    while covered(v, frames as f64 * frame_s) < extent {
        frames += 1;
    }
    let t = frames as f64 * frame_s;
    // Lowered to v′ = extent/t, the hold covers v′·t = extent exactly: the ramp completes in
    // time, since covered(v, t) ≥ extent implies extent ≤ a·t² (both branches), i.e. v′ ≤ a·t.
    let speed = extent / t;
    NominalHold {
        frames,
        magnitude: ((speed / max_speed) as f32).min(magnitude),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn odometry_follows_the_ramp_and_stops_on_time() {
        let mut o = WalkOdometry::new(OdometryParams::default());
        let dt = 1.0 / 30.0;
        let mut frames = 0;
        while !o.should_stop(0.3, dt) {
            o.advance(dt, 1.0, 0.0);
            frames += 1;
        }
        while o.speed_m_per_s() > 0.0 {
            o.advance(dt, 0.0, 0.0);
        }
        assert!(
            (o.distance_m() - 0.3).abs() < 0.16 * dt,
            "{}",
            o.distance_m()
        );
        // 0.3 m at 0.16 m/s is 1.875 s of walking.
        assert!((frames as f64 * dt - 1.875).abs() < 0.1, "{frames}");
    }

    #[test]
    fn each_step_integrates_the_ramp_then_the_hold_exactly() {
        let p = OdometryParams::default();
        let mut o = WalkOdometry::new(p);
        // From rest, 0.1 s at full forward: 0.5 m/s² ramps to 0.05 m/s, a triangle.
        o.advance(0.1, 1.0, 0.0);
        assert!((o.speed_m_per_s() - 0.05).abs() < 1e-12, "{o:?}");
        assert!((o.distance_m() - 0.5 * 0.05 * 0.1).abs() < 1e-12, "{o:?}");
        // Close to the top speed: the ramp takes 0.02 s of the 0.1, then 0.16 m/s holds.
        o.advance(0.2, 1.0, 0.0);
        assert!((o.speed_m_per_s() - 0.15).abs() < 1e-12, "{o:?}");
        let before = o.distance_m();
        o.advance(0.1, 1.0, 0.0);
        assert!((o.speed_m_per_s() - p.max_forward_m_per_s).abs() < 1e-12);
        let want = 0.5 * (0.15 + 0.16) * 0.02 + 0.16 * 0.08;
        assert!((o.distance_m() - before - want).abs() < 1e-12, "{o:?}");
        // Forward and backward have their own top speeds; commands beyond ±1 are clamped.
        o.advance(10.0, 3.0, 0.0);
        assert_eq!(o.speed_m_per_s(), p.max_forward_m_per_s);
        o.advance(10.0, -3.0, 0.0);
        assert!((o.speed_m_per_s() + p.max_backward_m_per_s).abs() < 1e-12);
        o.advance(10.0, -0.5, 0.0);
        assert!((o.speed_m_per_s() + 0.5 * p.max_backward_m_per_s).abs() < 1e-12);
        // A zero time step changes nothing.
        let still = o.clone();
        o.advance(0.0, 1.0, 1.0);
        assert_eq!(o, still);
    }

    #[test]
    fn the_stopping_distance_and_the_stop_decision() {
        let p = OdometryParams::default();
        let mut o = WalkOdometry::new(p);
        o.advance(10.0, 1.0, 0.0);
        // v²/(2a) at 0.16 m/s and 0.5 m/s²: 2.56 cm.
        assert!((o.stopping_distance_m() - 0.0256).abs() < 1e-12);
        let walked = o.distance_m();
        // Stop when walked + v²/(2a) + v·dt/2 reaches the extent, not a hair before.
        let dt = 1.0 / 30.0;
        let reach = walked + o.stopping_distance_m() + 0.5 * o.speed_m_per_s() * dt;
        assert!(o.should_stop(reach, dt));
        assert!(!o.should_stop(reach + 1e-9, dt));
        // v²/(2a) with another acceleration limit (at the default 0.5 m/s², 2a = 1).
        let slow = OdometryParams {
            accel_m_per_s2: 0.2,
            ..p
        };
        let mut s = WalkOdometry::new(slow);
        s.advance(10.0, 1.0, 0.0);
        assert!((s.stopping_distance_m() - 0.0256 / 0.4).abs() < 1e-12);
        // Backward counts by magnitude.
        let mut b = WalkOdometry::new(p);
        b.advance(10.0, -1.0, 0.0);
        let reach = b.distance_m().abs() + b.stopping_distance_m() - 0.5 * b.speed_m_per_s() * dt;
        assert!(b.should_stop(reach, dt) && !b.should_stop(reach + 1e-9, dt));
    }

    #[test]
    fn the_turn_rate_ramps_to_the_command_at_the_angular_acceleration() {
        let p = OdometryParams::default();
        let mut o = WalkOdometry::new(p);
        // 6 rad/s² for 0.05 s: 0.3 rad/s towards 0.5 × 2.03 rad/s, then there and no further.
        o.advance(0.05, 0.0, 0.5);
        assert!((o.turn_rate_rad_per_s() - 0.3).abs() < 1e-9, "{o:?}");
        o.advance(0.05, 0.0, 0.5);
        assert!((o.turn_rate_rad_per_s() - 0.6).abs() < 1e-9, "{o:?}");
        for _ in 0..10 {
            o.advance(0.05, 0.0, 0.5);
        }
        assert!((o.turn_rate_rad_per_s() - 0.5 * p.max_turn_rad_per_s).abs() < 1e-9);
        // Turning in place walks nowhere.
        assert_eq!((o.distance_m(), o.speed_m_per_s()), (0.0, 0.0));
        // A command beyond −1 is the walk's full rate clockwise, reached in time.
        o.advance(2.0, 0.0, -3.0);
        assert!(
            (o.turn_rate_rad_per_s() + p.max_turn_rad_per_s).abs() < 1e-9,
            "{o:?}"
        );
        // And a stop ramps down at the same rate.
        o.advance(0.1, 0.0, 0.0);
        assert!((o.turn_rate_rad_per_s() + p.max_turn_rad_per_s - 0.6).abs() < 1e-9);
    }

    #[test]
    fn backward_walks_count_negative() {
        let mut o = WalkOdometry::new(OdometryParams::default());
        for _ in 0..60 {
            o.advance(1.0 / 30.0, -1.0, 0.0);
        }
        assert!(o.distance_m() < -0.25 && o.speed_m_per_s() < -0.15);
    }

    #[test]
    fn a_hold_of_nothing_is_no_hold() {
        let p = OdometryParams::default();
        let none = NominalHold {
            frames: 0,
            magnitude: 0.0,
        };
        let (max, accel, dt) = (p.max_forward_m_per_s, p.accel_m_per_s2, 1.0 / 30.0);
        assert_eq!(nominal_hold(0.0, max, accel, 0.5, dt), none);
        assert_eq!(nominal_hold(0.3, max, accel, 0.0, dt), none);
        assert_eq!(nominal_hold(0.3, max, accel, -0.5, dt), none);
        assert_eq!(nominal_hold(0.3, max, accel, 0.5, 0.0), none);
        // The sign of the extent is the caller's: the hold is the same either way.
        assert_eq!(
            nominal_hold(-0.3, max, accel, 0.5, dt),
            nominal_hold(0.3, max, accel, 0.5, dt)
        );
        assert!(nominal_hold(0.3, max, accel, 0.5, dt).frames > 0);
    }

    #[test]
    fn a_hold_is_the_fewest_frames_that_reach_the_extent() {
        let p = OdometryParams::default();
        // Half speed (0.08 m/s) for one frame of 0.5 s covers 0.04 m exactly (the ramp, 0.16 s,
        // fits in it): one frame, at the magnitude asked, not two at a lower one.
        let extent = p.max_forward_m_per_s / 4.0;
        let hold = nominal_hold(extent, p.max_forward_m_per_s, p.accel_m_per_s2, 0.5, 0.5);
        assert_eq!(
            hold,
            NominalHold {
                frames: 1,
                magnitude: 0.5
            }
        );
        // A hair more needs a second frame, at a magnitude lowered to cover it exactly.
        let hold = nominal_hold(
            extent * 1.01,
            p.max_forward_m_per_s,
            p.accel_m_per_s2,
            0.5,
            0.5,
        );
        assert_eq!(hold.frames, 2);
        assert!((hold.magnitude - 0.2525).abs() < 1e-6, "{hold:?}");
    }

    #[test]
    fn nominal_holds_cover_the_extent_exactly() {
        let p = OdometryParams::default();
        let dt = 1.0 / 30.0;
        for &(extent, max, accel) in &[
            (0.3, p.max_forward_m_per_s, p.accel_m_per_s2),
            (1.5, p.max_forward_m_per_s, p.accel_m_per_s2),
            (
                90f64.to_radians(),
                p.max_turn_rad_per_s,
                p.turn_accel_rad_per_s2,
            ),
            (
                20f64.to_radians(),
                p.max_turn_rad_per_s,
                p.turn_accel_rad_per_s2,
            ),
        ] {
            let hold = nominal_hold(extent, max, accel, 0.5, dt);
            // Simulate the ramped walk at the planned magnitude.
            let (mut v, mut d) = (0.0f64, 0.0f64);
            let target = hold.magnitude as f64 * max;
            let n = 10_000;
            let h = dt / n as f64;
            for k in 0..(hold.frames as usize + 40) * n {
                let goal = if k < hold.frames as usize * n {
                    target
                } else {
                    0.0
                };
                v += (goal - v).clamp(-accel * h, accel * h);
                d += v * h;
            }
            assert!(
                (d - extent).abs() < extent * 0.01,
                "{extent}: {d} with {hold:?}"
            );
        }
    }
}
