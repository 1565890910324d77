//! The simulated ERS-7: rapier physics, a Tekkotsu-like walk, the head and the sensors.
//!
//! [`Simulator`] joins the parts; each lives in its own file:
//!
//! | file | concept |
//! | --- | --- |
//! | `physics.rs` | the rapier world: floors, walls, the robot's upright dynamic body |
//! | `walk.rs` | the walk server and engine: scaling, acceleration limits, dead-man stop, walk errors |
//! | `gait.rs` | the trot's bob, sway and roll |
//! | `head.rs` | the head joints moving at the head pointer's speeds |
//! | `sensors.rs` | the IR channels (ray casts) and the accelerometer |
//! | `kinematics.rs` | the head chain: camera and IR mounts |
//! | `noise.rs` | the named, seeded random streams |
//!
//! Signs (CONVENTIONS.md, `kinematics.rs`): body x forward, y left, z up; body pitch > 0 is nose
//! down (the walk holds 12°); roll > 0 lifts the left side.

mod gait;
mod head;
mod kinematics;
mod noise;
mod physics;
mod sensors;
mod simulator;
mod walk;

pub use gait::{Gait, GaitOffset};
pub use head::Head;
pub use kinematics::{
    CAMERA_IN_NOD_M, CHEST_IR_DOWN_RAD, CHEST_IR_IN_BODY_M, FAR_IR_IN_NOD_M, HeadJoints,
    NEAR_IR_IN_NOD_M, NECK_LENGTH_M, TILT_JOINT_IN_BODY_M, body_from_camera, body_from_head,
    head_from_optical, world_from_body,
};
pub use noise::NoiseStream;
pub use physics::CONTACT_SKIN_M;
pub use sensors::{ACCEL_RANGE_M_PER_S2, GRAVITY_M_PER_S2};
pub use simulator::{SimError, Simulator, wrap_angle};
pub use walk::{BodyVelocity, EpisodeErrors, WalkEngine};
