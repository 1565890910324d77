//! [`FakeAibo`]: the servers, a body, and the clock that steps it — real time, or lockstep.

use std::io::Write;
use std::net::{IpAddr, Ipv4Addr, SocketAddr, TcpListener, TcpStream};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::body::{BodyError, BodyFrame, RobotBody};
use super::servers::{
    TICK, bind, listen_loop, serve_controller, serve_estop, serve_head, serve_stream, serve_walk,
};
use super::state::Shared;
use crate::Ports;
use crate::client::{FaultLog, LinkFault};
use crate::codec::{
    CameraImage, CameraMessage, ChannelBlock, ChannelPayload, Compression, Encode, Encoding,
    LOCKSTEP_PROTOCOL_VERSION, LockstepReply, LockstepRequest, NUM_BUTTONS, ServerKind, StepReport,
    StepStatus, ZenithImage, world_state_offsets,
};
use crate::stream::{StreamDecoder, StreamError};

/// How the fake robot's clock runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FakeMode {
    /// Real time, like the robot: a camera frame every 1/30 s, a world-state record every 32 ms.
    /// When a step takes longer than real time the robot slows down; no step is skipped.
    FreeRunning,
    /// One step per lockstep `STEP` request.
    Lockstep,
}

/// Which Tekkotsu's menu the Controller shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TekkotsuVersion {
    /// Tekkotsu 4.0 labels; the walk server keeps running after its client leaves.
    Tekkotsu4,
    /// Tekkotsu 5.x labels (as observed on the 5.04 host simulator, §7); the walk server stops
    /// itself after its client leaves.
    #[default]
    Tekkotsu5,
}

/// How the head server's motion treats its target once there.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HeadMotion {
    /// It keeps driving the joints to the target: a head pushed away goes back at once.
    Holds,
    /// It stops driving the joints once at the target (5.04's `HeadController`,
    /// `setHold(false)`, aibo-ers7.md §7): a head pushed away stays there until the next head
    /// record.
    #[default]
    ReleasesAtTarget,
}

/// A fault the camera server plays on the next frame it sends, as a wireless link might.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CameraFault {
    /// Send half the frame, then close the connection.
    DropMidFrame,
    /// Send the first two thirds of the frame, then carry on with the next one.
    CutFrame,
    /// Send 2 KiB of bytes that are not the protocol, then carry on.
    Garbage,
    /// Send half the frame, go silent for this long, then close the connection.
    Stall(Duration),
}

/// How to run a fake robot.
#[derive(Debug, Clone)]
pub struct FakeAiboConfig {
    /// Address to listen on (default: 127.0.0.1).
    pub listen: IpAddr,
    /// Ports (default: Tekkotsu's; shift with [`Ports::with_offset`]).
    pub ports: Ports,
    /// Real time or lockstep.
    pub mode: FakeMode,
    /// Which menu names the Controller knows (default: 5.x).
    pub version: TekkotsuVersion,
    /// Lockstep: how long a step request waits for the records it announces (default: 2 s).
    pub record_wait: Duration,
    /// The walk stops after this long without a walk record, as the walk server's dead-man
    /// timer does (default: 3 s; in lockstep counted in simulated time, 90 frames). `None` for a
    /// body that implements the dead-man itself (the simulator's walk does).
    pub walk_timeout: Option<Duration>,
    /// Camera frame period (default: 1/30 s).
    pub camera_period: Duration,
    /// World-state record period in free running (default: 32 ms).
    pub world_state_period: Duration,
    /// The filter-bank layer the frames claim (default: 4, the 208×160 layer of the ERS-7).
    pub camera_layer: i32,
    /// The e-stop's fade after a release (5.04's `FADE_OUT_TIME`, aibo-ers7.md §7): a head record
    /// that arrives this soon after the release loses to the pose the e-stop froze, which the
    /// head returns to when the fade ends (default: 400 ms; `None`: the release is immediate).
    pub estop_fade: Option<Duration>,
    /// Whether the head motion holds its target (default: released at the target, as 5.04).
    pub head_motion: HeadMotion,
}

impl Default for FakeAiboConfig {
    fn default() -> Self {
        Self {
            listen: IpAddr::V4(Ipv4Addr::LOCALHOST),
            ports: Ports::default(),
            mode: FakeMode::FreeRunning,
            version: TekkotsuVersion::default(),
            record_wait: Duration::from_secs(2),
            walk_timeout: Some(Duration::from_secs(3)),
            camera_period: Duration::from_nanos(1_000_000_000 / 30),
            world_state_period: Duration::from_millis(32),
            camera_layer: 4,
            estop_fade: Some(crate::client::ESTOP_FADE_OUT),
            head_motion: HeadMotion::ReleasesAtTarget,
        }
    }
}

impl FakeAiboConfig {
    /// The defaults with `version`'s menu and behaviour: for 5.x the e-stop's 400 ms fade and a
    /// head released at its target (as seen on 5.04); for 4.0 (not seen on a robot) an
    /// immediate release and a head that holds.
    pub fn for_version(version: TekkotsuVersion) -> Self {
        let five = version == TekkotsuVersion::Tekkotsu5;
        Self {
            version,
            estop_fade: five.then_some(crate::client::ESTOP_FADE_OUT),
            head_motion: if five {
                HeadMotion::ReleasesAtTarget
            } else {
                HeadMotion::Holds
            },
            ..Self::default()
        }
    }
}

/// A running fake robot.
pub struct FakeAibo {
    shared: Arc<Shared>,
    threads: Vec<JoinHandle<()>>,
    clock: Option<JoinHandle<Result<(), BodyError>>>,
}

/// Sensor frames per world-state record: Tekkotsu counts 8 ms sensor frames, four per 32 ms
/// update on the ERS-7 (`NumFrames = 4`); the record's frame number advances by this.
const SENSOR_FRAMES_PER_RECORD: u32 = 4;

impl FakeAibo {
    /// Binds the always-listening ports (Controller, e-stop, lockstep), starts every server
    /// thread and the clock. Fails when a port is taken.
    pub fn start(config: FakeAiboConfig, body: Box<dyn RobotBody>) -> Result<Self, BodyError> {
        let events = FaultLog::new();
        let listen = config.listen;
        let addr = move |port| SocketAddr::new(listen, port);
        let bind_now = |server: &str, port| {
            bind(addr(port)).map_err(|e| BodyError(format!("{server} port {}: {e}", addr(port))))
        };
        let controller = bind_now("controller", config.ports.controller)?;
        let estop = bind_now("e-stop", config.ports.estop)?;
        let lockstep = match config.mode {
            FakeMode::Lockstep => Some(bind_now("lockstep", config.ports.lockstep)?),
            FakeMode::FreeRunning => None,
        };
        let shared = Arc::new(Shared::new(config.clone(), events));
        let mut threads = Vec::new();
        let spawn = |name: &str, f: Box<dyn FnOnce(&Shared) + Send>| {
            let s = shared.clone();
            std::thread::Builder::new()
                .name(name.into())
                .spawn(move || f(&s))
                .map_err(|e| BodyError(format!("starting {name}: {e}")))
        };
        let ports = config.ports;
        threads.push(spawn(
            "fake-aibo-controller",
            Box::new(move |s| {
                listen_loop(
                    s,
                    "controller",
                    addr(ports.controller),
                    Some(controller),
                    || true,
                    |c| serve_controller(s, c),
                )
            }),
        )?);
        threads.push(spawn(
            "fake-aibo-estop",
            Box::new(move |s| {
                listen_loop(
                    s,
                    "e-stop",
                    addr(ports.estop),
                    Some(estop),
                    || s.listening(ServerKind::EStop),
                    |c| serve_estop(s, c),
                )
            }),
        )?);
        threads.push(spawn(
            "fake-aibo-walk",
            Box::new(move |s| {
                listen_loop(
                    s,
                    "walk",
                    addr(ports.walk),
                    None,
                    || s.listening(ServerKind::Walk),
                    |c| serve_walk(s, c),
                )
            }),
        )?);
        threads.push(spawn(
            "fake-aibo-head",
            Box::new(move |s| {
                listen_loop(
                    s,
                    "head",
                    addr(ports.head),
                    None,
                    || s.listening(ServerKind::Head),
                    |c| serve_head(s, c),
                )
            }),
        )?);
        threads.push(spawn(
            "fake-aibo-world-state",
            Box::new(move |s| {
                listen_loop(
                    s,
                    "world state",
                    addr(ports.world_state),
                    None,
                    || s.listening(ServerKind::WorldState),
                    |c| serve_stream(s, ServerKind::WorldState, c),
                )
            }),
        )?);
        threads.push(spawn(
            "fake-aibo-camera",
            Box::new(move |s| {
                listen_loop(
                    s,
                    "camera",
                    addr(ports.camera),
                    None,
                    || s.listening(ServerKind::RawCam),
                    |c| serve_stream(s, ServerKind::RawCam, c),
                )
            }),
        )?);
        let clock_shared = shared.clone();
        let clock = match lockstep {
            Some(listener) => std::thread::Builder::new()
                .name("fake-aibo-lockstep".into())
                .spawn(move || run_lockstep(&clock_shared, listener, body)),
            None => std::thread::Builder::new()
                .name("fake-aibo-clock".into())
                .spawn(move || run_free(&clock_shared, body)),
        }
        .map_err(|e| BodyError(format!("starting the clock: {e}")))?;
        Ok(Self {
            shared,
            threads,
            clock: Some(clock),
        })
    }

    /// What happened since the last call: connections, selects, settings, protocol errors.
    pub fn take_events(&self) -> Vec<LinkFault> {
        self.shared.events.take().0
    }

    /// Makes the camera server play `fault` on the next frame it sends.
    pub fn inject_camera_fault(&self, fault: CameraFault) {
        *self
            .shared
            .camera_fault
            .lock()
            .unwrap_or_else(|p| p.into_inner()) = Some(fault);
    }

    /// Moves the head to `values` (head-server wire values: tilt, pan, nod) at the next step,
    /// as a hand or a bump would: a holding head motion ([`HeadMotion::Holds`]) drives it back
    /// to its target on the step after; one released at its target leaves it there until the
    /// next head record.
    pub fn push_head(&self, values: [f32; 3]) {
        self.shared.lock().head_push = Some(values);
    }

    /// Sets button `index` (`world_state_offsets::BUTTON_*`) to `value` in every world-state
    /// record sent from now on, over what the body reports; `None` gives it back to the body.
    /// In free running the next record (within 32 ms) carries it; in lockstep, the next step's.
    pub fn set_button(&self, index: usize, value: Option<f32>) {
        if index < NUM_BUTTONS {
            self.shared.lock().buttons[index] = value;
            self.shared.events.push(
                "world state",
                format!("button {index} set to {value:?} (injected)"),
            );
        }
    }

    /// Presses (1.0, full scale) or releases (0.0) the head button, as a person would: what
    /// the operator does to say the robot stands at the start.
    pub fn press_head_button(&self, pressed: bool) {
        let value = if pressed { 1.0 } else { 0.0 };
        self.set_button(world_state_offsets::BUTTON_HEAD, Some(value));
    }

    /// Makes `kind`'s server stop and never start again (as if its behaviour crashed): its port
    /// closes, connected clients are dropped, and selecting it does nothing.
    pub fn break_server(&self, kind: ServerKind) {
        let mut robot = self.shared.lock();
        robot.broken.insert(kind);
        if let Some(b) = robot.behaviours.get_mut(&kind) {
            b.running = false;
        }
        drop(robot);
        self.shared.events.push(
            kind.name(),
            "broken (injected fault): the port stays closed",
        );
    }

    /// Whether the clock is still running (it stops when the body fails).
    pub fn is_running(&self) -> bool {
        self.clock.as_ref().is_some_and(|c| !c.is_finished())
    }

    /// Waits until the clock stops (the body failed, or [`shutdown`](Self::shutdown) from
    /// another handle), then stops everything; returns the body's error if it failed.
    pub fn wait(mut self) -> Result<(), BodyError> {
        let result = match self.clock.take() {
            Some(c) => c
                .join()
                .unwrap_or_else(|_| Err(BodyError("the clock thread panicked".into()))),
            None => Ok(()),
        };
        self.stop_threads();
        result
    }

    /// Stops every thread and closes every port.
    pub fn shutdown(mut self) {
        self.stop_threads();
    }

    fn stop_threads(&mut self) {
        self.shared
            .shutdown
            .store(true, std::sync::atomic::Ordering::Relaxed);
        if let Some(c) = self.clock.take() {
            let _ = c.join();
        }
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

impl Drop for FakeAibo {
    fn drop(&mut self) {
        self.stop_threads();
    }
}

/// Applies the commands that arrived since the last step to the body. While the e-stop is
/// engaged the walk is held at zero and head commands wait; after `walk_timeout` without a walk
/// record (`walk_timed_out`), the walk is zeroed as the walk server's dead-man does. When the
/// e-stop's fade ends, a head command that came inside it gives way to the frozen pose; a pushed
/// head is applied, and with a holding head motion the target again on the next step.
fn apply_commands(
    shared: &Shared,
    body: &mut dyn RobotBody,
    held: &mut bool,
    walk_timed_out: bool,
) -> Result<(), BodyError> {
    let mut notes: Vec<String> = Vec::new();
    let (walk, head) = {
        let mut robot = shared.lock();
        if walk_timed_out && robot.walk != [0.0; 3] {
            robot.walk = [0.0; 3];
            robot.walk_dirty = true;
            drop(robot);
            shared.events.push(
                "walk",
                "no walk record for 3 s: the walk stopped (dead-man timer)",
            );
            robot = shared.lock();
        }
        if robot.estop_engaged {
            let stop = (!*held).then_some([0.0; 3]);
            *held = true;
            (stop, None)
        } else {
            let walk = (robot.walk_dirty || *held).then_some(robot.walk);
            let mut head = robot.head_dirty.then_some(robot.head);
            robot.walk_dirty = false;
            robot.head_dirty = false;
            *held = false;
            let holds = shared.config.head_motion == HeadMotion::Holds;
            if let Some(until) = robot.fade_until {
                if Instant::now() < until {
                    robot.head_in_fade |= head.is_some();
                } else {
                    robot.fade_until = None;
                    if std::mem::take(&mut robot.head_in_fade) {
                        head = Some(robot.frozen_head);
                        robot.head_dirty = holds;
                        notes.push(
                            "a head command inside the e-stop's fade lost to the pose it froze"
                                .into(),
                        );
                    }
                }
            }
            if let Some(push) = robot.head_push.take() {
                head = Some(push);
                robot.head_dirty = holds;
                notes.push(format!("head pushed to {push:?} (injected)"));
            }
            if let Some(h) = head {
                robot.applied_head = h;
            }
            (walk, head)
        }
    };
    for note in notes {
        shared.events.push("head", note);
    }
    if let Some(w) = walk {
        body.apply_walk(w)?;
    }
    if let Some(h) = head {
        body.apply_head(h)?;
    }
    Ok(())
}

/// Encodes a body frame as the camera server sends it, following the camera settings: one raw
/// Y block for `grayscale`, Y plus neutral U and V blocks for `color`. JPEG compression is not
/// offered (frames go out raw; an event says so once). The frame's image is moved into the
/// message.
fn camera_bytes(shared: &Shared, frame: &mut BodyFrame, jpeg_noted: &mut bool) -> Option<Vec<u8>> {
    let image = frame.image.take()?;
    let (single, jpeg) = {
        let robot = shared.lock();
        (
            robot.camera_single_channel(),
            matches!(robot.setting("vision.rawcam.compression"), "jpeg" | "1"),
        )
    };
    if jpeg && !*jpeg_noted {
        *jpeg_noted = true;
        shared.events.push(
            "camera",
            "vision.rawcam.compression is jpeg: the fake robot sends raw frames only",
        );
    }
    let layer = shared.config.camera_layer;
    let message = if single {
        CameraImage::raw_luminance(
            image.width,
            image.height,
            layer,
            frame.timestamp_ms,
            frame.camera_frame,
            image.pixels,
        )
    } else {
        let block = |channel, pixels| ChannelBlock {
            width: image.width,
            height: image.height,
            layer,
            channel,
            payload: ChannelPayload::Raw(pixels),
        };
        let neutral = vec![128u8; image.pixels.len()];
        CameraImage {
            encoding: Encoding::Color,
            compression: Compression::None,
            width: image.width,
            height: image.height,
            timestamp_ms: frame.timestamp_ms,
            frame: frame.camera_frame,
            blocks: vec![
                block(0, image.pixels),
                block(1, neutral.clone()),
                block(2, neutral),
            ],
        }
    };
    match CameraMessage::Image(message).to_bytes() {
        Ok(bytes) => Some(bytes),
        Err(e) => {
            shared.events.push("camera", format!("frame not sent: {e}"));
            None
        }
    }
}

fn world_state_bytes(
    shared: &Shared,
    frame: &BodyFrame,
    timestamp_ms: u32,
    sensor_frame: u32,
) -> Vec<u8> {
    let mut record = frame.world_state.clone();
    record.timestamp_ms = timestamp_ms;
    record.frame = sensor_frame;
    let buttons = shared.lock().buttons;
    for (slot, set) in record.buttons.iter_mut().zip(buttons) {
        if let Some(v) = set {
            *slot = v;
        }
    }
    record.to_bytes().unwrap_or_default()
}

/// The real-time clock: camera steps every `camera_period`, world-state records every
/// `world_state_period` (carrying the newest frame's sensors), both on simulated time that
/// follows the wall clock. When the body is slower than real time, simulated time falls behind
/// and stays behind: no step is skipped.
fn run_free(shared: &Shared, mut body: Box<dyn RobotBody>) -> Result<(), BodyError> {
    let camera_ns = shared.config.camera_period.as_nanos().max(1) as u64;
    let ws_ns = shared.config.world_state_period.as_nanos().max(1) as u64;
    let mut origin = Instant::now();
    let (mut frames, mut records) = (0u64, 0u64);
    let mut newest: Option<BodyFrame> = None;
    let mut held = false;
    let mut jpeg_noted = false;
    while !shared.is_shut_down() {
        let camera_t = frames * camera_ns;
        let ws_t = records * ws_ns;
        let (is_camera, t) = if camera_t <= ws_t || newest.is_none() {
            (true, camera_t)
        } else {
            (false, ws_t)
        };
        let due = origin + Duration::from_nanos(t);
        while !shared.is_shut_down() {
            let now = Instant::now();
            if now >= due {
                break;
            }
            std::thread::sleep((due - now).min(TICK * 4));
        }
        if is_camera {
            let timed_out = shared.config.walk_timeout.is_some_and(|limit| {
                shared
                    .lock()
                    .last_walk_record
                    .is_some_and(|at| at.elapsed() >= limit)
            });
            apply_commands(shared, body.as_mut(), &mut held, timed_out)?;
            let mut frame = body.step()?;
            if let Some(bytes) = camera_bytes(shared, &mut frame, &mut jpeg_noted) {
                shared.camera.publish(bytes);
            }
            newest = Some(frame);
            frames += 1;
            // Behind schedule: move the origin so simulated time slows down instead of
            // skipping steps to catch up.
            let next_due = origin + Duration::from_nanos(frames * camera_ns);
            let now = Instant::now();
            if now > next_due {
                origin += now - next_due;
            }
        } else if let Some(frame) = &newest {
            let timestamp_ms = (ws_t / 1_000_000) as u32;
            let sensor_frame = (records as u32).wrapping_mul(SENSOR_FRAMES_PER_RECORD);
            shared.world_state.publish(world_state_bytes(
                shared,
                frame,
                timestamp_ms,
                sensor_frame,
            ));
            records += 1;
        }
    }
    Ok(())
}

/// The lockstep clock: serves one lockstep client at a time; each `STEP` waits for the records
/// it announces, applies them, steps the body and publishes the frame and one world-state
/// record (with the frame's timestamp) before replying.
fn run_lockstep(
    shared: &Shared,
    listener: TcpListener,
    mut body: Box<dyn RobotBody>,
) -> Result<(), BodyError> {
    let mut session = LockstepSession {
        steps_done: 0,
        sensor_steps: 0,
        last: None,
        held: false,
        jpeg_noted: false,
        frames_since_walk_record: 0,
        walk_records_at_last_step: 0,
    };
    let addr = listener
        .local_addr()
        .map_err(|e| BodyError(format!("lockstep port: {e}")))?;
    let mut failure: Option<BodyError> = None;
    listen_loop(
        shared,
        "lockstep",
        addr,
        Some(listener),
        || true,
        |stream| {
            if failure.is_none()
                && let Err(e) = serve_lockstep(shared, stream, body.as_mut(), &mut session)
            {
                shared
                    .events
                    .push("lockstep", format!("simulation failed: {e}"));
                failure = Some(e);
                shared
                    .shutdown
                    .store(true, std::sync::atomic::Ordering::Relaxed);
            }
        },
    );
    match failure {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

struct LockstepSession {
    /// Steps of this episode (since the start or the last `RSET`).
    steps_done: u64,
    /// Steps of the whole session, which number the world-state records: they never repeat
    /// across episodes, so a record of the last episode cannot pass for one of this.
    sensor_steps: u64,
    /// The last step, for resends.
    last: Option<LastStep>,
    held: bool,
    jpeg_noted: bool,
    frames_since_walk_record: u64,
    walk_records_at_last_step: u64,
}

/// A step's report and the messages it published, shared with the stream servers' slots.
struct LastStep {
    report: StepReport,
    camera: Option<Arc<Vec<u8>>>,
    world_state: Arc<Vec<u8>>,
}

fn serve_lockstep(
    shared: &Shared,
    mut stream: TcpStream,
    body: &mut dyn RobotBody,
    session: &mut LockstepSession,
) -> Result<(), BodyError> {
    let mut decoder = StreamDecoder::<LockstepRequest>::new();
    while !shared.is_shut_down() {
        let request = match decoder.read_record(&mut stream) {
            Ok(r) => r,
            Err(e) if e.is_timeout() => continue,
            Err(StreamError::Closed { .. }) => return Ok(()),
            Err(e) => {
                shared.events.push("lockstep", format!("{e}; closing"));
                return Ok(());
            }
        };
        let reply = match request {
            LockstepRequest::Hello { .. } => Ok(LockstepReply::Hello {
                version: LOCKSTEP_PROTOCOL_VERSION,
                linear_luminance: session
                    .last
                    .as_ref()
                    .is_none_or(|last| last.report.linear_luminance),
                offers_reset: body.can_reset(),
                offers_zenith: body.has_zenith(),
            }),
            LockstepRequest::Reset {
                seed,
                experiment,
                walk_records,
                head_records,
            } => reset(
                shared,
                body,
                session,
                (seed, experiment),
                walk_records,
                head_records,
            ),
            LockstepRequest::Zenith => zenith(body, session),
            LockstepRequest::Step {
                steps,
                walk_records,
                head_records,
            } => step(shared, body, session, steps, walk_records, head_records)
                .map(LockstepReply::Step),
        };
        let (reply, result) = match reply {
            Ok(r) => (r, Ok(())),
            Err(e) => (LockstepReply::Failed(e.0.clone()), Err(e)),
        };
        let bytes = reply.to_bytes().unwrap_or_default();
        if stream.write_all(&bytes).is_err() {
            return result;
        }
        result?;
    }
    Ok(())
}

/// Waits (up to `record_wait`) until the announced records have arrived; returns the counts
/// received and whether they reached the announced ones.
fn wait_for_records(shared: &Shared, walk_records: u64, head_records: u64) -> (u64, u64, bool) {
    let deadline = Instant::now() + shared.config.record_wait;
    let mut robot = shared.lock();
    loop {
        if robot.walk_records >= walk_records && robot.head_records >= head_records {
            break (robot.walk_records, robot.head_records, true);
        }
        let now = Instant::now();
        if now >= deadline || shared.is_shut_down() {
            break (robot.walk_records, robot.head_records, false);
        }
        robot = shared
            .records
            .wait_timeout(robot, deadline - now)
            .unwrap_or_else(|p| p.into_inner())
            .0;
    }
}

/// `RSET`: once the announced records are in, drops the commands not yet applied (they were
/// meant for the episode that ends), zeroes the walk (the new body stands), restarts the body
/// and the episode's step count; the session's world-state numbering goes on.
fn reset(
    shared: &Shared,
    body: &mut dyn RobotBody,
    session: &mut LockstepSession,
    (seed, experiment): (u64, u32),
    walk_records: u64,
    head_records: u64,
) -> Result<LockstepReply, BodyError> {
    if !body.can_reset() {
        return Ok(LockstepReply::Denied(
            "this fake robot's body cannot restart an episode".into(),
        ));
    }
    let (walk_received, head_received, arrived) =
        wait_for_records(shared, walk_records, head_records);
    if !arrived {
        shared.events.push(
            "lockstep",
            format!(
                "reset: records missing after {}: walk {walk_received}/{walk_records}, head {head_received}/{head_records} (dropped with the episode anyway)",
                crate::client::seconds(shared.config.record_wait)
            ),
        );
    }
    {
        let mut robot = shared.lock();
        robot.walk = [0.0; 3];
        robot.walk_dirty = false;
        robot.head_dirty = false;
        robot.head_push = None;
    }
    body.reset(seed, experiment)?;
    session.steps_done = 0;
    session.last = None;
    session.frames_since_walk_record = 0;
    session.walk_records_at_last_step = walk_received;
    shared.events.push(
        "lockstep",
        format!("reset: episode of seed {seed}, experiment {experiment}"),
    );
    Ok(LockstepReply::Reset {
        seed,
        experiment,
        walk_records: walk_received,
        head_records: head_received,
    })
}

/// `ZNTH`: the body's zenith view now, or a refusal when it renders none (or too large a one).
fn zenith(body: &mut dyn RobotBody, session: &LockstepSession) -> Result<LockstepReply, BodyError> {
    if !body.has_zenith() {
        return Ok(LockstepReply::Denied(
            "this fake robot renders no zenith view (started without a renderer)".into(),
        ));
    }
    let Some(view) = body.zenith()? else {
        return Ok(LockstepReply::Denied(
            "this fake robot's body rendered no zenith view".into(),
        ));
    };
    let image = ZenithImage {
        steps_done: session.steps_done,
        width: view.width,
        height: view.height,
        rgb: view.pixels,
    };
    Ok(match image.check() {
        Ok(()) => LockstepReply::Zenith(image),
        Err(e) => LockstepReply::Denied(format!("the zenith view cannot be sent: {e}")),
    })
}

fn step(
    shared: &Shared,
    body: &mut dyn RobotBody,
    session: &mut LockstepSession,
    steps: u64,
    walk_records: u64,
    head_records: u64,
) -> Result<StepReport, BodyError> {
    // Wait for the records the client has written on the other sockets.
    let (walk_applied, head_applied, arrived) =
        wait_for_records(shared, walk_records, head_records);
    let counts = (walk_applied, head_applied);
    if !arrived {
        shared.events.push(
            "lockstep",
            format!(
                "records missing after {}: walk {walk_applied}/{walk_records}, head {head_applied}/{head_records}",
                crate::client::seconds(shared.config.record_wait)
            ),
        );
        let last = session.last.as_ref().map(|last| last.report);
        return Ok(report(
            StepStatus::RecordsMissing,
            last.as_ref(),
            session.steps_done,
            counts,
        ));
    }
    if steps == session.steps_done + 1 {
        // Simulated-time dead-man: frames since the last walk record.
        if walk_applied > session.walk_records_at_last_step {
            session.frames_since_walk_record = 0;
        } else {
            session.frames_since_walk_record += 1;
        }
        session.walk_records_at_last_step = walk_applied;
        let timed_out = shared.config.walk_timeout.is_some_and(|limit| {
            let frames = limit.as_nanos() / shared.config.camera_period.as_nanos().max(1);
            session.frames_since_walk_record >= (frames as u64).max(1)
        });
        apply_commands(shared, body, &mut session.held, timed_out)?;
        let mut frame = body.step()?;
        session.steps_done += 1;
        session.sensor_steps += 1;
        let sensor_frame = (session.sensor_steps as u32).wrapping_mul(SENSOR_FRAMES_PER_RECORD);
        let camera = camera_bytes(shared, &mut frame, &mut session.jpeg_noted).map(Arc::new);
        let ws = Arc::new(world_state_bytes(
            shared,
            &frame,
            frame.timestamp_ms,
            sensor_frame,
        ));
        let mut r = report(StepStatus::Stepped, None, session.steps_done, counts);
        r.camera_frame = frame.camera_frame;
        r.world_state_frame = sensor_frame;
        r.timestamp_ms = frame.timestamp_ms;
        r.linear_luminance = frame.linear_luminance;
        r.has_image = camera.is_some();
        r.truth = frame.truth;
        publish(shared, camera.as_ref(), &ws);
        session.last = Some(LastStep {
            report: r,
            camera,
            world_state: ws,
        });
        Ok(r)
    } else if steps == session.steps_done
        && let Some(last) = &session.last
    {
        publish(shared, last.camera.as_ref(), &last.world_state);
        let last = last.report;
        Ok(report(
            StepStatus::Resent,
            Some(&last),
            session.steps_done,
            counts,
        ))
    } else {
        let last = session.last.as_ref().map(|last| last.report);
        Ok(report(
            StepStatus::OutOfOrder,
            last.as_ref(),
            session.steps_done,
            counts,
        ))
    }
}

/// A report with `status`, the counts and steps done, and otherwise `last`'s fields (or zeros).
fn report(
    status: StepStatus,
    last: Option<&StepReport>,
    steps_done: u64,
    (walk_applied, head_applied): (u64, u64),
) -> StepReport {
    let mut r = last.copied().unwrap_or(StepReport {
        status,
        steps_done: 0,
        camera_frame: 0,
        world_state_frame: 0,
        timestamp_ms: 0,
        truth: None,
        linear_luminance: true,
        has_image: false,
        walk_records_applied: 0,
        head_records_applied: 0,
    });
    r.status = status;
    r.steps_done = steps_done;
    r.walk_records_applied = walk_applied;
    r.head_records_applied = head_applied;
    r
}

fn publish(shared: &Shared, camera: Option<&Arc<Vec<u8>>>, world_state: &Arc<Vec<u8>>) {
    if let Some(bytes) = camera {
        shared.camera.publish_shared(bytes.clone());
    }
    shared.world_state.publish_shared(world_state.clone());
}
