//! The client of the lockstep extension (the fake robot only; see `codec/lockstep.rs`).
//!
//! Requests are idempotent (they name the total number of steps wanted), so after a dropped
//! connection the same request is simply sent again on a new one.

use std::io::Write;
use std::net::TcpStream;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use super::connect::{Endpoint, connect_with_backoff};
use super::error::LinkError;
use super::faults::FaultLog;
use super::timeouts::LinkTimeouts;
use crate::codec::{
    Encode, LOCKSTEP_PROTOCOL_VERSION, LockstepReply, LockstepRequest, StepReport, ZenithImage,
};
use crate::stream::{StreamDecoder, StreamError};

/// A lockstep session with the fake robot.
pub struct LockstepClient {
    endpoint: Endpoint,
    timeouts: LinkTimeouts,
    faults: FaultLog,
    conn: Option<TcpStream>,
    decoder: StreamDecoder<LockstepReply>,
    /// What the fake robot's `HELO` said it serves: `RSET`, `ZNTH`.
    offers_reset: bool,
    offers_zenith: bool,
}

/// The counts a reset reply reports: the records the fake robot had received when it
/// restarted the episode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ResetReport {
    /// Walk records received.
    pub walk_records: u64,
    /// Head records received.
    pub head_records: u64,
}

impl LockstepClient {
    /// Connects and exchanges `HELO`. A robot that does not listen on the lockstep port is not
    /// the fake robot: the error says so.
    pub fn connect(
        endpoint: Endpoint,
        timeouts: LinkTimeouts,
        faults: FaultLog,
    ) -> Result<Self, LinkError> {
        let mut client = Self {
            endpoint,
            timeouts,
            faults,
            conn: None,
            decoder: StreamDecoder::new(),
            offers_reset: false,
            offers_zenith: false,
        };
        client.reconnect(Instant::now()).map_err(|err| match err {
            LinkError::Unreachable { addr, .. } => LinkError::Lockstep(format!(
                "nothing listens on {addr}: the lockstep extension is offered only by `aibo-nav fake-aibo --lockstep` (a real Aibo runs free)"
            )),
            other => other,
        })?;
        Ok(client)
    }

    /// One connection attempt (no backoff): `Ok(None)` when nothing listens on the lockstep port
    /// (a real Aibo), the session when the fake robot answers `HELO`.
    pub fn try_connect(
        endpoint: Endpoint,
        timeouts: LinkTimeouts,
        faults: FaultLog,
    ) -> Result<Option<Self>, LinkError> {
        let Ok(stream) = TcpStream::connect_timeout(&endpoint.addr, timeouts.connect_timeout)
        else {
            return Ok(None);
        };
        super::connect::prepare(&stream, &timeouts)
            .map_err(|e| LinkError::io("lockstep", "setting socket options", &e))?;
        let mut client = Self {
            endpoint,
            timeouts,
            faults,
            conn: None,
            decoder: StreamDecoder::new(),
            offers_reset: false,
            offers_zenith: false,
        };
        client.hello(stream)?;
        Ok(Some(client))
    }

    fn reconnect(&mut self, lost_at: Instant) -> Result<(), LinkError> {
        self.conn = None;
        self.decoder.reset();
        // The session is driven from one thread, which waits here itself: nothing else can ask
        // the backoff to stop early.
        let never = AtomicBool::new(false);
        let stream = connect_with_backoff(&self.endpoint, &self.timeouts, None, lost_at, &never)?;
        self.hello(stream)
    }

    /// Exchanges `HELO` on a fresh connection and keeps it.
    fn hello(&mut self, mut stream: TcpStream) -> Result<(), LinkError> {
        self.decoder.reset();
        let hello = LockstepRequest::Hello {
            version: LOCKSTEP_PROTOCOL_VERSION,
        }
        .to_bytes()?;
        stream
            .write_all(&hello)
            .map_err(|e| LinkError::io("lockstep", "writing HELO", &e))?;
        self.conn = Some(stream);
        match self.read_reply()? {
            // The HELO flags' linear-luminance bit is not needed: every step reply carries it.
            LockstepReply::Hello {
                version,
                offers_reset,
                offers_zenith,
                ..
            } if version == LOCKSTEP_PROTOCOL_VERSION => {
                self.offers_reset = offers_reset;
                self.offers_zenith = offers_zenith;
                Ok(())
            }
            LockstepReply::Hello { version, .. } => Err(LinkError::Lockstep(format!(
                "the fake robot speaks lockstep version {version}, this client {LOCKSTEP_PROTOCOL_VERSION}"
            ))),
            other => Err(LinkError::Lockstep(format!("expected HELO, got {other:?}"))),
        }
    }

    fn read_reply(&mut self) -> Result<LockstepReply, LinkError> {
        let deadline = Instant::now() + self.timeouts.reply_timeout;
        let Some(stream) = self.conn.as_mut() else {
            return Err(LinkError::Io {
                server: "lockstep",
                what: "reading a reply",
                message: "not connected".into(),
            });
        };
        loop {
            match self.decoder.read_record(stream) {
                Ok(LockstepReply::Failed(message)) => {
                    return Err(LinkError::Lockstep(format!(
                        "the fake robot's simulation failed: {message}"
                    )));
                }
                Ok(reply) => return Ok(reply),
                Err(e) if e.is_timeout() => {
                    if Instant::now() > deadline {
                        return Err(LinkError::Timeout {
                            server: "lockstep",
                            what: "reply",
                            waited: self.timeouts.reply_timeout,
                        });
                    }
                }
                Err(StreamError::Decode(error)) => {
                    return Err(LinkError::Protocol {
                        server: "lockstep",
                        error,
                    });
                }
                Err(e) => {
                    return Err(LinkError::Io {
                        server: "lockstep",
                        what: "reading a reply",
                        message: e.to_string(),
                    });
                }
            }
        }
    }

    /// Whether the fake robot serves [`reset`](Self::reset) (its `HELO` said so).
    pub fn offers_reset(&self) -> bool {
        self.offers_reset
    }

    /// Whether the fake robot serves [`zenith`](Self::zenith) (its `HELO` said so).
    pub fn offers_zenith(&self) -> bool {
        self.offers_zenith
    }

    /// Asks for `steps` steps done, once `walk_records` and `head_records` have been applied.
    /// Retries on a new connection when the connection drops (until the reconnection deadline).
    pub fn step(
        &mut self,
        steps: u64,
        walk_records: u64,
        head_records: u64,
    ) -> Result<StepReport, LinkError> {
        let request = LockstepRequest::Step {
            steps,
            walk_records,
            head_records,
        };
        match self.exchange(request, "STEP")? {
            LockstepReply::Step(report) => Ok(report),
            other => Err(LinkError::Lockstep(format!(
                "expected a STEP reply, got {}",
                brief(&other)
            ))),
        }
    }

    /// Restarts the fake robot's episode for (`seed`, `experiment`) once the announced records
    /// have arrived (the commands not yet applied are dropped with the old episode); the next
    /// step is that episode's frame 0 (ask for step 1). Repeated on a new connection when the
    /// connection drops (a reset served twice is the same reset).
    pub fn reset(
        &mut self,
        seed: u64,
        experiment: u32,
        walk_records: u64,
        head_records: u64,
    ) -> Result<ResetReport, LinkError> {
        if !self.offers_reset {
            return Err(LinkError::Lockstep(
                "this fake robot does not offer the lockstep reset (RSET): it is older than this client, or its body cannot restart".into(),
            ));
        }
        let request = LockstepRequest::Reset {
            seed,
            experiment,
            walk_records,
            head_records,
        };
        match self.exchange(request, "RSET")? {
            LockstepReply::Reset {
                seed: s,
                experiment: e,
                walk_records,
                head_records,
            } if (s, e) == (seed, experiment) => Ok(ResetReport {
                walk_records,
                head_records,
            }),
            other => Err(LinkError::Lockstep(format!(
                "expected the RSET reply for seed {seed}, experiment {experiment}, got {}",
                brief(&other)
            ))),
        }
    }

    /// The zenith camera's frame of the fake robot's body now (after the last step).
    pub fn zenith(&mut self) -> Result<ZenithImage, LinkError> {
        if !self.offers_zenith {
            return Err(LinkError::Lockstep(
                "this fake robot does not offer its zenith view (ZNTH): it renders nothing (--no-render) or is older than this client".into(),
            ));
        }
        match self.exchange(LockstepRequest::Zenith, "ZNTH")? {
            LockstepReply::Zenith(image) => Ok(image),
            other => Err(LinkError::Lockstep(format!(
                "expected a ZNTH reply, got {}",
                brief(&other)
            ))),
        }
    }

    /// Sends `request` and reads its reply, on a new connection when the connection drops
    /// (until the reconnection deadline). A `DENY` reply is an error naming the request.
    fn exchange(
        &mut self,
        request: LockstepRequest,
        what: &'static str,
    ) -> Result<LockstepReply, LinkError> {
        let request = request.to_bytes()?;
        let mut lost_at: Option<Instant> = None;
        loop {
            if self.conn.is_none() {
                self.reconnect(lost_at.unwrap_or_else(Instant::now))?;
            }
            let written = match self.conn.as_mut() {
                Some(stream) => stream
                    .write_all(&request)
                    .map_err(|e| LinkError::io("lockstep", "writing a request", &e)),
                None => continue,
            };
            let result = written.and_then(|()| self.read_reply());
            match result {
                Ok(LockstepReply::Denied(message)) => {
                    return Err(LinkError::Lockstep(format!(
                        "the fake robot refused {what}: {message}"
                    )));
                }
                Ok(reply) => return Ok(reply),
                Err(err @ (LinkError::Io { .. } | LinkError::Timeout { .. })) => {
                    self.faults
                        .push("lockstep", format!("{err}; reconnecting and asking again"));
                    self.conn = None;
                    let first_loss = *lost_at.get_or_insert_with(Instant::now);
                    if first_loss.elapsed() > self.timeouts.reconnect_deadline {
                        return Err(err);
                    }
                }
                Err(err) => return Err(err),
            }
        }
    }
}

/// A reply in a few words (a zenith frame's pixels are not printed).
fn brief(reply: &LockstepReply) -> String {
    match reply {
        LockstepReply::Zenith(image) => format!(
            "a ZNTH reply ({}×{} at step {})",
            image.width, image.height, image.steps_done
        ),
        other => format!("{other:?}"),
    }
}
