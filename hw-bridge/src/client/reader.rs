//! Reader threads: one per robot→PC stream (camera, world state), each keeping only the newest
//! complete record in a [`Latest`] slot.
//!
//! A thread connects (starting the server through the Controller if its port is closed), decodes
//! records as they complete, and on any fault — the connection closed (mid-record or not), bytes
//! that are not the protocol, a stall, `CloseConnection` — records it, drops the connection with
//! its partial bytes and reconnects with backoff. A partial record is never published. When the
//! reconnection deadline passes, the slot is failed and the thread ends.

use std::net::TcpStream;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::connect::{Endpoint, connect_with_backoff};
use super::controller::ServerStarter;
use super::error::LinkError;
use super::faults::FaultLog;
use super::latest::{Latest, SharedLatest};
use super::timeouts::{LinkTimeouts, seconds};
use crate::codec::{CameraImage, CameraMessage, Decode, WorldState};
use crate::stream::{StreamDecoder, StreamError};

/// What a reader does with one decoded record.
enum Handled<T> {
    Publish(T),
    Skip,
    Reconnect(String),
}

struct Shared<T> {
    slot: SharedLatest<T>,
    stop: AtomicBool,
    reset: AtomicBool,
    connections: std::sync::atomic::AtomicU64,
}

/// Everything a reader thread needs.
struct ReaderSetup {
    endpoint: Endpoint,
    timeouts: LinkTimeouts,
    starter: Option<Arc<ServerStarter>>,
    faults: FaultLog,
    stall: Option<Duration>,
}

fn run<D: Decode, T>(
    setup: ReaderSetup,
    shared: &Shared<T>,
    first: Option<TcpStream>,
    mut handle: impl FnMut(D) -> Handled<T>,
) {
    let server = setup.endpoint.server;
    let mut decoder = StreamDecoder::<D>::new();
    let mut pending = first;
    let mut lost_at = Instant::now();
    'connection: loop {
        let mut stream = match pending.take() {
            Some(s) => s,
            None => match connect_with_backoff(
                &setup.endpoint,
                &setup.timeouts,
                setup.starter.as_deref(),
                lost_at,
                &shared.stop,
            ) {
                Ok(s) => s,
                Err(LinkError::ShutDown) => return,
                Err(err) => {
                    setup.faults.push(server, err.to_string());
                    shared.slot.fail(err);
                    return;
                }
            },
        };
        shared.connections.fetch_add(1, Ordering::Relaxed);
        shared.reset.store(false, Ordering::Relaxed);
        decoder.reset();
        let mut last_record = Instant::now();
        loop {
            if shared.stop.load(Ordering::Relaxed) {
                return;
            }
            if shared.reset.swap(false, Ordering::Relaxed) {
                setup.faults.push(
                    server,
                    format!(
                        "reconnecting on request (nothing usable arrived in time; {} bytes of a partial record dropped)",
                        decoder.buffered()
                    ),
                );
                break;
            }
            match decoder.read_record(&mut stream) {
                Ok(record) => match handle(record) {
                    Handled::Publish(value) => {
                        shared.slot.publish(value);
                        last_record = Instant::now();
                    }
                    Handled::Skip => {}
                    Handled::Reconnect(why) => {
                        setup.faults.push(server, why);
                        break;
                    }
                },
                Err(err) if err.is_timeout() => {
                    if let Some(stall) = setup.stall
                        && last_record.elapsed() > stall
                    {
                        setup.faults.push(
                            server,
                            format!(
                                "stalled: no complete record for {} ({} bytes of a partial record dropped); reconnecting",
                                seconds(stall),
                                decoder.buffered()
                            ),
                        );
                        break;
                    }
                }
                Err(StreamError::Decode(err)) if err.resume_at().is_some() => {
                    setup.faults.push(
                        server,
                        format!("{err}; frame dropped, stream resynchronised"),
                    );
                }
                Err(err) => {
                    setup.faults.push(server, format!("{err}; reconnecting"));
                    break;
                }
            }
        }
        drop(stream);
        lost_at = Instant::now();
        if shared.stop.load(Ordering::Relaxed) {
            return;
        }
        continue 'connection;
    }
}

/// A reader thread that keeps the newest complete `T` of one stream in a [`Latest`] slot.
pub struct Reader<T> {
    shared: Arc<Shared<T>>,
    thread: Option<JoinHandle<()>>,
}

/// The camera reader thread (`hw-bridge-camera-reader`): keeps the newest complete image.
pub type CameraReader = Reader<CameraImage>;

/// The world-state reader thread (`hw-bridge-world-state-reader`): keeps the newest record.
pub type WorldStateReader = Reader<WorldState>;

impl<T: Send + Sync + 'static> Reader<T> {
    /// The slot holding the newest complete value.
    pub fn latest(&self) -> &Latest<T> {
        &self.shared.slot
    }

    /// Asks the thread to drop its connection (and any partial record) and reconnect.
    pub fn request_reset(&self) {
        self.shared.reset.store(true, Ordering::Relaxed);
    }

    /// Connections made so far (1 after the first connect; more after faults).
    pub fn connections(&self) -> u64 {
        self.shared.connections.load(Ordering::Relaxed)
    }

    fn spawn_with<D: Decode + 'static>(
        thread_name: &'static str,
        endpoint: Endpoint,
        timeouts: LinkTimeouts,
        starter: Option<Arc<ServerStarter>>,
        faults: FaultLog,
        stall: Option<Duration>,
        handle: impl FnMut(D) -> Handled<T> + Send + 'static,
    ) -> Result<Self, LinkError> {
        let shared = Arc::new(Shared {
            slot: Arc::new(Latest::new()),
            stop: AtomicBool::new(false),
            reset: AtomicBool::new(false),
            connections: std::sync::atomic::AtomicU64::new(0),
        });
        // The first connection is made here, so an unreachable robot fails the caller.
        let first = connect_with_backoff(
            &endpoint,
            &timeouts,
            starter.as_deref(),
            Instant::now(),
            &shared.stop,
        )?;
        let server = endpoint.server;
        let setup = ReaderSetup {
            endpoint,
            timeouts,
            starter,
            faults,
            stall,
        };
        let thread_shared = shared.clone();
        let thread = std::thread::Builder::new()
            .name(thread_name.into())
            .spawn(move || run(setup, &thread_shared, Some(first), handle))
            .map_err(|e| LinkError::io(server, "starting the reader thread", &e))?;
        Ok(Self {
            shared,
            thread: Some(thread),
        })
    }
}

impl<T> Drop for Reader<T> {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Reader<CameraImage> {
    /// Connects to the camera server and starts the reader thread. With `stall` set (free
    /// running), a connection that delivers no complete frame for that long is reopened.
    pub fn spawn(
        endpoint: Endpoint,
        timeouts: LinkTimeouts,
        starter: Option<Arc<ServerStarter>>,
        faults: FaultLog,
        stall: Option<Duration>,
    ) -> Result<Self, LinkError> {
        Self::spawn_with(
            "hw-bridge-camera-reader",
            endpoint,
            timeouts,
            starter,
            faults,
            stall,
            |message: CameraMessage| match message {
                CameraMessage::Image(image) => Handled::Publish(image),
                CameraMessage::Sensors(_) => Handled::Skip,
                CameraMessage::CloseConnection => Handled::Reconnect(
                    "the robot sent CloseConnection (its camera server stopped); reconnecting"
                        .into(),
                ),
            },
        )
    }
}

impl Reader<WorldState> {
    /// Connects to the World State Serializer and starts the reader thread.
    pub fn spawn(
        endpoint: Endpoint,
        timeouts: LinkTimeouts,
        starter: Option<Arc<ServerStarter>>,
        faults: FaultLog,
        stall: Option<Duration>,
    ) -> Result<Self, LinkError> {
        Self::spawn_with(
            "hw-bridge-world-state-reader",
            endpoint,
            timeouts,
            starter,
            faults,
            stall,
            |record: WorldState| Handled::Publish(record),
        )
    }
}
