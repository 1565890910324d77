//! The `Robot` interface: what every backend (the simulator, the real Aibo over Tekkotsu, the
//! fake Aibo over loopback) offers to the vision and control stack.
//!
//! Everything here is a *wire value*: an [`Observation`] holds exactly what the real robot's link
//! carries, and commands are the normalised values Tekkotsu's walk and head servers take
//! (`CONVENTIONS.md`, "Observations and the wire"). Ground truth is not part of an observation;
//! backends that know it (the simulator, the fake robot in lockstep) expose it through
//! [`Robot::ground_truth`], a separate accessor that the controllers never read.
//!
//! This module sits at the bottom of the layering and imports nothing from the crate.
//!
//! ```text
//!   controller ──WalkCommand / HeadCommand──▶ Robot ──▶ sim | aibo (TCP) | fake aibo
//!   controller ◀────────── Observation ─────── Robot
//!   logger     ◀────────── GroundTruth ──────── Robot (sim / lockstep only)
//! ```

mod command;
mod ers7;
mod observation;

pub use command::{HeadCommand, WalkCommand};
pub use ers7::{
    CAMERA_FPS, CAMERA_FRAME_PERIOD_MS, HEAD_NOD_RANGE_RAD, HEAD_PAN_RANGE_RAD,
    HEAD_TILT_RANGE_RAD, IR_CHEST_RANGE_MM, IR_FAR_RANGE_MM, IR_NEAR_RANGE_MM,
    WALK_MAX_BACKWARD_M_PER_S, WALK_MAX_FORWARD_M_PER_S, WALK_MAX_STRAFE_M_PER_S,
    WALK_MAX_TURN_RAD_PER_S,
};
pub use observation::{
    GrayFrame, GrayFrameError, HeadAngles, IrReadings, Observation, roll_pitch_from_specific_force,
};

use std::fmt;

/// Ground truth of a backend that knows it: the robot's pose on the plot and its contacts.
///
/// Never part of an [`Observation`]; used for logs (`trajectory.csv`) and experiments only.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundTruth {
    /// Body x in the world frame (metres).
    pub x_m: f64,
    /// Body y in the world frame (metres).
    pub y_m: f64,
    /// Body yaw, counter-clockwise from +x (radians, wrapped to (−π, π]).
    pub yaw_rad: f64,
    /// Whether the robot's collider touches a wall (or any static obstacle) now.
    pub in_contact: bool,
    /// Number of contact onsets (transitions from free to touching) since the episode began.
    pub contact_onsets: u32,
}

/// Why a backend could not carry out a request.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    /// The link to the robot failed and could not be restored before the deadline.
    #[error("robot link lost: {reason}")]
    LinkLost {
        /// What failed, in words (which server, which error).
        reason: String,
    },
    /// A person must act before the request can be carried out: resetting a free-running
    /// robot means putting it at the start by hand (the caller prompts the operator).
    #[error("an operator is needed: {what}")]
    OperatorNeeded {
        /// What the operator must do, in words.
        what: String,
    },
    /// The backend failed for another reason (a renderer error, a protocol error).
    #[error("{component}: {reason}")]
    Backend {
        /// The part of the backend that failed (`"render"`, `"camera"`, …).
        component: &'static str,
        /// What went wrong.
        reason: String,
    },
}

/// A robot that the stack can drive: the simulator, a real ERS-7 or the fake one.
///
/// The simulator advances simulated time to the next camera frame (30 Hz) on each
/// [`next_observation`](Robot::next_observation); a real robot returns the newest complete frame
/// paired with the newest world state.
pub trait Robot {
    /// Sends a walk command (normalised forward, strafe, turn). It holds until the next one, or
    /// until the walk's dead-man stop fires after 3 s without a command.
    fn send_walk(&mut self, command: WalkCommand) -> Result<(), RobotError>;

    /// Sends a head command (absolute joint targets as the head server's wire values).
    fn send_head(&mut self, command: HeadCommand) -> Result<(), RobotError>;

    /// Waits for (or, in simulation, advances to) the next camera frame and returns what the link
    /// carries for it.
    fn next_observation(&mut self) -> Result<Observation, RobotError>;

    /// Ground truth for logs, where the backend knows it (`None` on a real robot).
    fn ground_truth(&self) -> Option<GroundTruth> {
        None
    }

    /// A hint for the next [`next_observation`](Self::next_observation) only: whether anything
    /// will look at its camera image. A simulator may skip rendering a frame nobody looks at
    /// (the observation then carries no image); a real robot's camera streams regardless, and
    /// the default ignores the hint. It changes nothing else in the observation.
    fn hint_image_needed(&mut self, _needed: bool) {}
}

impl fmt::Display for GroundTruth {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "({:.3} m, {:.3} m, {:.1}°){}",
            self.x_m,
            self.y_m,
            self.yaw_rad.to_degrees(),
            if self.in_contact { " in contact" } else { "" }
        )
    }
}

impl<R: Robot + ?Sized> Robot for Box<R> {
    fn send_walk(&mut self, command: WalkCommand) -> Result<(), RobotError> {
        (**self).send_walk(command)
    }
    fn send_head(&mut self, command: HeadCommand) -> Result<(), RobotError> {
        (**self).send_head(command)
    }
    fn next_observation(&mut self) -> Result<Observation, RobotError> {
        (**self).next_observation()
    }
    fn ground_truth(&self) -> Option<GroundTruth> {
        (**self).ground_truth()
    }
    fn hint_image_needed(&mut self, needed: bool) {
        (**self).hint_image_needed(needed)
    }
}
