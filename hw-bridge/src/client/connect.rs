//! Connecting to one server with exponential backoff up to a deadline, starting the server
//! through the Controller while its port stays closed.

use std::io;
use std::net::{SocketAddr, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use super::controller::ServerStarter;
use super::error::LinkError;
use super::timeouts::LinkTimeouts;
use crate::codec::ServerKind;

/// One server to connect to.
#[derive(Debug, Clone)]
pub struct Endpoint {
    /// Its name in messages (`"camera"`, …).
    pub server: &'static str,
    /// Its address.
    pub addr: SocketAddr,
    /// The server to start through the Controller while the port refuses (`None`: nothing to
    /// start, e.g. the Controller itself or the lockstep port).
    pub kind: Option<ServerKind>,
}

/// Applies the link's socket options: no Nagle delay, the poll-interval read timeout, the write
/// timeout.
pub(crate) fn prepare(stream: &TcpStream, timeouts: &LinkTimeouts) -> io::Result<()> {
    stream.set_nodelay(true)?;
    stream.set_read_timeout(Some(timeouts.poll_interval.max(Duration::from_millis(1))))?;
    stream.set_write_timeout(Some(timeouts.write_timeout.max(Duration::from_millis(1))))?;
    Ok(())
}

/// Connects to `endpoint`, retrying with exponential backoff (`backoff_initial` doubling up to
/// `backoff_max`) until `reconnect_deadline` after `since` (the loss, or the first attempt).
/// While the port refuses and `starter` is given, the server is started through the Controller
/// (one menu name per `select_wait`; a nudge never blocks on another thread's). Every blocking
/// step (a connection attempt, the Controller's) is cut to the time left, and the last attempt
/// is made at the deadline, so the error comes within a connection attempt of it however many
/// servers are down. Returns [`LinkError::ShutDown`] as soon as `stop` is set.
pub fn connect_with_backoff(
    endpoint: &Endpoint,
    timeouts: &LinkTimeouts,
    starter: Option<&ServerStarter>,
    since: Instant,
    stop: &AtomicBool,
) -> Result<TcpStream, LinkError> {
    let give_up_at = since + timeouts.reconnect_deadline;
    let mut delay = timeouts.backoff_initial.max(Duration::from_millis(1));
    let mut attempts = 0u32;
    loop {
        if stop.load(Ordering::Relaxed) {
            return Err(LinkError::ShutDown);
        }
        attempts += 1;
        let left = give_up_at.saturating_duration_since(Instant::now());
        let attempt_timeout = timeouts
            .connect_timeout
            .min(left)
            .max(Duration::from_millis(1));
        let last = match TcpStream::connect_timeout(&endpoint.addr, attempt_timeout) {
            Ok(stream) => {
                prepare(&stream, timeouts)
                    .map_err(|e| LinkError::io(endpoint.server, "setting socket options", &e))?;
                if let (Some(starter), Some(kind)) = (starter, endpoint.kind) {
                    starter.connected(kind);
                }
                return Ok(stream);
            }
            Err(err) => {
                if let (Some(starter), Some(kind)) = (starter, endpoint.kind)
                    && matches!(
                        err.kind(),
                        io::ErrorKind::ConnectionRefused | io::ErrorKind::ConnectionReset
                    )
                {
                    starter.nudge(kind, give_up_at);
                }
                err.to_string()
            }
        };
        let now = Instant::now();
        if now >= give_up_at {
            return Err(LinkError::Unreachable {
                server: endpoint.server,
                addr: endpoint.addr,
                deadline: timeouts.reconnect_deadline,
                attempts,
                last,
            });
        }
        // The last attempt is made at the deadline, not a backoff before it.
        sleep_unless_stopped(delay.min(give_up_at - now), stop);
        delay = (delay * 2).min(timeouts.backoff_max.max(Duration::from_millis(1)));
    }
}

/// Sleeps for `total`, waking every 10 ms to check `stop`.
pub(crate) fn sleep_unless_stopped(total: Duration, stop: &AtomicBool) {
    let end = Instant::now() + total;
    while !stop.load(Ordering::Relaxed) {
        let now = Instant::now();
        if now >= end {
            break;
        }
        std::thread::sleep((end - now).min(Duration::from_millis(10)));
    }
}

/// Whether the peer has closed `stream`, reading and discarding whatever it sent (the walk and
/// head servers never send anything, so any end of stream seen by a non-blocking read means the
/// connection is gone; the fake robot's stream servers discard the camera's `startSensors`).
pub(crate) fn peer_closed(stream: &TcpStream) -> bool {
    use io::Read;
    if stream.set_nonblocking(true).is_err() {
        return true;
    }
    let mut scratch = [0u8; 256];
    let mut reader = stream;
    let closed = loop {
        match reader.read(&mut scratch) {
            Ok(0) => break true,
            Ok(_) => continue, // unexpected bytes from a command server: ignore them
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => break false,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            Err(_) => break true,
        }
    };
    closed || stream.set_nonblocking(false).is_err()
}
