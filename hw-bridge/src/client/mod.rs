//! The PC side: connections with timeouts and reconnection, the reader and sender threads, and
//! [`AiboLink`], which brings a robot up and pairs camera frames with world states.
//!
//! ```text
//!                 ┌──────────── AiboLink ─────────────────────────────────────┐
//!   send_walk ──▶ │ walk sender thread ── latest command, sent once per call ┼──▶ 10050
//!   send_head ──▶ │ head sender thread ── latest command, sent once per call ┼──▶ 10052
//!                 │ e-stop monitor thread ◀── on / off pushes ────────────────┼─── 10053
//!   next_obs  ◀── │ newest camera frame ◀── camera reader thread ─────────────┼─── 10011
//!             ◀── │ newest world state  ◀── world-state reader thread ────────┼─── 10031
//!                 │ ServerStarter: !set / !select through the Controller ─────┼──▶ 10020
//!                 │ lockstep client (fake robot only): STEP ⇄ report ─────────┼──▶ 10090
//!                 └───────────────────────────────────────────────────────────┘
//! ```
//!
//! Every queue is a single slot holding the newest value (a frame, a record, a command), so
//! nothing grows when one side is slower; every thread is named `hw-bridge-…`. A dropped
//! connection is retried with exponential backoff until [`LinkTimeouts::reconnect_deadline`]
//! after the loss, then the operation fails with [`LinkError`]; faults on the way are recorded
//! ([`LinkFault`]) for the caller to report.

mod connect;
mod controller;
mod error;
mod estop;
mod faults;
mod latest;
mod link;
mod lockstep;
mod reader;
mod sender;
mod timeouts;

pub(crate) use connect::peer_closed;
pub use connect::{Endpoint, connect_with_backoff};
pub use controller::{CameraSetup, ControllerClient, ServerStarter};
pub use error::LinkError;
pub use estop::EStopClient;
pub use faults::{FaultLog, LinkFault};
pub use latest::Latest;
pub use link::{AiboLink, LinkConfig, LinkMode, LinkObservation};
pub use lockstep::{LockstepClient, ResetReport};
pub use reader::{CameraReader, Reader, WorldStateReader};
pub use sender::{CommandKind, CommandSender, SyncCommandSender};
pub use timeouts::{ESTOP_FADE_OUT, LinkTimeouts, seconds};
