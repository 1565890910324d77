//! The e-stop client (port 10053): release at startup, then a monitor thread
//! (`hw-bridge-estop`) that follows the robot's `on`/`off` pushes (a double tap on the back
//! engages it) and reconnects when the connection drops. It never releases the e-stop on its
//! own after startup: a person who engaged it meant it.

use std::io::Write;
use std::net::TcpStream;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Instant;

use super::connect::{Endpoint, connect_with_backoff};
use super::controller::ServerStarter;
use super::error::LinkError;
use super::faults::FaultLog;
use super::timeouts::{LinkTimeouts, seconds};
use crate::codec::{EStopCommand, EStopState, Encode};
use crate::stream::StreamDecoder;

struct Shared {
    state: Mutex<Option<EStopState>>,
    writer: Mutex<Option<TcpStream>>,
    stop: AtomicBool,
}

/// The e-stop connection and its monitor thread.
pub struct EStopClient {
    shared: Arc<Shared>,
    thread: Option<JoinHandle<()>>,
    released_at: Option<Instant>,
}

fn write(stream: &mut TcpStream, command: EStopCommand) -> Result<(), LinkError> {
    let bytes = command.to_bytes()?;
    stream
        .write_all(&bytes)
        .map_err(|e| LinkError::io("e-stop", "writing a command", &e))
}

impl EStopClient {
    /// Connects; with `release`, sends `start` and `refresh` and waits for `off` (the ERS-7
    /// boots with the e-stop engaged), then starts the monitor thread.
    pub fn connect(
        endpoint: Endpoint,
        timeouts: LinkTimeouts,
        starter: Option<Arc<ServerStarter>>,
        faults: FaultLog,
        release: bool,
    ) -> Result<Self, LinkError> {
        let shared = Arc::new(Shared {
            state: Mutex::new(None),
            writer: Mutex::new(None),
            stop: AtomicBool::new(false),
        });
        let mut stream = connect_with_backoff(
            &endpoint,
            &timeouts,
            starter.as_deref(),
            Instant::now(),
            &shared.stop,
        )?;
        let mut decoder = StreamDecoder::<EStopState>::new();
        let mut released_at = None;
        if release {
            write(&mut stream, EStopCommand::Start)?;
            write(&mut stream, EStopCommand::Refresh)?;
            let deadline = Instant::now() + timeouts.estop_timeout;
            loop {
                match decoder.read_record(&mut stream) {
                    Ok(EStopState::Off) => {
                        released_at = Some(Instant::now());
                        *shared.state.lock().unwrap_or_else(|p| p.into_inner()) =
                            Some(EStopState::Off);
                        break;
                    }
                    Ok(EStopState::On) => {}
                    Err(e) if e.is_timeout() => {}
                    Err(e) => return Err(LinkError::EStop(format!("while releasing: {e}"))),
                }
                if Instant::now() > deadline {
                    return Err(LinkError::EStop(format!(
                        "still engaged {} after `start` (is someone holding it, or was the back double-tapped?)",
                        seconds(timeouts.estop_timeout)
                    )));
                }
            }
        }
        let writer = stream
            .try_clone()
            .map_err(|e| LinkError::io("e-stop", "cloning the socket", &e))?;
        *shared.writer.lock().unwrap_or_else(|p| p.into_inner()) = Some(writer);
        let thread_shared = shared.clone();
        let thread = std::thread::Builder::new()
            .name("hw-bridge-estop".into())
            .spawn(move || {
                monitor(
                    endpoint,
                    timeouts,
                    starter,
                    faults,
                    &thread_shared,
                    stream,
                    decoder,
                )
            })
            .map_err(|e| LinkError::io("e-stop", "starting the monitor thread", &e))?;
        Ok(Self {
            shared,
            thread: Some(thread),
            released_at,
        })
    }

    /// When the robot reported `off` after the release at startup (`None` without a release).
    pub fn released_at(&self) -> Option<Instant> {
        self.released_at
    }

    /// The state last reported by the robot (`None` before any report).
    pub fn state(&self) -> Option<EStopState> {
        *self.shared.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Engages the e-stop (`stop`).
    pub fn engage(&self) -> Result<(), LinkError> {
        let mut writer = self.shared.writer.lock().unwrap_or_else(|p| p.into_inner());
        match writer.as_mut() {
            Some(stream) => write(stream, EStopCommand::Stop),
            None => Err(LinkError::Io {
                server: "e-stop",
                what: "engaging",
                message: "not connected".into(),
            }),
        }
    }
}

impl Drop for EStopClient {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn monitor(
    endpoint: Endpoint,
    timeouts: LinkTimeouts,
    starter: Option<Arc<ServerStarter>>,
    faults: FaultLog,
    shared: &Shared,
    first: TcpStream,
    mut decoder: StreamDecoder<EStopState>,
) {
    let mut conn = Some(first);
    loop {
        let mut stream = match conn.take() {
            Some(s) => s,
            None => {
                let lost_at = Instant::now();
                match connect_with_backoff(
                    &endpoint,
                    &timeouts,
                    starter.as_deref(),
                    lost_at,
                    &shared.stop,
                ) {
                    Ok(mut s) => {
                        decoder.reset();
                        let _ = write(&mut s, EStopCommand::Refresh);
                        if let Ok(w) = s.try_clone() {
                            *shared.writer.lock().unwrap_or_else(|p| p.into_inner()) = Some(w);
                        }
                        s
                    }
                    Err(LinkError::ShutDown) => return,
                    Err(err) => {
                        faults.push("e-stop", err.to_string());
                        return;
                    }
                }
            }
        };
        loop {
            if shared.stop.load(Ordering::Relaxed) {
                return;
            }
            match decoder.read_record(&mut stream) {
                Ok(state) => {
                    let mut current = shared.state.lock().unwrap_or_else(|p| p.into_inner());
                    if state == EStopState::On && *current != Some(EStopState::On) {
                        faults.push(
                            "e-stop",
                            "engaged on the robot: it will not move until the e-stop is released",
                        );
                    }
                    *current = Some(state);
                }
                Err(e) if e.is_timeout() => {}
                Err(e) => {
                    faults.push("e-stop", format!("{e}; reconnecting"));
                    break;
                }
            }
        }
        *shared.writer.lock().unwrap_or_else(|p| p.into_inner()) = None;
    }
}
