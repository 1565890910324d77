//! Command senders for the walk (10050) and head (10052) servers.
//!
//! A command is three records, one per axis (`f`,`s`,`r` or `t`,`p`,`r`), always sent together.
//! [`CommandSender`] (free running) owns a thread that holds only the newest command and sends
//! it once per [`CommandSender::send`]. [`SyncCommandSender`] (lockstep) writes on the caller's
//! thread and counts the records written, which the lockstep step request carries. Both watch
//! their socket for the peer closing it and reconnect with backoff, then send the newest command
//! again.
//!
//! Neither keeps a command alive on its own: the caller re-sends (the walk server stops after
//! 3 s without a record, and 5.x's head motion stops driving the joints at its target). The
//! main crate's drive loop does it every second of the robot's clock, for every backend, so a
//! PC whose control loop stalls lets the walk server's dead-man stop the robot.

use std::io::Write;
use std::net::TcpStream;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::Instant;

use super::connect::{Endpoint, connect_with_backoff, peer_closed};
use super::controller::ServerStarter;
use super::error::LinkError;
use super::faults::FaultLog;
use super::timeouts::LinkTimeouts;
use crate::codec::{Encode, HeadRecord, MECHA_RECORD_BYTES, WalkRecord};

/// Which command server a sender talks to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CommandKind {
    /// Walk: forward, strafe, turn (normalised).
    Walk,
    /// Head: tilt, pan, nod (head-server wire values).
    Head,
}

/// The 15 bytes of one command: three records.
fn command_bytes(kind: CommandKind, values: [f32; 3]) -> Vec<u8> {
    let mut out = Vec::with_capacity(3 * MECHA_RECORD_BYTES);
    let [a, b, c] = values;
    // Encoding these records cannot fail (no option buttons here).
    match kind {
        CommandKind::Walk => {
            for r in WalkRecord::all_axes(a, b, c) {
                let _ = r.encode(&mut out);
            }
        }
        CommandKind::Head => {
            for r in HeadRecord::all_joints(a, b, c) {
                let _ = r.encode(&mut out);
            }
        }
    }
    out
}

struct State {
    desired: Option<[f32; 3]>,
    dirty: bool,
    failed: Option<LinkError>,
}

struct Shared {
    state: Mutex<State>,
    wake: Condvar,
    stop: AtomicBool,
    /// Whether the thread holds a connection now.
    connected: AtomicBool,
    records_written: AtomicU64,
}

/// A sender thread (`hw-bridge-walk-sender` / `hw-bridge-head-sender`) holding the newest
/// command.
pub struct CommandSender {
    shared: Arc<Shared>,
    thread: Option<JoinHandle<()>>,
}

impl CommandSender {
    /// Connects (starting the server through the Controller if needed) and starts the thread.
    pub fn spawn(
        kind: CommandKind,
        endpoint: Endpoint,
        timeouts: LinkTimeouts,
        starter: Option<Arc<ServerStarter>>,
        faults: FaultLog,
    ) -> Result<Self, LinkError> {
        let shared = Arc::new(Shared {
            state: Mutex::new(State {
                desired: None,
                dirty: false,
                failed: None,
            }),
            wake: Condvar::new(),
            stop: AtomicBool::new(false),
            connected: AtomicBool::new(false),
            records_written: AtomicU64::new(0),
        });
        let first = connect_with_backoff(
            &endpoint,
            &timeouts,
            starter.as_deref(),
            Instant::now(),
            &shared.stop,
        )?;
        shared.connected.store(true, Ordering::Relaxed);
        let name = match kind {
            CommandKind::Walk => "hw-bridge-walk-sender",
            CommandKind::Head => "hw-bridge-head-sender",
        };
        let server = endpoint.server;
        let thread_shared = shared.clone();
        let thread = std::thread::Builder::new()
            .name(name.into())
            .spawn(move || {
                run(
                    kind,
                    endpoint,
                    timeouts,
                    starter,
                    faults,
                    &thread_shared,
                    first,
                )
            })
            .map_err(|e| LinkError::io(server, "starting the sender thread", &e))?;
        Ok(Self {
            shared,
            thread: Some(thread),
        })
    }

    /// Makes `values` the command to send (replacing any not yet sent). Fails once the thread
    /// has given up reconnecting.
    pub fn send(&self, values: [f32; 3]) -> Result<(), LinkError> {
        let mut s = self.shared.state.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(err) = &s.failed {
            return Err(err.clone());
        }
        s.desired = Some(values);
        s.dirty = true;
        self.shared.wake.notify_all();
        Ok(())
    }

    /// Records written to the socket so far.
    pub fn records_written(&self) -> u64 {
        self.shared.records_written.load(Ordering::Relaxed)
    }

    /// Whether the thread holds a connection now (not reconnecting).
    pub fn is_connected(&self) -> bool {
        self.shared.connected.load(Ordering::Relaxed)
    }

    /// Whether the newest command has been written.
    pub fn is_flushed(&self) -> bool {
        !self
            .shared
            .state
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .dirty
    }
}

impl Drop for CommandSender {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        self.shared.wake.notify_all();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn run(
    kind: CommandKind,
    endpoint: Endpoint,
    timeouts: LinkTimeouts,
    starter: Option<Arc<ServerStarter>>,
    faults: FaultLog,
    shared: &Shared,
    first: TcpStream,
) {
    let server = endpoint.server;
    let mut conn = Some(first);
    let mut lost_at = Instant::now();
    loop {
        // Wait until there is something to send, or the poll interval passes.
        let (values, due) = {
            let mut s = shared.state.lock().unwrap_or_else(|p| p.into_inner());
            if !s.dirty && !shared.stop.load(Ordering::Relaxed) {
                s = shared
                    .wake
                    .wait_timeout(s, timeouts.poll_interval)
                    .unwrap_or_else(|p| p.into_inner())
                    .0;
            }
            (s.desired, s.dirty)
        };
        if shared.stop.load(Ordering::Relaxed) {
            return;
        }
        if let Some(stream) = &conn
            && peer_closed(stream)
        {
            faults.push(server, "the robot closed the connection; reconnecting");
            conn = None;
            shared.connected.store(false, Ordering::Relaxed);
            lost_at = Instant::now();
        }
        if conn.is_none() {
            match connect_with_backoff(
                &endpoint,
                &timeouts,
                starter.as_deref(),
                lost_at,
                &shared.stop,
            ) {
                Ok(s) => {
                    conn = Some(s);
                    shared.connected.store(true, Ordering::Relaxed);
                    // Send the newest command again on the new connection.
                    let mut s = shared.state.lock().unwrap_or_else(|p| p.into_inner());
                    s.dirty = s.desired.is_some();
                    continue;
                }
                Err(LinkError::ShutDown) => return,
                Err(err) => {
                    faults.push(server, err.to_string());
                    let mut s = shared.state.lock().unwrap_or_else(|p| p.into_inner());
                    s.failed = Some(err);
                    return;
                }
            }
        }
        let (Some(values), true, Some(stream)) = (values, due, conn.as_mut()) else {
            continue;
        };
        match stream.write_all(&command_bytes(kind, values)) {
            Ok(()) => {
                shared.records_written.fetch_add(3, Ordering::Relaxed);
                let mut s = shared.state.lock().unwrap_or_else(|p| p.into_inner());
                if s.desired == Some(values) {
                    s.dirty = false;
                }
            }
            Err(err) => {
                faults.push(
                    server,
                    format!("writing a command failed ({err}); reconnecting"),
                );
                conn = None;
                shared.connected.store(false, Ordering::Relaxed);
                lost_at = Instant::now();
            }
        }
    }
}

/// A sender that writes on the caller's thread (lockstep), counting the records written.
pub struct SyncCommandSender {
    kind: CommandKind,
    endpoint: Endpoint,
    timeouts: LinkTimeouts,
    starter: Option<Arc<ServerStarter>>,
    faults: FaultLog,
    conn: Option<TcpStream>,
    records_written: u64,
    last: Option<[f32; 3]>,
}

impl SyncCommandSender {
    /// Connects (starting the server through the Controller if needed).
    pub fn connect(
        kind: CommandKind,
        endpoint: Endpoint,
        timeouts: LinkTimeouts,
        starter: Option<Arc<ServerStarter>>,
        faults: FaultLog,
    ) -> Result<Self, LinkError> {
        // Nothing stops a caller-thread sender but its deadline.
        let conn = connect_with_backoff(
            &endpoint,
            &timeouts,
            starter.as_deref(),
            Instant::now(),
            &AtomicBool::new(false),
        )?;
        Ok(Self {
            kind,
            endpoint,
            timeouts,
            starter,
            faults,
            conn: Some(conn),
            records_written: 0,
            last: None,
        })
    }

    /// Records written so far (what a lockstep step request announces).
    pub fn records_written(&self) -> u64 {
        self.records_written
    }

    /// The newest command sent.
    pub fn last(&self) -> Option<[f32; 3]> {
        self.last
    }

    /// Sends a command: three records. Reconnects (and writes again) when the connection is
    /// gone, until the reconnection deadline.
    pub fn send(&mut self, values: [f32; 3]) -> Result<(), LinkError> {
        self.last = Some(values);
        let bytes = command_bytes(self.kind, values);
        let lost_at = Instant::now();
        loop {
            if let Some(stream) = &self.conn
                && peer_closed(stream)
            {
                self.faults.push(
                    self.endpoint.server,
                    "the robot closed the connection; reconnecting",
                );
                self.conn = None;
            }
            if self.conn.is_none() {
                self.conn = Some(connect_with_backoff(
                    &self.endpoint,
                    &self.timeouts,
                    self.starter.as_deref(),
                    lost_at,
                    &AtomicBool::new(false),
                )?);
            }
            if let Some(stream) = self.conn.as_mut() {
                match stream.write_all(&bytes) {
                    Ok(()) => {
                        self.records_written += 3;
                        return Ok(());
                    }
                    Err(err) => {
                        self.faults.push(
                            self.endpoint.server,
                            format!("writing a command failed ({err}); reconnecting"),
                        );
                        self.conn = None;
                    }
                }
            }
        }
    }

    /// Sends the newest command again (no-op before the first).
    pub fn resend(&mut self) -> Result<(), LinkError> {
        match self.last {
            Some(values) => self.send(values),
            None => Ok(()),
        }
    }

    /// Forgets the newest command, so that [`resend`](Self::resend) sends nothing until the next
    /// [`send`](Self::send) (after a lockstep reset: the old episode's command must not reach
    /// the new one).
    pub fn forget_last(&mut self) {
        self.last = None;
    }

    /// After the fake robot reported fewer records than were written (lost in a dropped
    /// connection): take its count as the truth, so the next resend is counted from there.
    pub fn resync_count(&mut self, applied: u64) {
        self.records_written = applied;
    }
}
