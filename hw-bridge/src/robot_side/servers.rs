//! The fake robot's server threads: listening while the server runs (and not while a client is
//! connected), and serving the Controller, the e-stop, the walk and head records and the two
//! outgoing streams.

use std::io::{self, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::time::{Duration, Instant};

use super::fake_aibo::CameraFault;
use super::state::Shared;
use crate::client::peer_closed;
use crate::codec::{
    CameraMessage, ControllerCommand, Decode, EStopCommand, EStopState, Encode, HeadRecord,
    ServerKind, TextLine, WalkRecord,
};
use crate::stream::{StreamDecoder, StreamError};

/// How often idle server loops look at their state.
pub(crate) const TICK: Duration = Duration::from_millis(5);
/// Read timeout of served connections.
const READ_TIMEOUT: Duration = Duration::from_millis(20);
/// Write timeout of served connections: a client that stops reading is dropped after this long
/// without progress, so that a full socket buffer cannot block a server thread (and the fake
/// robot's shutdown) for ever.
const WRITE_TIMEOUT: Duration = Duration::from_secs(1);

/// Binds `addr` without blocking accepts.
pub(crate) fn bind(addr: SocketAddr) -> io::Result<TcpListener> {
    let listener = TcpListener::bind(addr)?;
    listener.set_nonblocking(true)?;
    Ok(listener)
}

/// Listens on `addr` while `on()` holds, serving one client at a time with `serve`; the port
/// stops listening while a client is connected (one client per server, §7). `first` is a
/// listener bound beforehand (so a busy port fails at start-up).
pub(crate) fn listen_loop(
    shared: &Shared,
    server: &'static str,
    addr: SocketAddr,
    first: Option<TcpListener>,
    on: impl Fn() -> bool,
    mut serve: impl FnMut(TcpStream),
) {
    let mut listener = first;
    let mut bind_failed_at: Option<Instant> = None;
    while !shared.is_shut_down() {
        if !on() {
            listener = None;
            std::thread::sleep(TICK);
            continue;
        }
        if listener.is_none() {
            if bind_failed_at.is_some_and(|t| t.elapsed() < Duration::from_millis(200)) {
                std::thread::sleep(TICK);
                continue;
            }
            match bind(addr) {
                Ok(l) => {
                    listener = Some(l);
                    bind_failed_at = None;
                }
                Err(e) => {
                    shared
                        .events
                        .push(server, format!("cannot listen on {addr}: {e}"));
                    bind_failed_at = Some(Instant::now());
                    continue;
                }
            }
        }
        let Some(l) = &listener else { continue };
        match l.accept() {
            Ok((stream, peer)) => {
                listener = None; // stop listening while this client is served
                if stream.set_nonblocking(false).is_err()
                    || stream.set_read_timeout(Some(READ_TIMEOUT)).is_err()
                    || stream.set_write_timeout(Some(WRITE_TIMEOUT)).is_err()
                {
                    continue;
                }
                let _ = stream.set_nodelay(true);
                shared
                    .events
                    .push(server, format!("client {peer} connected"));
                serve(stream);
                shared
                    .events
                    .push(server, format!("client {peer} disconnected"));
            }
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => std::thread::sleep(TICK),
            Err(e) => {
                shared.events.push(server, format!("accept failed: {e}"));
                listener = None;
            }
        }
    }
}

/// Reads records of type `D` until the client leaves, the server stops or the robot shuts down,
/// calling `handle` for each. A protocol error closes the connection.
fn read_records<D: Decode>(
    shared: &Shared,
    server: &'static str,
    stream: &mut TcpStream,
    keep_serving: impl Fn() -> bool,
    mut handle: impl FnMut(D, &mut TcpStream) -> io::Result<()>,
) {
    let mut decoder = StreamDecoder::<D>::new();
    while !shared.is_shut_down() && keep_serving() {
        match decoder.read_record(stream) {
            Ok(record) => {
                if handle(record, stream).is_err() {
                    return;
                }
            }
            Err(e) if e.is_timeout() => {}
            Err(StreamError::Closed { .. }) => return,
            Err(e) => {
                shared.events.push(server, format!("{e}; closing"));
                return;
            }
        }
    }
}

/// The Controller: `!select` toggles behaviours, `!set` stores settings. It sends no replies
/// (a client must not rely on them; the robot's are GUI messages).
pub(crate) fn serve_controller(shared: &Shared, mut stream: TcpStream) {
    let version = shared.config.version;
    read_records::<TextLine>(
        shared,
        "controller",
        &mut stream,
        || true,
        |line, _| {
            match ControllerCommand::parse(&line.0) {
                Ok(ControllerCommand::Select(name)) => {
                    let mut robot = shared.lock();
                    if let Some(kind) = robot.find(&name, version)
                        && robot.broken.contains(&kind)
                    {
                        drop(robot);
                        shared.events.push(
                            "controller",
                            format!(
                                "!select \"{name}\": the {} server is broken (injected fault), nothing done",
                                kind.name()
                            ),
                        );
                        return Ok(());
                    }
                    match robot.select(&name, version) {
                        Some((kind, running)) => {
                            let mut what = format!(
                                "!select \"{name}\": {} server {}",
                                kind.name(),
                                if running { "started" } else { "stopped" }
                            );
                            if kind == ServerKind::RawCam && running && !robot.camera_on_tcp() {
                                what.push_str(
                                    " (vision.rawcam.transport is not TCP: the fake robot serves TCP only, its port stays closed)",
                                );
                            }
                            if kind == ServerKind::Walk && !running {
                                robot.walk = [0.0; 3];
                                robot.walk_dirty = true;
                            }
                            drop(robot);
                            shared.events.push("controller", what);
                        }
                        None => shared.events.push(
                            "controller",
                            format!("!select \"{name}\": no such menu item now (nothing done)"),
                        ),
                    }
                }
                Ok(ControllerCommand::Set { key, value }) => {
                    shared.lock().set(&key, &value);
                    shared
                        .events
                        .push("controller", format!("!set {key}={value}"));
                }
                Ok(_) => {}
                Err(e) => shared.events.push("controller", format!("ignored: {e}")),
            }
            Ok(())
        },
    );
}

/// The e-stop: `start` releases (`off` is pushed on the change), `stop` engages (`on`),
/// `refresh` answers the state.
pub(crate) fn serve_estop(shared: &Shared, mut stream: TcpStream) {
    read_records::<EStopCommand>(
        shared,
        "e-stop",
        &mut stream,
        || shared.lock().running(ServerKind::EStop),
        |command, stream| {
            let reply = {
                let mut robot = shared.lock();
                let before = robot.estop_engaged;
                match command {
                    EStopCommand::Start => robot.estop_engaged = false,
                    EStopCommand::Stop => robot.estop_engaged = true,
                    EStopCommand::Refresh => {}
                }
                let changed = before != robot.estop_engaged;
                if changed && !robot.estop_engaged {
                    // Tekkotsu's e-stop lets go over FADE_OUT_TIME, holding the pose it froze.
                    robot.fade_until = shared.config.estop_fade.map(|fade| Instant::now() + fade);
                    robot.frozen_head = robot.applied_head;
                    robot.head_in_fade = false;
                }
                (changed || command == EStopCommand::Refresh).then_some(if robot.estop_engaged {
                    EStopState::On
                } else {
                    EStopState::Off
                })
            };
            if let Some(state) = reply {
                let bytes = state.to_bytes().unwrap_or_default();
                stream.write_all(&bytes)?;
            }
            Ok(())
        },
    );
}

/// The walk server: records set one axis each and are counted. Tekkotsu 5.x's WalkController
/// stops itself once a client that sent commands disconnects; the walk is zeroed either way.
pub(crate) fn serve_walk(shared: &Shared, mut stream: TcpStream) {
    let mut sent_any = false;
    read_records::<WalkRecord>(
        shared,
        "walk",
        &mut stream,
        || shared.lock().running(ServerKind::Walk),
        |record, _| {
            sent_any = true;
            let mut robot = shared.lock();
            match record {
                WalkRecord::Forward(v) => robot.walk[0] = v,
                WalkRecord::Strafe(v) => robot.walk[1] = v,
                WalkRecord::Rotate(v) => robot.walk[2] = v,
                WalkRecord::OptionButton { .. } => {}
            }
            robot.walk_dirty = true;
            robot.walk_records += 1;
            robot.last_walk_record = Some(Instant::now());
            shared.records.notify_all();
            Ok(())
        },
    );
    let mut robot = shared.lock();
    robot.walk = [0.0; 3];
    robot.walk_dirty = true;
    if sent_any && shared.config.version == super::TekkotsuVersion::Tekkotsu5 {
        if let Some(b) = robot.behaviours.get_mut(&ServerKind::Walk) {
            b.running = false;
        }
        drop(robot);
        shared.events.push(
            "walk",
            "WalkController stopped itself after its client left (Tekkotsu 5.x)",
        );
    }
}

/// The head server: records set one joint each and are counted. How the head then moves (held
/// at its target, or — 5.x — released there) is the clock's (`FakeAiboConfig::head_motion`).
pub(crate) fn serve_head(shared: &Shared, mut stream: TcpStream) {
    read_records::<HeadRecord>(
        shared,
        "head",
        &mut stream,
        || shared.lock().running(ServerKind::Head),
        |record, _| {
            let mut robot = shared.lock();
            match record {
                HeadRecord::Tilt(v) => robot.head[0] = v,
                HeadRecord::Pan(v) => robot.head[1] = v,
                HeadRecord::Nod(v) => robot.head[2] = v,
            }
            robot.head_dirty = true;
            robot.head_records += 1;
            shared.records.notify_all();
            Ok(())
        },
    );
}

/// An outgoing stream (world state, camera): writes each newer slot value; on the camera, a
/// server stopped through the Controller sends `CloseConnection` first, as RawCam does.
pub(crate) fn serve_stream(shared: &Shared, kind: ServerKind, mut stream: TcpStream) {
    let slot = match kind {
        ServerKind::RawCam => &shared.camera,
        _ => &shared.world_state,
    };
    let mut last_seq = 0;
    loop {
        if shared.is_shut_down() {
            return;
        }
        if !shared.listening(kind) {
            if kind == ServerKind::RawCam
                && let Ok(bytes) = CameraMessage::CloseConnection.to_bytes()
            {
                let _ = stream.write_all(&bytes);
            }
            return;
        }
        match slot.wait_for(last_seq, Duration::from_millis(20), |_| true) {
            Ok(Some((seq, bytes))) => {
                last_seq = seq;
                let fault = match kind {
                    ServerKind::RawCam => shared
                        .camera_fault
                        .lock()
                        .unwrap_or_else(|p| p.into_inner())
                        .take(),
                    _ => None,
                };
                if let Some(fault) = fault {
                    shared.events.push("camera", format!("injecting {fault:?}"));
                    if !play_fault(shared, &mut stream, fault, &bytes) {
                        return;
                    }
                    continue;
                }
                if let Err(e) = stream.write_all(&bytes) {
                    shared
                        .events
                        .push(kind.name(), format!("write failed ({e}); closing"));
                    return;
                }
            }
            Ok(None) => {
                if peer_closed(&stream) {
                    return;
                }
            }
            Err(_) => return,
        }
    }
}

/// Plays an injected camera fault on one frame's bytes; returns whether the connection stays
/// open.
fn play_fault(shared: &Shared, stream: &mut TcpStream, fault: CameraFault, frame: &[u8]) -> bool {
    let half = &frame[..frame.len() / 2];
    match fault {
        CameraFault::DropMidFrame => {
            let _ = stream.write_all(half);
            false
        }
        CameraFault::CutFrame => stream.write_all(&frame[..frame.len() * 2 / 3]).is_ok(),
        CameraFault::Garbage => {
            let garbage: Vec<u8> = (0..2048u32)
                .map(|i| (i.wrapping_mul(131) % 251) as u8)
                .collect();
            stream.write_all(&garbage).is_ok()
        }
        CameraFault::Stall(pause) => {
            let _ = stream.write_all(half);
            let until = Instant::now() + pause;
            while Instant::now() < until && !shared.is_shut_down() {
                std::thread::sleep(TICK);
            }
            false
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::client::FaultLog;
    use crate::robot_side::FakeAiboConfig;
    use std::sync::Arc;
    use std::sync::atomic::Ordering;

    #[test]
    fn a_stream_client_that_stops_reading_does_not_block_shutdown() {
        let shared = Arc::new(Shared::new(FakeAiboConfig::default(), FaultLog::new()));
        shared
            .lock()
            .behaviours
            .get_mut(&ServerKind::WorldState)
            .unwrap()
            .running = true;
        let listener = bind(SocketAddr::from(([127, 0, 0, 1], 0))).unwrap();
        let addr = listener.local_addr().unwrap();
        let server = {
            let shared = shared.clone();
            std::thread::spawn(move || {
                listen_loop(
                    &shared,
                    "world state",
                    addr,
                    Some(listener),
                    || shared.listening(ServerKind::WorldState),
                    |c| serve_stream(&shared, ServerKind::WorldState, c),
                )
            })
        };
        // Connected, and never read: 64 MiB of messages cannot all fit in the socket buffers.
        let _client = TcpStream::connect(addr).unwrap();
        for _ in 0..64 {
            shared.world_state.publish(vec![0u8; 1 << 20]);
            std::thread::sleep(Duration::from_millis(5));
        }
        shared.shutdown.store(true, Ordering::Relaxed);
        let (done_tx, done_rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let _ = server.join();
            let _ = done_tx.send(());
        });
        // Generous: the write timeout is 1 s; without one the server blocks for ever.
        assert!(
            done_rx.recv_timeout(Duration::from_secs(30)).is_ok(),
            "the server thread is still blocked in a write"
        );
    }
}
