//! [`AiboLink`]: the whole PC side of one robot, free running (a real Aibo, or the fake one in
//! real time) or in lockstep with the fake robot.
//!
//! Bring-up, in order: the e-stop released (`start`, wait for `off`; this also waits for a robot
//! that is still booting), the lockstep session (or, in [`LinkMode::Auto`], one attempt at it),
//! the camera settings through the Controller (`!set`), then the world-state and camera readers
//! and the walk and head senders, each starting its server through the Controller if its port is
//! closed.

use std::net::{IpAddr, SocketAddr, ToSocketAddrs};
use std::sync::Arc;
use std::time::{Duration, Instant};

use super::connect::Endpoint;
use super::controller::{CameraSetup, ServerStarter};
use super::error::LinkError;
use super::estop::EStopClient;
use super::faults::{FaultLog, LinkFault};
use super::lockstep::LockstepClient;
use super::reader::{CameraReader, WorldStateReader};
use super::sender::{CommandKind, CommandSender, SyncCommandSender};
use super::timeouts::{LinkTimeouts, seconds};
use crate::Ports;
use crate::codec::{
    CameraImage, MenuFlavour, ServerKind, StepStatus, Truth, WorldState, ZenithImage,
};

/// How the link runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkMode {
    /// The robot runs in real time; each observation is the newest complete frame.
    FreeRunning,
    /// The fake robot steps one frame per observation (its lockstep extension).
    Lockstep,
    /// Lockstep if the robot offers it (only the fake robot does), free running otherwise.
    /// Decided after the e-stop port answers, with one attempt on the lockstep port whose
    /// connection is then kept (no probe connection ever occupies a one-client server).
    Auto,
}

/// Everything needed to bring a robot up.
#[derive(Debug, Clone)]
pub struct LinkConfig {
    /// The robot's host name or address.
    pub host: String,
    /// Its ports (default: Tekkotsu's, shifted by any `--port-offset`).
    pub ports: Ports,
    /// Timeouts and deadlines.
    pub timeouts: LinkTimeouts,
    /// Which menu names start servers (default: both 5.x and 4.0).
    pub flavour: MenuFlavour,
    /// Free running or lockstep.
    pub mode: LinkMode,
    /// Send the camera settings (`!set vision.rawcam.…`) before starting the camera server
    /// (default: true).
    pub configure_camera: bool,
    /// Release the e-stop at startup (default: true; the ERS-7 boots with it engaged).
    pub release_estop: bool,
}

impl LinkConfig {
    /// A configuration with the defaults for `host`.
    pub fn new(host: impl Into<String>, mode: LinkMode) -> Self {
        Self {
            host: host.into(),
            ports: Ports::default(),
            timeouts: LinkTimeouts::default(),
            flavour: MenuFlavour::default(),
            mode,
            configure_camera: true,
            release_estop: true,
        }
    }
}

/// One observation as the link carries it: a complete camera frame and the newest world state.
#[derive(Debug, Clone)]
pub struct LinkObservation {
    /// The camera frame number (the image's, or in lockstep the step's).
    pub camera_frame: u32,
    /// The camera image (`None` only in lockstep with a fake robot whose body renders nothing).
    pub image: Option<Arc<CameraImage>>,
    /// The world-state record paired with it.
    pub world_state: Arc<WorldState>,
    /// Ground truth (lockstep with the fake robot only).
    pub truth: Option<Truth>,
    /// Whether the image is linear luminance (lockstep) rather than the camera's gamma-coded Y.
    pub linear_luminance: bool,
}

enum Commands {
    Free {
        walk: CommandSender,
        head: CommandSender,
    },
    Lockstep {
        walk: Box<SyncCommandSender>,
        head: Box<SyncCommandSender>,
        session: Box<LockstepClient>,
        steps: u64,
        /// Camera and world-state slot sequence numbers at the last reset: what arrived up to
        /// then belongs to an earlier episode (whose frame numbers the new one repeats).
        camera_after: u64,
        world_state_after: u64,
    },
}

/// The PC side of one robot.
pub struct AiboLink {
    timeouts: LinkTimeouts,
    faults: FaultLog,
    starter: Arc<ServerStarter>,
    estop: EStopClient,
    world_state: WorldStateReader,
    camera: CameraReader,
    commands: Commands,
    /// The camera slot sequence number of the last frame handed out (free running only).
    last_camera_seq: u64,
}

fn resolve(host: &str, port: u16) -> Result<IpAddr, LinkError> {
    let mut addrs = (host, port)
        .to_socket_addrs()
        .map_err(|e| LinkError::Resolve {
            host: host.to_owned(),
            message: e.to_string(),
        })?;
    addrs
        .next()
        .map(|a| a.ip())
        .ok_or_else(|| LinkError::Resolve {
            host: host.to_owned(),
            message: "no address".into(),
        })
}

impl AiboLink {
    /// Brings the robot up (see the module docs). Fails with a clear error when a server cannot
    /// be reached within the reconnection deadline.
    pub fn connect(config: LinkConfig) -> Result<Self, LinkError> {
        let ip = resolve(&config.host, config.ports.controller)?;
        let t = config.timeouts;
        let faults = FaultLog::new();
        let endpoint = |server, port, kind| Endpoint {
            server,
            addr: SocketAddr::new(ip, port),
            kind,
        };
        let starter = Arc::new(ServerStarter::new(
            SocketAddr::new(ip, config.ports.controller),
            t,
            config.flavour,
            config
                .configure_camera
                .then(CameraSetup::tcp_raw_luminance_208x160),
            faults.clone(),
        ));
        let estop = EStopClient::connect(
            endpoint("e-stop", config.ports.estop, Some(ServerKind::EStop)),
            t,
            Some(starter.clone()),
            faults.clone(),
            config.release_estop,
        )?;
        let lockstep_ep = endpoint("lockstep", config.ports.lockstep, None);
        let session = match config.mode {
            LinkMode::FreeRunning => None,
            LinkMode::Lockstep => Some(LockstepClient::connect(lockstep_ep, t, faults.clone())?),
            LinkMode::Auto => LockstepClient::try_connect(lockstep_ep, t, faults.clone())?,
        };
        let lockstep = session.is_some();
        starter.configure_camera();
        let stall = (!lockstep).then_some(t.stall_timeout);
        let world_state = WorldStateReader::spawn(
            endpoint(
                "world state",
                config.ports.world_state,
                Some(ServerKind::WorldState),
            ),
            t,
            Some(starter.clone()),
            faults.clone(),
            stall,
        )?;
        let camera = CameraReader::spawn(
            endpoint("camera", config.ports.camera, Some(ServerKind::RawCam)),
            t,
            Some(starter.clone()),
            faults.clone(),
            stall,
        )?;
        let walk_ep = endpoint("walk", config.ports.walk, Some(ServerKind::Walk));
        let head_ep = endpoint("head", config.ports.head, Some(ServerKind::Head));
        let commands = if let Some(session) = session {
            let walk = SyncCommandSender::connect(
                CommandKind::Walk,
                walk_ep,
                t,
                Some(starter.clone()),
                faults.clone(),
            )?;
            let head = SyncCommandSender::connect(
                CommandKind::Head,
                head_ep,
                t,
                Some(starter.clone()),
                faults.clone(),
            )?;
            Commands::Lockstep {
                walk: Box::new(walk),
                head: Box::new(head),
                session: Box::new(session),
                steps: 0,
                camera_after: 0,
                world_state_after: 0,
            }
        } else {
            Commands::Free {
                walk: CommandSender::spawn(
                    CommandKind::Walk,
                    walk_ep,
                    t,
                    Some(starter.clone()),
                    faults.clone(),
                )?,
                head: CommandSender::spawn(
                    CommandKind::Head,
                    head_ep,
                    t,
                    Some(starter.clone()),
                    faults.clone(),
                )?,
            }
        };
        // One client per server: leave the Controller free (e.g. for a person's ControllerGUI);
        // the starter reconnects if a server has to be started again.
        starter.release_connection();
        // No motion command before the e-stop has let go of the joints (its 400 ms fade).
        if let Some(released_at) = estop.released_at() {
            let settle = released_at + t.estop_release_wait;
            let now = Instant::now();
            if settle > now {
                std::thread::sleep(settle - now);
            }
        }
        Ok(Self {
            timeouts: t,
            faults,
            starter,
            estop,
            world_state,
            camera,
            commands,
            last_camera_seq: 0,
        })
    }

    /// Sends a walk command (forward, strafe, turn; normalised to [−1, 1]).
    pub fn send_walk(&mut self, values: [f32; 3]) -> Result<(), LinkError> {
        match &mut self.commands {
            Commands::Free { walk, .. } => walk.send(values),
            Commands::Lockstep { walk, .. } => walk.send(values),
        }
    }

    /// Sends a head command (tilt, pan, nod; head-server wire values).
    pub fn send_head(&mut self, values: [f32; 3]) -> Result<(), LinkError> {
        match &mut self.commands {
            Commands::Free { head, .. } => head.send(values),
            Commands::Lockstep { head, .. } => head.send(values),
        }
    }

    /// The next observation: in lockstep, one frame further; free running, the newest complete
    /// frame newer than the last one returned, paired with the newest world state.
    pub fn next_observation(&mut self) -> Result<LinkObservation, LinkError> {
        match &mut self.commands {
            Commands::Free { .. } => self.next_free(),
            Commands::Lockstep { .. } => self.next_lockstep(),
        }
    }

    fn next_free(&mut self) -> Result<LinkObservation, LinkError> {
        let wait = self.timeouts.reconnect_deadline + self.timeouts.stall_timeout;
        let (seq, image) = self
            .camera
            .latest()
            .wait_for(self.last_camera_seq, wait, |_| true)?
            .ok_or(LinkError::Timeout {
                server: "camera",
                what: "frame",
                waited: wait,
            })?;
        self.last_camera_seq = seq;
        // The world state that goes with the frame: the first one stamped at or after it (the
        // robot stamps both from one clock; IR readings older than the image would let a
        // forward walk creep closer to a wall than the frame shows), waiting up to 50 ms (a
        // world-state period and a half); failing that, the newest there is.
        let t = image.timestamp_ms;
        let at_or_after = |w: &WorldState| w.timestamp_ms.wrapping_sub(t) as i32 >= 0;
        let paired =
            self.world_state
                .latest()
                .wait_for(0, Duration::from_millis(50), at_or_after)?;
        let world_state = match paired {
            Some((_, w)) => w,
            None => {
                self.world_state
                    .latest()
                    .wait_for(0, wait, |_| true)?
                    .ok_or(LinkError::Timeout {
                        server: "world state",
                        what: "record",
                        waited: wait,
                    })?
                    .1
            }
        };
        Ok(LinkObservation {
            camera_frame: image.frame,
            image: Some(image),
            world_state,
            truth: None,
            linear_luminance: false,
        })
    }

    fn next_lockstep(&mut self) -> Result<LinkObservation, LinkError> {
        let Commands::Lockstep {
            walk,
            head,
            session,
            steps,
            camera_after,
            world_state_after,
        } = &mut self.commands
        else {
            return Err(LinkError::Lockstep("not in lockstep".into()));
        };
        let target = *steps + 1;
        let give_up = Instant::now() + self.timeouts.reconnect_deadline;
        loop {
            let report = session.step(target, walk.records_written(), head.records_written())?;
            match report.status {
                StepStatus::Stepped | StepStatus::Resent => {
                    let wait = self.timeouts.frame_timeout;
                    let image = if report.has_image {
                        self.camera
                            .latest()
                            .wait_for(*camera_after, wait, |i| i.frame == report.camera_frame)?
                            .map(Some)
                    } else {
                        Some(None)
                    };
                    let world_state =
                        self.world_state
                            .latest()
                            .wait_for(*world_state_after, wait, |w| {
                                w.frame == report.world_state_frame
                            })?;
                    if let (Some(image), Some((_, world_state))) = (&image, &world_state) {
                        *steps = target;
                        return Ok(LinkObservation {
                            camera_frame: report.camera_frame,
                            image: image.as_ref().map(|(_, i)| i.clone()),
                            world_state: world_state.clone(),
                            truth: report.truth,
                            linear_luminance: report.linear_luminance,
                        });
                    }
                    if image.is_none() {
                        self.camera.request_reset();
                    }
                    if world_state.is_none() {
                        self.world_state.request_reset();
                    }
                    self.faults.push(
                        "lockstep",
                        format!(
                            "camera frame {} / world-state record {} did not arrive within {}; asking for them again",
                            report.camera_frame, report.world_state_frame, seconds(wait)
                        ),
                    );
                }
                StepStatus::RecordsMissing => {
                    self.faults.push(
                        "lockstep",
                        format!(
                            "the fake robot applied {} of {} walk and {} of {} head records (lost with a connection); sending the newest commands again",
                            report.walk_records_applied,
                            walk.records_written(),
                            report.head_records_applied,
                            head.records_written()
                        ),
                    );
                    walk.resync_count(report.walk_records_applied);
                    head.resync_count(report.head_records_applied);
                    walk.resend()?;
                    head.resend()?;
                }
                StepStatus::OutOfOrder => {
                    return Err(LinkError::Lockstep(format!(
                        "the fake robot has done {} steps; this client asked for step {target}: a lockstep fake robot serves one episode from its start (restart it; or another client stepped it)",
                        report.steps_done
                    )));
                }
            }
            if Instant::now() > give_up {
                return Err(LinkError::Timeout {
                    server: "lockstep",
                    what: "complete step",
                    waited: self.timeouts.reconnect_deadline,
                });
            }
        }
    }

    /// Whether the link runs in lockstep with the fake robot.
    pub fn is_lockstep(&self) -> bool {
        matches!(self.commands, Commands::Lockstep { .. })
    }

    /// Lockstep only: restarts the fake robot's episode for (`seed`, `experiment`) (see
    /// [`LockstepClient::reset`]); the next observation is that episode's frame 0. Commands
    /// sent before and not yet stepped are dropped with the old episode; the keep-alive's
    /// newest commands are forgotten, so nothing of the old episode is sent again.
    pub fn reset_episode(&mut self, seed: u64, experiment: u32) -> Result<(), LinkError> {
        let Commands::Lockstep {
            walk,
            head,
            session,
            steps,
            camera_after,
            world_state_after,
        } = &mut self.commands
        else {
            return Err(LinkError::Lockstep(
                "a free-running robot cannot be reset over the link: the operator puts it at the start".into(),
            ));
        };
        let report = session.reset(
            seed,
            experiment,
            walk.records_written(),
            head.records_written(),
        )?;
        walk.resync_count(report.walk_records);
        head.resync_count(report.head_records);
        walk.forget_last();
        head.forget_last();
        *steps = 0;
        // Every frame and record of the old episode has arrived by now (each step waited for
        // its own); anything up to here is the old episode's.
        *camera_after = self.camera.latest().newest().map_or(0, |(seq, _)| seq);
        *world_state_after = self.world_state.latest().newest().map_or(0, |(seq, _)| seq);
        Ok(())
    }

    /// Lockstep only: the fake robot's zenith camera frame of its body now (after the last
    /// observation), rendered by its body the way the simulator renders the zenith view.
    pub fn zenith_frame(&mut self) -> Result<ZenithImage, LinkError> {
        match &mut self.commands {
            Commands::Lockstep { session, .. } => session.zenith(),
            Commands::Free { .. } => Err(LinkError::Lockstep(
                "the zenith view over the link is the lockstep fake robot's only (a real Aibo has none: use the lab's camera)".into(),
            )),
        }
    }

    /// The newest world-state records (free running: one every 32 ms, whether or not camera
    /// frames are asked for): the head button, for instance.
    pub fn world_states(&self) -> &super::latest::Latest<WorldState> {
        self.world_state.latest()
    }

    /// Faults recorded since the last call (and how many were dropped from the bounded log).
    pub fn take_faults(&self) -> (Vec<LinkFault>, u64) {
        self.faults.take()
    }

    /// The Controller lines sent so far.
    pub fn controller_lines(&self) -> Vec<String> {
        self.starter.lines_sent()
    }

    /// The e-stop's state as last reported.
    pub fn estop_state(&self) -> Option<crate::codec::EStopState> {
        self.estop.state()
    }

    /// Stops the walk and engages the e-stop (best effort), then closes everything.
    pub fn shutdown(mut self) {
        let _ = self.send_walk([0.0; 3]);
        if let Commands::Free { walk, .. } = &self.commands
            && walk.is_connected()
        {
            let until = Instant::now() + Duration::from_millis(500);
            while !walk.is_flushed() && Instant::now() < until {
                std::thread::sleep(Duration::from_millis(5));
            }
        }
        let _ = self.estop.engage();
    }
}
