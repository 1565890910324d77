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
//!
//! Episodes and the zenith view (offered when the `HELO` reply's flags say so; version 1 is
//! unchanged, a fake robot without them never sets the bits):
//!
//! ```text
//!   client → fake robot
//!     "RSET" u64 seed, u32 experiment, u64 walk records written, u64 head records written
//!                                                                           32 bytes
//!     "ZNTH"                                                                 4 bytes
//!   fake robot → client
//!     "HELO" flags: bit 1 = RSET offered, bit 2 = ZNTH offered
//!     "RSET" u64 seed, u32 experiment, u64 walk records received, u64 head records received
//!            (the body restarted; steps done = 0)                          32 bytes
//!     "ZNTH" u64 steps done, u32 width, u32 height, width·height·3 bytes of sRGB (R, G, B,
//!            row-major, top row first)                         20 + width·height·3 bytes
//!     "DENY" LoadSave message (this request cannot be served; the session goes on)
//! ```

use super::cursor::{Cursor, Fail, finish, put_loadsave};
use super::loadsave::check_loadsave_len;
use super::{Decode, Decoded, Encode};
use crate::error::{DecodeError, EncodeError, excerpt};
use crate::limits::{
    MAX_LOADSAVE_STRING_BYTES, MAX_ZENITH_HEIGHT, MAX_ZENITH_IMAGE_BYTES, MAX_ZENITH_WIDTH,
};

/// The lockstep protocol version this crate speaks.
pub const LOCKSTEP_PROTOCOL_VERSION: u32 = 1;

const FLAG_LINEAR: u32 = 1;
const FLAG_TRUTH: u32 = 2;
const FLAG_IMAGE: u32 = 4;
/// `HELO` reply flag: the fake robot serves `RSET`.
const FLAG_OFFERS_RESET: u32 = 2;
/// `HELO` reply flag: the fake robot serves `ZNTH`.
const FLAG_OFFERS_ZENITH: u32 = 4;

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
    /// Restart the body for a new episode: the same world, seeded from (`seed`, `experiment`),
    /// simulated time and the step count from 0. The fake robot first waits for the announced
    /// records and drops any it has not applied (they were meant for the episode that ends).
    /// Repeating it (after a lost reply) restarts the same episode again: it is idempotent
    /// while no step comes between.
    Reset {
        /// The run's seed.
        seed: u64,
        /// The experiment's index within the run.
        experiment: u32,
        /// Walk records the client has written since it started.
        walk_records: u64,
        /// Head records the client has written since it started.
        head_records: u64,
    },
    /// The zenith camera's frame of the body as it is now (after the last step).
    Zenith,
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

/// The zenith camera's frame of the live body (the answer to [`LockstepRequest::Zenith`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ZenithImage {
    /// Steps done when it was rendered (the frame shows the pose of that step's observation).
    pub steps_done: u64,
    /// Width in pixels (at most [`MAX_ZENITH_WIDTH`]).
    pub width: u32,
    /// Height in pixels (at most [`MAX_ZENITH_HEIGHT`]).
    pub height: u32,
    /// `width × height × 3` bytes of 8-bit sRGB, R G B, row-major from the top row.
    pub rgb: Vec<u8>,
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
        /// Whether it serves [`LockstepRequest::Reset`] (flag bit 1).
        offers_reset: bool,
        /// Whether it serves [`LockstepRequest::Zenith`] (flag bit 2).
        offers_zenith: bool,
    },
    /// Answer to [`LockstepRequest::Step`].
    Step(StepReport),
    /// Answer to [`LockstepRequest::Reset`]: the body restarted the episode of (`seed`,
    /// `experiment`); no step is done yet.
    Reset {
        /// The seed it restarted with.
        seed: u64,
        /// The experiment index it restarted with.
        experiment: u32,
        /// Walk records received so far (fewer than announced when some were lost with a
        /// connection: the client takes this count; none of them applies to the new episode).
        walk_records: u64,
        /// Head records received so far.
        head_records: u64,
    },
    /// Answer to [`LockstepRequest::Zenith`].
    Zenith(ZenithImage),
    /// The request cannot be served (a body without a renderer asked for its zenith view, one
    /// that cannot restart asked to reset); the session goes on.
    Denied(String),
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
    const MAX_RECORD_BYTES: usize = 32;

    fn decode(bytes: &[u8]) -> Result<Decoded<Self>, DecodeError> {
        let mut cur = Cursor::new(bytes, Self::RECORD);
        finish((|| {
            let request = match tag(
                &mut cur,
                "\"HELO\", \"STEP\", \"RSET\" or \"ZNTH\"",
                &[b"HELO", b"STEP", b"RSET", b"ZNTH"],
            )? {
                0 => LockstepRequest::Hello {
                    version: cur.u32()?,
                },
                1 => LockstepRequest::Step {
                    steps: cur.u64()?,
                    walk_records: cur.u64()?,
                    head_records: cur.u64()?,
                },
                2 => LockstepRequest::Reset {
                    seed: cur.u64()?,
                    experiment: cur.u32()?,
                    walk_records: cur.u64()?,
                    head_records: cur.u64()?,
                },
                _ => LockstepRequest::Zenith,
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
            LockstepRequest::Reset {
                seed,
                experiment,
                walk_records,
                head_records,
            } => {
                out.extend_from_slice(b"RSET");
                out.extend_from_slice(&seed.to_le_bytes());
                out.extend_from_slice(&experiment.to_le_bytes());
                out.extend_from_slice(&walk_records.to_le_bytes());
                out.extend_from_slice(&head_records.to_le_bytes());
            }
            LockstepRequest::Zenith => out.extend_from_slice(b"ZNTH"),
        }
        Ok(())
    }
}

fn flag(flags: u32, bit: u32) -> bool {
    flags & bit != 0
}

impl Decode for LockstepReply {
    const RECORD: &'static str = "lockstep reply";
    const MAX_RECORD_BYTES: usize = {
        let message = 4 + 4 + MAX_LOADSAVE_STRING_BYTES + 1;
        let zenith = 20 + MAX_ZENITH_IMAGE_BYTES;
        if message > zenith { message } else { zenith }
    };

    fn decode(bytes: &[u8]) -> Result<Decoded<Self>, DecodeError> {
        let mut cur = Cursor::new(bytes, Self::RECORD);
        finish((|| {
            let reply = match tag(
                &mut cur,
                "\"HELO\", \"STEP\", \"RSET\", \"ZNTH\", \"DENY\" or \"FAIL\"",
                &[b"HELO", b"STEP", b"FAIL", b"RSET", b"ZNTH", b"DENY"],
            )? {
                0 => {
                    let version = cur.u32()?;
                    let flags = cur.u32()?;
                    LockstepReply::Hello {
                        version,
                        linear_luminance: flag(flags, FLAG_LINEAR),
                        offers_reset: flag(flags, FLAG_OFFERS_RESET),
                        offers_zenith: flag(flags, FLAG_OFFERS_ZENITH),
                    }
                }
                3 => LockstepReply::Reset {
                    seed: cur.u64()?,
                    experiment: cur.u32()?,
                    walk_records: cur.u64()?,
                    head_records: cur.u64()?,
                },
                4 => LockstepReply::Zenith(zenith_image(&mut cur)?),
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
                2 => LockstepReply::Failed(message(&mut cur)?),
                _ => LockstepReply::Denied(message(&mut cur)?),
            };
            Ok((reply, cur.pos()))
        })())
    }
}

/// The LoadSave message of a `FAIL` or `DENY` reply (UTF-8, within the LoadSave limit).
fn message(cur: &mut Cursor<'_>) -> Result<String, Fail> {
    let text = cur.loadsave(
        "message",
        MAX_LOADSAVE_STRING_BYTES,
        "MAX_LOADSAVE_STRING_BYTES",
    )?;
    let text = std::str::from_utf8(text)
        .map_err(|e| cur.invalid(8 + e.valid_up_to(), "message", "not UTF-8".into()))?;
    Ok(text.to_owned())
}

/// The body of a `ZNTH` reply: the size is checked against the named limits before the pixels
/// are asked for (or allocated).
fn zenith_image(cur: &mut Cursor<'_>) -> Result<ZenithImage, Fail> {
    let steps_done = cur.u64()?;
    let mut side = |field: &'static str, limit: u32, limit_name: &'static str| {
        let at = cur.pos();
        let v = cur.u32()?;
        if v == 0 {
            return Err(cur.invalid(at, field, "a zenith frame has no pixels".into()));
        }
        if v > limit {
            return Err(cur.too_large(at, field, v.into(), limit_name, limit.into()));
        }
        Ok(v)
    };
    let width = side("width", MAX_ZENITH_WIDTH, "MAX_ZENITH_WIDTH")?;
    let height = side("height", MAX_ZENITH_HEIGHT, "MAX_ZENITH_HEIGHT")?;
    let n = width as usize * height as usize * 3;
    let rgb = cur.take(n)?.to_vec();
    Ok(ZenithImage {
        steps_done,
        width,
        height,
        rgb,
    })
}

impl ZenithImage {
    /// Checks the frame against the named limits and its own size (what the encoder refuses).
    pub fn check(&self) -> Result<(), EncodeError> {
        if self.width > MAX_ZENITH_WIDTH || self.height > MAX_ZENITH_HEIGHT {
            return Err(EncodeError::TooLarge {
                what: "zenith frame",
                size: self.rgb.len(),
                limit_name: "MAX_ZENITH_WIDTH × MAX_ZENITH_HEIGHT",
                limit: MAX_ZENITH_IMAGE_BYTES,
            });
        }
        if self.width == 0 || self.height == 0 {
            return Err(EncodeError::Inconsistent {
                what: "zenith frame",
                reason: format!("{}×{} has no pixels", self.width, self.height),
            });
        }
        let expected = self.width as usize * self.height as usize * 3;
        if self.rgb.len() != expected {
            return Err(EncodeError::Inconsistent {
                what: "zenith frame",
                reason: format!(
                    "{} bytes for {}×{} sRGB pixels (expected {expected})",
                    self.rgb.len(),
                    self.width,
                    self.height
                ),
            });
        }
        Ok(())
    }
}

impl Encode for LockstepReply {
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        match self {
            LockstepReply::Hello {
                version,
                linear_luminance,
                offers_reset,
                offers_zenith,
            } => {
                out.extend_from_slice(b"HELO");
                out.extend_from_slice(&version.to_le_bytes());
                let mut flags = 0;
                for (on, bit) in [
                    (*linear_luminance, FLAG_LINEAR),
                    (*offers_reset, FLAG_OFFERS_RESET),
                    (*offers_zenith, FLAG_OFFERS_ZENITH),
                ] {
                    if on {
                        flags |= bit;
                    }
                }
                out.extend_from_slice(&flags.to_le_bytes());
            }
            LockstepReply::Reset {
                seed,
                experiment,
                walk_records,
                head_records,
            } => {
                out.extend_from_slice(b"RSET");
                out.extend_from_slice(&seed.to_le_bytes());
                out.extend_from_slice(&experiment.to_le_bytes());
                out.extend_from_slice(&walk_records.to_le_bytes());
                out.extend_from_slice(&head_records.to_le_bytes());
            }
            LockstepReply::Zenith(image) => {
                image.check()?;
                out.extend_from_slice(b"ZNTH");
                out.extend_from_slice(&image.steps_done.to_le_bytes());
                out.extend_from_slice(&image.width.to_le_bytes());
                out.extend_from_slice(&image.height.to_le_bytes());
                out.extend_from_slice(&image.rgb);
            }
            LockstepReply::Denied(message) => {
                check_loadsave_len("lockstep refusal message", message.len())?;
                out.extend_from_slice(b"DENY");
                put_loadsave(out, message.as_bytes());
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
    fn episode_and_zenith_records_have_their_documented_sizes() {
        let reset = LockstepRequest::Reset {
            seed: 7,
            experiment: 3,
            walk_records: 6,
            head_records: 3,
        };
        let bytes = reset.to_bytes().unwrap();
        assert_eq!(bytes.len(), 32);
        assert_eq!(&bytes[..4], b"RSET");
        assert_eq!(
            LockstepRequest::decode_complete(&bytes).unwrap(),
            (reset, 32)
        );
        let zenith = LockstepRequest::Zenith.to_bytes().unwrap();
        assert_eq!(zenith, b"ZNTH");
        let reply = LockstepReply::Reset {
            seed: 7,
            experiment: 3,
            walk_records: 6,
            head_records: 3,
        };
        assert_eq!(reply.to_bytes().unwrap().len(), 32);
        let image = ZenithImage {
            steps_done: 2,
            width: 4,
            height: 3,
            rgb: (0..36).collect(),
        };
        let bytes = LockstepReply::Zenith(image.clone()).to_bytes().unwrap();
        assert_eq!(bytes.len(), 20 + 36);
        assert_eq!(
            LockstepReply::decode_complete(&bytes).unwrap().0,
            LockstepReply::Zenith(image)
        );
        let hello = LockstepReply::Hello {
            version: 1,
            linear_luminance: true,
            offers_reset: true,
            offers_zenith: true,
        };
        let bytes = hello.to_bytes().unwrap();
        assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()), 7);
    }

    #[test]
    fn the_reset_request_has_the_bytes_protocol_md_shows() {
        let bytes = LockstepRequest::Reset {
            seed: 11,
            experiment: 2,
            walk_records: 6,
            head_records: 3,
        }
        .to_bytes()
        .unwrap();
        let mut expected = b"RSET".to_vec();
        expected.extend_from_slice(&[11, 0, 0, 0, 0, 0, 0, 0, 2, 0, 0, 0]);
        expected.extend_from_slice(&[6, 0, 0, 0, 0, 0, 0, 0, 3, 0, 0, 0, 0, 0, 0, 0]);
        assert_eq!(bytes, expected);
    }

    #[test]
    fn a_zenith_reply_announcing_too_many_pixels_is_refused_before_its_pixels() {
        for (w, h, field) in [
            (MAX_ZENITH_WIDTH + 1, 360, "width"),
            (480, MAX_ZENITH_HEIGHT + 1, "height"),
        ] {
            let mut bytes = b"ZNTH".to_vec();
            bytes.extend_from_slice(&0u64.to_le_bytes());
            bytes.extend_from_slice(&w.to_le_bytes());
            bytes.extend_from_slice(&h.to_le_bytes());
            match LockstepReply::decode(&bytes) {
                Err(DecodeError::TooLarge { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{other:?}"),
            }
        }
        let image = ZenithImage {
            steps_done: 0,
            width: MAX_ZENITH_WIDTH + 1,
            height: 1,
            rgb: vec![0; (MAX_ZENITH_WIDTH as usize + 1) * 3],
        };
        assert!(matches!(
            LockstepReply::Zenith(image).to_bytes(),
            Err(EncodeError::TooLarge { .. })
        ));
        let short = ZenithImage {
            steps_done: 0,
            width: 2,
            height: 2,
            rgb: vec![0; 11],
        };
        assert!(matches!(
            LockstepReply::Zenith(short).to_bytes(),
            Err(EncodeError::Inconsistent { .. })
        ));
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
