//! The head: neck tilt, pan and nod, moved as Tekkotsu's head pointer moves them
//! (aibo-ers7.md §1.5, §2.5).
//!
//! A [`HeadCommand`] carries the head server's wire values; the server decodes them with its
//! asymmetric mapping (`|v| · range[v > 0 ? max : min]`), and the joints move towards those
//! absolute targets at the head pointer's speed limits (tilt 3.19 rad/s, pan and nod 5.78 rad/s by
//! default). Targets beyond the world's joint limits are clamped, so the encoders never leave
//! them.

use super::kinematics::HeadJoints;
use crate::robot::HeadCommand;
use crate::world::HeadParams;

/// The three head joints: targets and actual (encoder) angles.
#[derive(Debug, Clone)]
pub struct Head {
    params: HeadParams,
    target: HeadJoints,
    actual: HeadJoints,
}

impl Head {
    /// A head looking straight ahead (all joints at 0).
    pub fn new(params: &HeadParams) -> Self {
        Self {
            params: params.clone(),
            target: HeadJoints::default(),
            actual: HeadJoints::default(),
        }
    }

    /// Takes a command as the head server does: decodes the wire values and clamps the targets
    /// to the joint limits.
    pub fn command(&mut self, cmd: HeadCommand) {
        let (tilt, pan, nod) = cmd.to_angles_rad();
        self.set_target(HeadJoints {
            tilt_rad: tilt as f64,
            pan_rad: pan as f64,
            nod_rad: nod as f64,
        });
    }

    /// Sets absolute targets (radians), each clamped to its joint's limits.
    pub fn set_target(&mut self, target: HeadJoints) {
        let p = &self.params;
        self.target = HeadJoints {
            tilt_rad: clamp(target.tilt_rad, p.tilt_range_rad),
            pan_rad: clamp(target.pan_rad, p.pan_range_rad),
            nod_rad: clamp(target.nod_rad, p.nod_range_rad),
        };
    }

    /// The clamped targets.
    pub fn target(&self) -> HeadJoints {
        self.target
    }

    /// The encoder angles.
    pub fn joints(&self) -> HeadJoints {
        self.actual
    }

    /// Moves each joint towards its target for `dt_s` at its speed limit.
    pub fn update(&mut self, dt_s: f64) {
        let p = &self.params;
        let step = |actual: f64, target: f64, speed: f64, range: (f64, f64)| {
            let max = speed * dt_s;
            clamp(actual + (target - actual).clamp(-max, max), range)
        };
        self.actual = HeadJoints {
            tilt_rad: step(
                self.actual.tilt_rad,
                self.target.tilt_rad,
                p.tilt_speed_rad_per_s,
                p.tilt_range_rad,
            ),
            pan_rad: step(
                self.actual.pan_rad,
                self.target.pan_rad,
                p.pan_speed_rad_per_s,
                p.pan_range_rad,
            ),
            nod_rad: step(
                self.actual.nod_rad,
                self.target.nod_rad,
                p.nod_speed_rad_per_s,
                p.nod_range_rad,
            ),
        };
    }
}

/// Clamps to a range; NaN becomes the value in the range closest to 0.
fn clamp(v: f64, (lo, hi): (f64, f64)) -> f64 {
    if v.is_nan() {
        0.0f64.clamp(lo, hi)
    } else {
        v.clamp(lo, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joints_move_at_the_head_pointer_speeds() {
        let p = HeadParams::default();
        let mut h = Head::new(&p);
        h.set_target(HeadJoints {
            tilt_rad: -1.0,
            pan_rad: 1.0,
            nod_rad: 0.7,
        });
        let dt = 1.0 / 240.0;
        for _ in 0..24 {
            h.update(dt);
        }
        let j = h.joints();
        assert!((j.tilt_rad + 0.1 * p.tilt_speed_rad_per_s).abs() < 1e-9);
        assert!((j.pan_rad - 0.1 * p.pan_speed_rad_per_s).abs() < 1e-9);
        assert!((j.nod_rad - 0.1 * p.nod_speed_rad_per_s).abs() < 1e-9);
        for _ in 0..240 {
            h.update(dt);
        }
        assert_eq!(h.joints(), h.target());
    }

    #[test]
    fn nan_targets_hold_the_neutral_pose() {
        let mut h = Head::new(&HeadParams::default());
        h.set_target(HeadJoints {
            tilt_rad: f64::NAN,
            pan_rad: f64::NAN,
            nod_rad: f64::NAN,
        });
        assert_eq!(h.target(), HeadJoints::default());
    }
}
