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
use crate::codec::{Encode, LOCKSTEP_PROTOCOL_VERSION, LockstepReply, LockstepRequest, StepReport};
use crate::stream::{StreamDecoder, StreamError};

/// A lockstep session with the fake robot.
pub struct LockstepClient {
    endpoint: Endpoint,
    timeouts: LinkTimeouts,
    faults: FaultLog,
    conn: Option<TcpStream>,
    decoder: StreamDecoder<LockstepReply>,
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
            LockstepReply::Hello { version, .. } if version == LOCKSTEP_PROTOCOL_VERSION => Ok(()),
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
        }
        .to_bytes()?;
        let mut lost_at: Option<Instant> = None;
        loop {
            if self.conn.is_none() {
                self.reconnect(lost_at.unwrap_or_else(Instant::now))?;
            }
            let written = match self.conn.as_mut() {
                Some(stream) => stream
                    .write_all(&request)
                    .map_err(|e| LinkError::io("lockstep", "writing STEP", &e)),
                None => continue,
            };
            let result = written.and_then(|()| self.read_reply());
            match result {
                Ok(LockstepReply::Step(report)) => return Ok(report),
                Ok(other) => {
                    return Err(LinkError::Lockstep(format!(
                        "expected a STEP reply, got {other:?}"
                    )));
                }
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
