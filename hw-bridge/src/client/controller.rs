//! The Controller connection (port 10020): `!set` the camera up, `!select` servers on.
//!
//! Replies are not relied on (their content varies with the menu state and Tekkotsu version,
//! §7); they are read and discarded so the robot's send buffer never fills.

use std::collections::BTreeMap;
use std::io::{self, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use super::connect::prepare;
use super::error::LinkError;
use super::faults::FaultLog;
use super::timeouts::LinkTimeouts;
use crate::codec::{ControllerCommand, Encode, MenuFlavour, ServerKind};

/// A connection to the Controller.
#[derive(Debug)]
pub struct ControllerClient {
    stream: TcpStream,
}

impl ControllerClient {
    /// Connects (one attempt).
    pub fn connect(addr: SocketAddr, timeouts: &LinkTimeouts) -> Result<Self, LinkError> {
        let stream = TcpStream::connect_timeout(&addr, timeouts.connect_timeout)
            .map_err(|e| LinkError::io("controller", "connecting", &e))?;
        prepare(&stream, timeouts).map_err(|e| LinkError::io("controller", "connecting", &e))?;
        Ok(Self { stream })
    }

    /// Sends one command line (after discarding whatever the robot has sent so far).
    pub fn send(&mut self, command: &ControllerCommand) -> Result<(), LinkError> {
        let line = command.to_bytes()?;
        self.send_line(&line)
    }

    /// Sends one encoded command line (after discarding whatever the robot has sent so far).
    fn send_line(&mut self, line: &[u8]) -> Result<(), LinkError> {
        self.drain()?;
        self.stream
            .write_all(line)
            .map_err(|e| LinkError::io("controller", "writing a command", &e))
    }

    /// Reads and discards what has arrived (menu refreshes, `load` messages, …), without
    /// waiting; fails when the robot has closed the connection.
    fn drain(&mut self) -> Result<(), LinkError> {
        self.stream
            .set_nonblocking(true)
            .map_err(|e| LinkError::io("controller", "reading replies", &e))?;
        let mut scratch = [0u8; 4096];
        let result = loop {
            match self.stream.read(&mut scratch) {
                Ok(0) => {
                    break Err(LinkError::Io {
                        server: "controller",
                        what: "reading replies",
                        message: "the robot closed the connection".into(),
                    });
                }
                Ok(_) => continue,
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => break Ok(()),
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e) => break Err(LinkError::io("controller", "reading replies", &e)),
            }
        };
        self.stream
            .set_nonblocking(false)
            .map_err(|e| LinkError::io("controller", "reading replies", &e))?;
        result
    }
}

/// The `!set` lines that make RawCam send what the bridge reads: TCP, one channel (Y),
/// uncompressed, the 208×160 layer (`y_skip` 1), every frame (`interval` 0). Keys and enum
/// names are those of TK4/TK5 `Shared/Config.h` and `Config.cc` (`transport_names`,
/// `encoding_names`, `compression_names`); both versions take the dotted keys.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CameraSetup {
    /// The lines, in order; sent before the camera server is started.
    pub commands: Vec<ControllerCommand>,
}

impl CameraSetup {
    /// The bridge's camera settings.
    pub fn tcp_raw_luminance_208x160() -> Self {
        let set = ControllerCommand::set;
        Self {
            commands: vec![
                set("vision.rawcam.transport", "TCP"),
                set("vision.rawcam.encoding", "grayscale"),
                set("vision.rawcam.channel", "0"),
                set("vision.rawcam.compression", "none"),
                set("vision.rawcam.y_skip", "1"),
                set("vision.rawcam.interval", "0"),
            ],
        }
    }
}

/// Where one server's selects stand.
#[derive(Debug, Clone, Copy, Default)]
struct Tried {
    /// When the last select went out (`None`: the next may go at once).
    last: Option<Instant>,
    /// The index of the next candidate name to send.
    next: usize,
    /// A select went out since the port last accepted a connection.
    awaiting: bool,
}

#[derive(Debug, Default)]
struct Bookkeeping {
    tried: BTreeMap<ServerKind, Tried>,
    /// Every line sent, in order.
    sent: Vec<String>,
}

/// Starts servers through the Controller while their ports refuse connections: one menu name at
/// a time, the next only after `select_wait` without the port opening, so an item is never
/// toggled twice in a row; running names (`#…`) are never sent. The camera settings are sent
/// before every select of the camera server.
///
/// No lock is held while connecting or writing: the Controller connection is taken out of its
/// slot by the one thread that uses it, and a thread that finds it in use skips its nudge (its
/// next connection attempt nudges again), so one thread's slow Controller never holds up another
/// thread's deadline.
#[derive(Debug)]
pub struct ServerStarter {
    addr: SocketAddr,
    timeouts: LinkTimeouts,
    flavour: MenuFlavour,
    camera_setup: Option<CameraSetup>,
    faults: FaultLog,
    /// Set while one thread talks to the Controller.
    busy: AtomicBool,
    /// The open Controller connection between uses (locked only to take or put it back).
    client: Mutex<Option<ControllerClient>>,
    book: Mutex<Bookkeeping>,
}

/// The Controller connection in the hands of the one thread using it.
struct Session<'a> {
    starter: &'a ServerStarter,
    client: Option<ControllerClient>,
    give_up_at: Instant,
}

impl Session<'_> {
    /// Sends one line, reconnecting with backoff for up to `select_wait` (cut to the caller's
    /// deadline) when the connection is refused or reset (the Controller serves one client at a
    /// time, so a connection made while another client is leaving can be turned away).
    fn send(&mut self, command: &ControllerCommand) -> bool {
        let starter = self.starter;
        let t = &starter.timeouts;
        let give_up = (Instant::now() + t.select_wait).min(self.give_up_at);
        let mut delay = t.backoff_initial.max(Duration::from_millis(1));
        let line = match command.to_bytes() {
            Ok(line) => line,
            Err(err) => {
                starter.faults.push("controller", err.to_string());
                return false;
            }
        };
        let mut last_error = None;
        loop {
            if self.client.is_none() {
                let left = give_up.saturating_duration_since(Instant::now());
                let mut attempt = *t;
                attempt.connect_timeout = t.connect_timeout.min(left).max(Duration::from_millis(1));
                match ControllerClient::connect(starter.addr, &attempt) {
                    Ok(c) => self.client = Some(c),
                    Err(err) => last_error = Some(err),
                }
            }
            if let Some(client) = &mut self.client {
                match client.send_line(&line) {
                    Ok(()) => {
                        starter
                            .book()
                            .sent
                            .push(String::from_utf8_lossy(&line).trim_end().to_owned());
                        return true;
                    }
                    Err(err) => {
                        last_error = Some(err);
                        self.client = None;
                    }
                }
            }
            let now = Instant::now();
            if now + delay > give_up {
                if let Some(err) = last_error {
                    starter.faults.push("controller", err.to_string());
                }
                return false;
            }
            std::thread::sleep(delay);
            delay = (delay * 2).min(t.backoff_max);
        }
    }

    fn send_camera_setup(&mut self) {
        if let Some(setup) = &self.starter.camera_setup {
            for command in &setup.commands {
                self.send(command);
            }
        }
    }
}

impl ServerStarter {
    /// A starter that talks to the Controller at `addr` (it connects on first use).
    pub fn new(
        addr: SocketAddr,
        timeouts: LinkTimeouts,
        flavour: MenuFlavour,
        camera_setup: Option<CameraSetup>,
        faults: FaultLog,
    ) -> Self {
        Self {
            addr,
            timeouts,
            flavour,
            camera_setup,
            faults,
            busy: AtomicBool::new(false),
            client: Mutex::new(None),
            book: Mutex::new(Bookkeeping::default()),
        }
    }

    fn book(&self) -> std::sync::MutexGuard<'_, Bookkeeping> {
        self.book.lock().unwrap_or_else(|p| p.into_inner())
    }

    fn slot(&self) -> std::sync::MutexGuard<'_, Option<ControllerClient>> {
        self.client.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Runs `f` with the Controller connection, unless another thread is using it (`None`).
    fn with_controller<R>(
        &self,
        give_up_at: Instant,
        f: impl FnOnce(&mut Session) -> R,
    ) -> Option<R> {
        if self
            .busy
            .compare_exchange(false, true, Ordering::Acquire, Ordering::Relaxed)
            .is_err()
        {
            return None;
        }
        let client = self.slot().take();
        let mut session = Session {
            starter: self,
            client,
            give_up_at,
        };
        let result = f(&mut session);
        *self.slot() = session.client;
        self.busy.store(false, Ordering::Release);
        Some(result)
    }

    /// Sends the camera settings now (at startup, before any server is started), waiting for a
    /// thread that is using the Controller.
    pub fn configure_camera(&self) {
        let give_up_at = Instant::now() + self.timeouts.reconnect_deadline;
        while self
            .with_controller(give_up_at, |s| s.send_camera_setup())
            .is_none()
        {
            if Instant::now() >= give_up_at {
                return;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    /// Called when `kind`'s port refuses a connection: selects the next menu name for it, unless
    /// one was sent less than `select_wait` ago or another thread is using the Controller (the
    /// caller's next refused attempt calls again). Nothing here waits past `give_up_at`.
    pub fn nudge(&self, kind: ServerKind, give_up_at: Instant) {
        let tried = self.book().tried.get(&kind).copied().unwrap_or_default();
        if tried
            .last
            .is_some_and(|t| t.elapsed() < self.timeouts.select_wait)
        {
            return;
        }
        let next = tried.next;
        let candidates = kind.select_candidates(self.flavour);
        let Some(name) = candidates.get(next % candidates.len().max(1)) else {
            return;
        };
        let sent = self.with_controller(give_up_at, |session| {
            if kind == ServerKind::RawCam {
                session.send_camera_setup();
            }
            session.send(&ControllerCommand::select(name))
        });
        // Not sent (the Controller is in use, or unreachable): the next refused attempt tries
        // again, so a robot that comes back is picked up at the caller's backoff.
        if sent == Some(true) {
            self.book().tried.insert(
                kind,
                Tried {
                    last: Some(Instant::now()),
                    next: next + 1,
                    awaiting: true,
                },
            );
        }
    }

    /// Called when `kind`'s port accepted a connection: the name sent last (if any) is the one
    /// that started it, so it is tried first, at once, when the server must be started again
    /// (after the robot restarted, or 5.x's WalkController stopped itself).
    pub fn connected(&self, kind: ServerKind) {
        if let Some(tried) = self.book().tried.get_mut(&kind) {
            tried.last = None;
            if tried.awaiting {
                tried.next = tried.next.saturating_sub(1);
                tried.awaiting = false;
            }
        }
    }

    /// Closes the Controller connection (it is opened again when a line must be sent).
    pub fn release_connection(&self) {
        // A thread using it puts it back afterwards; it is closed at the next release.
        *self.slot() = None;
    }

    /// The Controller lines sent so far, in order (for diagnostics and tests).
    pub fn lines_sent(&self) -> Vec<String> {
        self.book().sent.clone()
    }
}
