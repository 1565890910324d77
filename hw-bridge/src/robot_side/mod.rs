//! The robot side of the TekkotsuMon servers, for a fake Aibo backed by a simulator: the same
//! bytes, ports and server behaviour a stock Tekkotsu robot shows to a client (aibo-ers7.md §2,
//! §7), plus the lockstep extension.
//!
//! ```text
//!   controller 10020 ── !select toggles servers (labels of Tekkotsu 4.0 or 5.x), !set settings
//!   e-stop     10053 ── boots engaged; start / stop / refresh → on / off
//!   walk       10050 ─┐ records update the commanded walk and head and are counted;
//!   head       10052 ─┘ applied to the body before each step (walk zeroed while the e-stop is
//!                       engaged, after 3 s without a walk record, and — 5.x — on disconnect)
//!   world state 10031 ◀─ newest record (every 32 ms of simulated time, or one per step)
//!   camera      10011 ◀─ newest frame (TCP only; grey or colour raw)
//!   lockstep    10090 ── STEP: wait for the announced records, step, reply with truth;
//!                       RSET: restart the body's episode; ZNTH: the body's zenith view
//!   body: RobotBody (the simulator) — stepped by a real-time loop or by STEP requests
//! ```
//!
//! Each server is one named thread (`fake-aibo-…`) serving one client at a time; while a client
//! is connected the port stops listening, as on the robot. Outgoing streams go through
//! single-slot queues holding the newest frame or record.

mod body;
mod fake_aibo;
mod servers;
mod state;

pub use body::{BodyError, BodyFrame, GrayImage, RgbImage, RobotBody};
pub use fake_aibo::{CameraFault, FakeAibo, FakeAiboConfig, FakeMode, HeadMotion, TekkotsuVersion};
