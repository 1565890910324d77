//! Errors of the PC side.

use std::net::SocketAddr;
use std::time::Duration;

use crate::error::{DecodeError, EncodeError};

/// Why the link to the robot failed. Clonable, so one failure can be handed to every caller
/// that waits on the broken server.
#[derive(Debug, Clone, thiserror::Error)]
pub enum LinkError {
    /// A server could not be reached (or reached again) before the deadline.
    #[error(
        "{server} server at {addr}: not reachable within {} ({attempts} attempts); last error: {last}",
        secs(.deadline)
    )]
    Unreachable {
        /// The server.
        server: &'static str,
        /// Its address.
        addr: SocketAddr,
        /// The deadline that passed (the reconnection deadline, counted from the loss or the
        /// first attempt).
        deadline: Duration,
        /// Connection attempts made.
        attempts: u32,
        /// The last error seen.
        last: String,
    },
    /// Reading or writing failed.
    #[error("{server} server: {what}: {message}")]
    Io {
        /// The server.
        server: &'static str,
        /// What was being done.
        what: &'static str,
        /// The I/O error, in words.
        message: String,
    },
    /// The robot sent bytes that are not the protocol.
    #[error("{server} server: {error}")]
    Protocol {
        /// The server.
        server: &'static str,
        /// What was wrong.
        error: DecodeError,
    },
    /// A value could not be encoded.
    #[error(transparent)]
    Encode(#[from] EncodeError),
    /// An answer did not come in time.
    #[error("{server} server: no {what} within {}", secs(.waited))]
    Timeout {
        /// The server.
        server: &'static str,
        /// What was awaited.
        what: &'static str,
        /// How long.
        waited: Duration,
    },
    /// The e-stop could not be released.
    #[error("e-stop: {0}")]
    EStop(String),
    /// The lockstep extension failed or is not offered.
    #[error("lockstep: {0}")]
    Lockstep(String),
    /// The address could not be resolved.
    #[error("cannot resolve {host}: {message}")]
    Resolve {
        /// The host name.
        host: String,
        /// Why.
        message: String,
    },
    /// The link was shut down.
    #[error("the link is shut down")]
    ShutDown,
}

/// A duration for messages, rounded: `15.0 s`.
fn secs(d: impl std::borrow::Borrow<Duration>) -> String {
    super::timeouts::seconds(*d.borrow())
}

impl LinkError {
    pub(crate) fn io(server: &'static str, what: &'static str, err: &std::io::Error) -> Self {
        LinkError::Io {
            server,
            what,
            message: err.to_string(),
        }
    }
}
