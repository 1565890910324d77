//! Closed-loop control: walk straight by the vanishing point (thesis Table 3.2), turn like a
//! chicken (Table 3.4, Figure 2.7), veto collisions on the head IR, and the four actions of the
//! learning built from them (§2.6), with their open-loop variants.
//!
//! ```text
//!   Observation ─▶ vision::VisionModule ─▶ ex (walking) | Δex, Δey (turning)
//!        │                                   │
//!        │            forward (Table 3.2) ◀──┤──▶ turn (Table 3.4): head leads, body follows
//!        │                   │                              │
//!        ├──▶ odometry (commanded velocity: how far)        │
//!        └──▶ veto (head near IR < 150 mm: no forward) ◀────┘
//!                            │
//!                 actions: FORWARD, BACKWARD, LEFT, RIGHT ─▶ WalkCommand, HeadCommand
//! ```
//!
//! | file | concept |
//! | --- | --- |
//! | `forward.rs` | Table 3.2: the turn and speed from the averaged vanishing-point error |
//! | `turn.rs` | Table 3.4 and Figure 2.7: head lead, body follow with head compensation, alignment |
//! | `geometry.rs` | the head chain as the controllers need it: the viewing poses, the parallax of a turn |
//! | `odometry.rs` | dead reckoning from the commanded velocity; the open-loop holds |
//! | `veto.rs` | the anti-collision layer on the head IR |
//! | `actions.rs` | the four actions as a [`crate::recording::CommandSource`], their outcomes and phases |
//!
//! Everything here sees only the [`crate::robot::Robot`] interface's types (observations,
//! commands): the same controllers drive the simulator, the fake robot and a real ERS-7, and
//! they are deterministic (time is the observations' timestamps).

mod actions;
mod forward;
mod geometry;
mod odometry;
mod turn;
mod veto;

pub use actions::{Action, ActionParams, ActionReport, ActionRunner, LoopMode, Outcome, Phase};
pub use forward::{ForwardController, ForwardParams, WalkSense};
pub use geometry::{
    CAMERA_IN_NOD_M, CameraPlacement, IR_BEHIND_CAMERA_M, NECK_LENGTH_M, TILT_JOINT_IN_BODY_M,
    TurnGeometry, ViewingPose,
};
pub use odometry::{NominalHold, OdometryParams, WalkOdometry, nominal_hold};
pub use turn::{TurnCommands, TurnController, TurnParams, TurnPhase};
pub use veto::{CollisionVeto, VetoParams, Vetoed};
