//! The lockstep extension: a small binary protocol that only the fake robot (`aibo-nav fake-aibo
//! --lockstep`) offers, on its own port (default 10090). A real Aibo never listens there.
//!
//! The client advances the simulation one camera frame at a time. Walk and head records travel on
//! their own sockets and could arrive after the step request, so each request carries how many
//! records of each the client has written so far; the fake robot applies that many before it
//! steps. A request names the total number of steps the client wants done, so sending it again
//! (after a reconnection) resends the last frame instead of stepping twice. The reply names the
//! camera frame and world-state record the step produced (the client waits for exactly those on
//! their sockets) and carries the ground truth. All little-endian.
//!
//! ```text
//!   client → fake robot
//!     "HELO" u32 version                                                    8 bytes
//!     "STEP" u64 steps wanted (done + 1: step one frame; = done: resend the last one),
//!            u64 walk records written, u64 head records written            28 bytes
//!   fake robot → client
//!     "HELO" u32 version, u32 flags                                        12 bytes
//!     "STEP" u32 status (0 stepped, 1 resent, 2 records missing, 3 out of order),
//!            u64 steps done, u32 camera frame, u32 world-state frame, u32 timestamp ms,
//!            f64 x_m, f64 y_m, f64 yaw_rad, u32 in_contact, u32 contact_onsets,
//!            u64 walk records applied, u64 head records applied, u32 flags  80 bytes
//!     "FAIL" LoadSave message (the simulation failed; the session is over)
//!   flags: bit 0 = camera frames are linear luminance (no gamma conversion), bit 1 = ground
//!          truth present, bit 2 = a camera frame was sent (a body without a renderer sends
//!          none; the client then waits for the world-state record only)
//! ```

use super::cursor::{Cursor, Fail, finish, put_loadsave};
use super::loadsave::check_loadsave_len;
use super::{Decode, Decoded, Encode};
use crate::error::{DecodeError, EncodeError, excerpt};
use crate::limits::MAX_LOADSAVE_STRING_BYTES;

/// The lockstep protocol version this crate speaks.
pub const LOCKSTEP_PROTOCOL_VERSION: u32 = 1;

const FLAG_LINEAR: u32 = 1;
const FLAG_TRUTH: u32 = 2;
const FLAG_IMAGE: u32 = 4;

/// A request from the client.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LockstepRequest {
    /// Opens the session and checks the version.
    Hello {
        /// The client's protocol version.
        version: u32,
    },
    /// Advance one frame (or resend the last), once the given records have been applied.
    Step {
        /// Steps the client wants done once this request is served: one more than the fake
        /// robot has done steps it, equal resends the last frame and world state.
        steps: u64,
        /// Walk records the client has written on the walk socket since it started.
        walk_records: u64,
        /// Head records the client has written on the head socket since it started.
        head_records: u64,
    },
}

/// What a step request led to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepStatus {
    /// 0: the simulation advanced one frame.
    Stepped,
    /// 1: the last frame and world state were sent again.
    Resent,
    /// 2: the announced records had not all arrived within the fake robot's wait; nothing was
    /// stepped. The reply's applied counts say how many did.
    RecordsMissing,
    /// 3: the steps asked for are neither the next one nor the last one (or a resend came
    /// before the first step); nothing was done. `steps_done` says where the fake robot is.
    OutOfOrder,
}

impl StepStatus {
    fn wire(self) -> u32 {
        match self {
            StepStatus::Stepped => 0,
            StepStatus::Resent => 1,
            StepStatus::RecordsMissing => 2,
            StepStatus::OutOfOrder => 3,
        }
    }
}

/// Ground truth of one step: the body's pose on the plot and its contacts. The fake robot's
/// body produces it, the step reply carries it, the link hands it out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Truth {
    /// Body x in the world frame (m).
    pub x_m: f64,
    /// Body y (m).
    pub y_m: f64,
    /// Yaw, counter-clockwise from +x (rad).
    pub yaw_rad: f64,
    /// Whether the body touches an obstacle.
    pub in_contact: bool,
    /// Contact onsets since the episode began.
    pub contact_onsets: u32,
}

/// The fake robot's answer to a step request.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// What happened.
    pub status: StepStatus,
    /// Steps the fake robot has done (camera frames produced) after serving the request.
    pub steps_done: u64,
    /// The camera frame number the step produced (or resent).
    pub camera_frame: u32,
    /// The frame number of the world-state record sent with it.
    pub world_state_frame: u32,
    /// The robot clock at that frame (ms).
    pub timestamp_ms: u32,
    /// Ground truth, where the body knows it (flag bit 1; without it the pose and contact
    /// fields go out as zeros and are ignored when read).
    pub truth: Option<Truth>,
    /// Whether the camera frames are linear luminance (no gamma conversion wanted).
    pub linear_luminance: bool,
    /// Whether a camera frame was sent for this step.
    pub has_image: bool,
    /// Walk records the fake robot has applied so far.
    pub walk_records_applied: u64,
    /// Head records the fake robot has applied so far.
    pub head_records_applied: u64,
}

/// A reply from the fake robot.
#[derive(Debug, Clone, PartialEq)]
pub enum LockstepReply {
    /// Answer to [`LockstepRequest::Hello`].
    Hello {
        /// The fake robot's protocol version.
        version: u32,
        /// Whether camera frames are linear luminance.
        linear_luminance: bool,
    },
    /// Answer to [`LockstepRequest::Step`].
    Step(StepReport),
    /// The simulation failed; the message says why.
    Failed(String),
}

fn tag(cur: &mut Cursor<'_>, expected: &'static str, options: &[&[u8; 4]]) -> Result<usize, Fail> {
    let got = cur.take(4)?;
    match options.iter().position(|o| o.as_slice() == got) {
        Some(i) => Ok(i),
        None => Err(Fail::Bad(DecodeError::BadMagic {
            record: cur.record(),
            offset: 0,
            expected,
            found: excerpt(got),
        })),
    }
}

impl Decode for LockstepRequest {
    const RECORD: &'static str = "lockstep request";
    const MAX_RECORD_BYTES: usize = 28;

    fn decode(bytes: &[u8]) -> Result<Decoded<Self>, DecodeError> {
        let mut cur = Cursor::new(bytes, Self::RECORD);
        finish((|| {
            let request = match tag(&mut cur, "\"HELO\" or \"STEP\"", &[b"HELO", b"STEP"])? {
                0 => LockstepRequest::Hello {
                    version: cur.u32()?,
                },
                _ => LockstepRequest::Step {
                    steps: cur.u64()?,
                    walk_records: cur.u64()?,
                    head_records: cur.u64()?,
                },
            };
            Ok((request, cur.pos()))
        })())
    }
}

impl Encode for LockstepRequest {
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        match *self {
            LockstepRequest::Hello { version } => {
                out.extend_from_slice(b"HELO");
                out.extend_from_slice(&version.to_le_bytes());
            }
            LockstepRequest::Step {
                steps,
                walk_records,
                head_records,
            } => {
                out.extend_from_slice(b"STEP");
                out.extend_from_slice(&steps.to_le_bytes());
                out.extend_from_slice(&walk_records.to_le_bytes());
                out.extend_from_slice(&head_records.to_le_bytes());
            }
        }
        Ok(())
    }
}

fn flag(flags: u32, bit: u32) -> bool {
    flags & bit != 0
}

impl Decode for LockstepReply {
    const RECORD: &'static str = "lockstep reply";
    const MAX_RECORD_BYTES: usize = 4 + 4 + MAX_LOADSAVE_STRING_BYTES + 1;

    fn decode(bytes: &[u8]) -> Result<Decoded<Self>, DecodeError> {
        let mut cur = Cursor::new(bytes, Self::RECORD);
        finish((|| {
            let reply = match tag(
                &mut cur,
                "\"HELO\", \"STEP\" or \"FAIL\"",
                &[b"HELO", b"STEP", b"FAIL"],
            )? {
                0 => {
                    let version = cur.u32()?;
                    let flags = cur.u32()?;
                    LockstepReply::Hello {
                        version,
                        linear_luminance: flag(flags, FLAG_LINEAR),
                    }
                }
                1 => {
                    let at = cur.pos();
                    let status = match cur.u32()? {
                        0 => StepStatus::Stepped,
                        1 => StepStatus::Resent,
                        2 => StepStatus::RecordsMissing,
                        3 => StepStatus::OutOfOrder,
                        other => return Err(cur.unknown(at, "status", other.to_string())),
                    };
                    let steps_done = cur.u64()?;
                    let camera_frame = cur.u32()?;
                    let world_state_frame = cur.u32()?;
                    let timestamp_ms = cur.u32()?;
                    let x_m = cur.f64()?;
                    let y_m = cur.f64()?;
                    let yaw_rad = cur.f64()?;
                    let at = cur.pos();
                    let in_contact = match cur.u32()? {
                        0 => false,
                        1 => true,
                        other => return Err(cur.unknown(at, "in_contact", other.to_string())),
                    };
                    let contact_onsets = cur.u32()?;
                    let walk_records_applied = cur.u64()?;
                    let head_records_applied = cur.u64()?;
                    let flags = cur.u32()?;
                    LockstepReply::Step(StepReport {
                        status,
                        steps_done,
                        camera_frame,
                        world_state_frame,
                        timestamp_ms,
                        truth: flag(flags, FLAG_TRUTH).then_some(Truth {
                            x_m,
                            y_m,
                            yaw_rad,
                            in_contact,
                            contact_onsets,
                        }),
                        linear_luminance: flag(flags, FLAG_LINEAR),
                        has_image: flag(flags, FLAG_IMAGE),
                        walk_records_applied,
                        head_records_applied,
                    })
                }
                _ => {
                    let text = cur.loadsave(
                        "message",
                        MAX_LOADSAVE_STRING_BYTES,
                        "MAX_LOADSAVE_STRING_BYTES",
                    )?;
                    let text = std::str::from_utf8(text).map_err(|e| {
                        cur.invalid(8 + e.valid_up_to(), "message", "not UTF-8".into())
                    })?;
                    LockstepReply::Failed(text.to_owned())
                }
            };
            Ok((reply, cur.pos()))
        })())
    }
}

impl Encode for LockstepReply {
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        match self {
            LockstepReply::Hello {
                version,
                linear_luminance,
            } => {
                out.extend_from_slice(b"HELO");
                out.extend_from_slice(&version.to_le_bytes());
                let flags = if *linear_luminance { FLAG_LINEAR } else { 0 };
                out.extend_from_slice(&flags.to_le_bytes());
            }
            LockstepReply::Step(r) => {
                out.extend_from_slice(b"STEP");
                out.extend_from_slice(&r.status.wire().to_le_bytes());
                out.extend_from_slice(&r.steps_done.to_le_bytes());
                for v in [r.camera_frame, r.world_state_frame, r.timestamp_ms] {
                    out.extend_from_slice(&v.to_le_bytes());
                }
                let t = r.truth.unwrap_or(Truth {
                    x_m: 0.0,
                    y_m: 0.0,
                    yaw_rad: 0.0,
                    in_contact: false,
                    contact_onsets: 0,
                });
                for v in [t.x_m, t.y_m, t.yaw_rad] {
                    out.extend_from_slice(&v.to_le_bytes());
                }
                out.extend_from_slice(&u32::from(t.in_contact).to_le_bytes());
                out.extend_from_slice(&t.contact_onsets.to_le_bytes());
                out.extend_from_slice(&r.walk_records_applied.to_le_bytes());
                out.extend_from_slice(&r.head_records_applied.to_le_bytes());
                let mut flags = 0;
                if r.linear_luminance {
                    flags |= FLAG_LINEAR;
                }
                if r.truth.is_some() {
                    flags |= FLAG_TRUTH;
                }
                if r.has_image {
                    flags |= FLAG_IMAGE;
                }
                out.extend_from_slice(&flags.to_le_bytes());
            }
            LockstepReply::Failed(message) => {
                check_loadsave_len("lockstep failure message", message.len())?;
                out.extend_from_slice(b"FAIL");
                put_loadsave(out, message.as_bytes());
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_have_their_documented_sizes() {
        let step = LockstepRequest::Step {
            steps: 1,
            walk_records: 3,
            head_records: 0,
        };
        assert_eq!(step.to_bytes().unwrap().len(), 28);
        let report = StepReport {
            status: StepStatus::Stepped,
            steps_done: 1,
            camera_frame: 1,
            world_state_frame: 1,
            timestamp_ms: 33,
            truth: Some(Truth {
                x_m: -1.2,
                y_m: 0.0,
                yaw_rad: 0.0,
                in_contact: false,
                contact_onsets: 0,
            }),
            linear_luminance: true,
            has_image: true,
            walk_records_applied: 3,
            head_records_applied: 0,
        };
        let bytes = LockstepReply::Step(report).to_bytes().unwrap();
        assert_eq!(bytes.len(), 80);
        assert_eq!(
            LockstepReply::decode_complete(&bytes).unwrap().0,
            LockstepReply::Step(report)
        );
    }

    #[test]
    fn a_report_without_truth_sends_zeros_and_reads_none_whatever_the_fields_hold() {
        let report = StepReport {
            status: StepStatus::Stepped,
            steps_done: 2,
            camera_frame: 1,
            world_state_frame: 4,
            timestamp_ms: 33,
            truth: None,
            linear_luminance: true,
            has_image: false,
            walk_records_applied: 0,
            head_records_applied: 0,
        };
        let mut bytes = LockstepReply::Step(report).to_bytes().unwrap();
        // status, steps, three frame fields: the pose starts at byte 4 + 4 + 8 + 12 = 28.
        assert!(bytes[28..28 + 32].iter().all(|&b| b == 0));
        assert_eq!(
            u32::from_le_bytes(bytes[76..80].try_into().unwrap()),
            FLAG_LINEAR
        );
        bytes[28..36].copy_from_slice(&1.5f64.to_le_bytes());
        assert_eq!(
            LockstepReply::decode_complete(&bytes).unwrap().0,
            LockstepReply::Step(report)
        );
    }
}
