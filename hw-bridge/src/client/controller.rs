//! The Controller connection (port 10020): `!set` the camera up, `!select` servers on.
//!
//! Replies are not relied on (their content varies with the menu state and Tekkotsu version,
//! §7); they are read and discarded so the robot's send buffer never fills.

use std::collections::BTreeMap;
use std::io::{self, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::sync::Mutex;
use std::time::Instant;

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

#[derive(Debug)]
struct StarterState {
    client: Option<ControllerClient>,
    tried: BTreeMap<ServerKind, (Instant, usize)>,
    sent: Vec<String>,
}

/// Starts servers through the Controller while their ports refuse connections: one menu name at
/// a time, the next only after `select_wait` without the port opening, so an item is never
/// toggled twice in a row; running names (`#…`) are never sent. The camera settings are sent
/// before every select of the camera server.
#[derive(Debug)]
pub struct ServerStarter {
    addr: SocketAddr,
    timeouts: LinkTimeouts,
    flavour: MenuFlavour,
    camera_setup: Option<CameraSetup>,
    faults: FaultLog,
    state: Mutex<StarterState>,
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
            state: Mutex::new(StarterState {
                client: None,
                tried: BTreeMap::new(),
                sent: Vec::new(),
            }),
        }
    }

    /// Sends one line, reconnecting with backoff for up to `select_wait` when the connection
    /// is refused or reset (the Controller serves one client at a time, so a connection made
    /// while another client is leaving can be turned away).
    fn send_locked(&self, state: &mut StarterState, command: &ControllerCommand) -> bool {
        let give_up = Instant::now() + self.timeouts.select_wait;
        let mut delay = self
            .timeouts
            .backoff_initial
            .max(std::time::Duration::from_millis(1));
        let line = match command.to_bytes() {
            Ok(line) => line,
            Err(err) => {
                self.faults.push("controller", err.to_string());
                return false;
            }
        };
        let mut last_error = None;
        loop {
            if state.client.is_none() {
                match ControllerClient::connect(self.addr, &self.timeouts) {
                    Ok(c) => state.client = Some(c),
                    Err(err) => last_error = Some(err),
                }
            }
            if let Some(client) = &mut state.client {
                match client.send_line(&line) {
                    Ok(()) => {
                        state
                            .sent
                            .push(String::from_utf8_lossy(&line).trim_end().to_owned());
                        return true;
                    }
                    Err(err) => {
                        last_error = Some(err);
                        state.client = None;
                    }
                }
            }
            if Instant::now() + delay > give_up {
                if let Some(err) = last_error {
                    self.faults.push("controller", err.to_string());
                }
                return false;
            }
            std::thread::sleep(delay);
            delay = (delay * 2).min(self.timeouts.backoff_max);
        }
    }

    /// Sends the camera settings now (at startup, before any server is started).
    pub fn configure_camera(&self) {
        let mut state = self.state.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(setup) = &self.camera_setup {
            for command in &setup.commands {
                self.send_locked(&mut state, command);
            }
        }
    }

    /// Called when `kind`'s port refuses a connection: selects the next menu name for it, unless
    /// one was sent less than `select_wait` ago.
    pub fn nudge(&self, kind: ServerKind) {
        let mut state = self.state.lock().unwrap_or_else(|p| p.into_inner());
        let tried = state.tried.get(&kind).copied();
        if let Some((last, _)) = tried
            && last.elapsed() < self.timeouts.select_wait
        {
            return;
        }
        let next = tried.map_or(0, |(_, n)| n);
        let candidates = kind.select_candidates(self.flavour);
        let Some(name) = candidates.get(next % candidates.len().max(1)) else {
            return;
        };
        if kind == ServerKind::RawCam
            && let Some(setup) = &self.camera_setup
        {
            for command in &setup.commands {
                self.send_locked(&mut state, command);
            }
        }
        let sent = self.send_locked(&mut state, &ControllerCommand::select(name));
        state
            .tried
            .insert(kind, (Instant::now(), if sent { next + 1 } else { next }));
    }

    /// Closes the Controller connection (it is opened again when a line must be sent).
    pub fn release_connection(&self) {
        self.state.lock().unwrap_or_else(|p| p.into_inner()).client = None;
    }

    /// The Controller lines sent so far, in order (for diagnostics and tests).
    pub fn lines_sent(&self) -> Vec<String> {
        self.state
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .sent
            .clone()
    }
}
