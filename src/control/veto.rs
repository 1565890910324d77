//! The anti-collision layer: a forward command is vetoed when the head's near IR sees an
//! obstacle closer than a threshold.
//!
//! The thesis put this layer inside the robot (§2.2, §3.2: "the robot has the right to veto a
//! control order if it implies a collision"); with stock Tekkotsu there is no such behaviour on
//! the robot, so it runs here, on the PC side, on the observation every backend delivers. The
//! ERS-7 has no rear sensor: backward commands are never vetoed (a contact while backing shows
//! only in the simulator's ground truth).
//!
//! ```text
//!   forward > 0 and near IR < threshold ─▶ vetoed: forward := 0 (turning in place stays allowed)
//! ```
//!
//! The threshold (default 150 mm) leaves room for what happens after the reading: the near IR
//! measures every 50 ms and the command goes out a frame later (≈ 13 mm at 160 mm/s), the walk
//! decelerates at 0.5 m/s² (≈ 26 mm from full speed), the reading's noise is ≈ 2 % + 2 mm, and
//! with the camera levelled the robot's nose is ≈ 15 mm ahead of the sensor: a robot walking at
//! a wall stops with its nose ≈ 9 cm from it.

use crate::robot::{Observation, WalkCommand};

/// Parameters of the veto.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VetoParams {
    /// A forward command is vetoed when the near IR reads less than this (default: 150 mm).
    pub near_threshold_mm: f32,
}

impl Default for VetoParams {
    fn default() -> Self {
        Self {
            near_threshold_mm: 150.0,
        }
    }
}

/// Why a command was vetoed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vetoed {
    /// The near IR reading that vetoed it (mm).
    pub near_mm: f32,
}

/// The anti-collision layer.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CollisionVeto {
    params: VetoParams,
}

impl CollisionVeto {
    /// A veto with these parameters.
    pub fn new(params: VetoParams) -> Self {
        Self { params }
    }

    /// Whether `command` would walk into an obstacle the observation's head IR sees.
    pub fn check(&self, observation: &Observation, command: WalkCommand) -> Option<Vetoed> {
        let near = observation.ir.near_mm;
        // A NaN reading is broken, not free: it vetoes too.
        let blocked = near.is_nan() || near < self.params.near_threshold_mm;
        (command.forward > 0.0 && blocked).then_some(Vetoed { near_mm: near })
    }

    /// The command with its forward part removed when vetoed, and whether it was.
    pub fn guard(&self, observation: &Observation, command: WalkCommand) -> (WalkCommand, bool) {
        match self.check(observation, command) {
            Some(_) => (
                WalkCommand {
                    forward: 0.0,
                    ..command
                },
                true,
            ),
            None => (command, false),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::{HeadAngles, IrReadings};

    fn obs(near_mm: f32) -> Observation {
        Observation {
            frame: 0,
            timestamp_ms: 0,
            head: HeadAngles::default(),
            ir: IrReadings {
                near_mm,
                far_mm: 1500.0,
                chest_mm: 200.0,
            },
            accel_m_per_s2: [0.0, 0.0, -9.81],
            image: None,
        }
    }

    #[test]
    fn forward_is_vetoed_near_a_wall_and_backward_never() {
        let v = CollisionVeto::default();
        let fwd = WalkCommand::new(1.0, 0.0, 0.2);
        assert!(v.check(&obs(120.0), fwd).is_some());
        assert!(v.check(&obs(f32::NAN), fwd).is_some());
        assert!(v.check(&obs(300.0), fwd).is_none());
        assert!(
            v.check(&obs(60.0), WalkCommand::new(-1.0, 0.0, 0.0))
                .is_none()
        );
        assert!(
            v.check(&obs(60.0), WalkCommand::new(0.0, 0.0, 1.0))
                .is_none()
        );
        let (guarded, vetoed) = v.guard(&obs(100.0), fwd);
        assert!(vetoed);
        assert_eq!(guarded, WalkCommand::new(0.0, 0.0, 0.2));
    }

    #[test]
    fn the_threshold_is_strict_and_a_guarded_free_command_passes_unchanged() {
        let v = CollisionVeto::new(VetoParams {
            near_threshold_mm: 200.0,
        });
        let fwd = WalkCommand::new(0.3, -0.1, 0.2);
        // "Closer than" the threshold: at it, the way is free.
        assert!(v.check(&obs(200.0), fwd).is_none());
        assert_eq!(
            v.check(&obs(199.5), fwd).map(|x| x.near_mm),
            Some(199.5),
            "the reading that vetoed is reported"
        );
        assert!(
            v.check(&obs(180.0), fwd).is_some(),
            "the threshold is the parameter's"
        );
        assert_eq!(v.guard(&obs(250.0), fwd), (fwd, false));
        assert_eq!(
            v.guard(&obs(150.0), fwd),
            (WalkCommand::new(0.0, -0.1, 0.2), true)
        );
    }
}
