//! # hw-bridge
//!
//! The PC side of Tekkotsu's stock TekkotsuMon servers for the Sony Aibo ERS-7, and the robot
//! side that a simulator-backed fake Aibo needs to speak the same protocol. See `PROTOCOL.md`
//! for what is spoken, what is assumed, and what only real hardware can confirm. This crate
//! knows nothing of `aibo-nav`.
//!
//! ```text
//!   PC (client)                                   robot (Tekkotsu, or the fake robot)
//!   Controller ── !set / !select ─────────────▶  10020  starts servers, sets the camera
//!   e-stop     ── start / stop / refresh ─────▶  10053  ◀── on / off pushes
//!   walk sender ─ 5-byte records, ≥ 1 Hz ─────▶  10050
//!   head sender ─ 5-byte records ─────────────▶  10052
//!   world-state reader ◀── 374-byte records ───  10031  (~31 Hz)
//!   camera reader      ◀── TekkotsuImage ──────  10011  (30 Hz)
//!   lockstep   ── STEP (record counts) ───────▶  10090  fake robot only ◀── frame, truth
//! ```
//!
//! - [`codec`]: every record, both directions, decoded incrementally with named limits
//!   ([`limits`]) checked before any allocation.
//! - [`StreamDecoder`]: bounded incremental decoding from a socket.
//! - [`client`]: connections with timeouts and reconnection, the reader and sender threads,
//!   and [`client::AiboLink`], the whole PC side.
//! - [`robot_side`]: the servers of a fake robot behind a [`robot_side::RobotBody`].
#![warn(missing_docs)]

pub mod client;
pub mod codec;
mod error;
pub mod limits;
mod ports;
pub mod robot_side;
mod stream;

pub use error::{DecodeError, EncodeError};
pub use ports::{PortError, Ports};
pub use stream::{StreamDecoder, StreamError};
