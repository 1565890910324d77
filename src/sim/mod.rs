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
//!
//! ```
//! use aibo_nav::robot::WalkCommand;
//! use aibo_nav::sim::Simulator;
//! use aibo_nav::world::World;
//!
//! let world = World::load("worlds/empty.ron")?.without_noise();
//! let mut sim = Simulator::new(&world, 0)?;
//! sim.apply_walk(WalkCommand::new(1.0, 0.0, 0.0)); // full speed ahead: 160 mm/s
//! for _ in 0..30 {
//!     sim.step_frame(); // 1/30 s each
//! }
//! let truth = sim.ground_truth();
//! assert!(truth.x_m > world.start.x_m + 0.1);
//! assert!(sim.observation().ir.chest_mm < 200.0); // the floor, a short way ahead
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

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
pub use noise::{NoiseStream, experiment_seed};
pub use physics::CONTACT_SKIN_M;
pub use sensors::{ACCEL_RANGE_M_PER_S2, GRAVITY_M_PER_S2};
pub use simulator::{SimError, Simulator, wrap_angle};
pub use walk::{BodyVelocity, EpisodeErrors, WalkEngine};
