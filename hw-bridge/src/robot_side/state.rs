//! The fake robot's shared state: which servers run, the settings, the e-stop, the commanded
//! walk and head with their record counts, and the outgoing single-slot queues.

use std::collections::{BTreeMap, BTreeSet};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Condvar, Mutex, MutexGuard};
use std::time::Instant;

use super::fake_aibo::{CameraFault, FakeAiboConfig, TekkotsuVersion};
use crate::client::{FaultLog, Latest};
use crate::codec::{NUM_BUTTONS, ServerKind};

/// One behaviour's menu state.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Behaviour {
    /// Created at least once: the menu then shows `#name` / `-name`.
    pub created: bool,
    /// Running now.
    pub running: bool,
}

/// Everything the servers share, under one lock.
#[derive(Debug)]
pub(crate) struct RobotState {
    pub behaviours: BTreeMap<ServerKind, Behaviour>,
    pub settings: BTreeMap<String, String>,
    pub estop_engaged: bool,
    pub walk: [f32; 3],
    pub walk_dirty: bool,
    pub walk_records: u64,
    pub last_walk_record: Option<Instant>,
    pub head: [f32; 3],
    pub head_dirty: bool,
    pub head_records: u64,
    /// The head values last applied to the body.
    pub applied_head: [f32; 3],
    /// The e-stop's fade after a release: until then, the pose it froze wins over head records.
    pub fade_until: Option<Instant>,
    /// The head values applied when the e-stop was released (the pose it froze).
    pub frozen_head: [f32; 3],
    /// A head record arrived inside the fade (it will lose to the frozen pose).
    pub head_in_fade: bool,
    /// A push of the head injected by a test, applied at the next step.
    pub head_push: Option<[f32; 3]>,
    /// Servers made unable to run (an injected fault): their ports stay closed.
    pub broken: BTreeSet<ServerKind>,
    /// Button values a test set (`FakeAibo::set_button`), written over the body's in every
    /// world-state record sent from then on.
    pub buttons: [Option<f32>; NUM_BUTTONS],
}

impl RobotState {
    pub fn new() -> Self {
        let mut behaviours = BTreeMap::new();
        for kind in ServerKind::ALL {
            behaviours.insert(kind, Behaviour::default());
        }
        // The e-stop controller is started at boot (BEH_START / StartupBehavior).
        behaviours.insert(
            ServerKind::EStop,
            Behaviour {
                created: true,
                running: true,
            },
        );
        // Tekkotsu's defaults for the camera stream (Config.h, tekkotsu.xml).
        let settings = [
            ("vision.rawcam.transport", "UDP"),
            ("vision.rawcam.encoding", "color"),
            ("vision.rawcam.channel", "0"),
            ("vision.rawcam.compression", "jpeg"),
            ("vision.rawcam.y_skip", "2"),
            ("vision.rawcam.uv_skip", "3"),
            ("vision.rawcam.interval", "0"),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_owned(), v.to_owned()))
        .collect();
        Self {
            behaviours,
            settings,
            // The ERS-7 boots with the e-stop engaged.
            estop_engaged: true,
            walk: [0.0; 3],
            walk_dirty: false,
            walk_records: 0,
            last_walk_record: None,
            head: [0.0; 3],
            head_dirty: false,
            head_records: 0,
            applied_head: [0.0; 3],
            fade_until: None,
            frozen_head: [0.0; 3],
            head_in_fade: false,
            head_push: None,
            broken: BTreeSet::new(),
            buttons: [None; NUM_BUTTONS],
        }
    }

    /// The name the menu shows for `kind` now. Tekkotsu 5.04 (as seen on its host simulator,
    /// aibo-ers7.md §7): `#<label>` running, `<label>` stopped, whether or not it ran before.
    /// Tekkotsu 4.0 (its `BehaviorSwitchControl` source): the plain label until first created,
    /// then `#<behaviour>` running and `-<behaviour>` stopped.
    pub fn displayed_name(&self, kind: ServerKind, version: TekkotsuVersion) -> String {
        let b = self.behaviours.get(&kind).copied().unwrap_or_default();
        match version {
            TekkotsuVersion::Tekkotsu5 if b.running => format!("#{}", kind.menu_label(true)),
            TekkotsuVersion::Tekkotsu5 => kind.menu_label(true).to_owned(),
            TekkotsuVersion::Tekkotsu4 if !b.created => kind.menu_label(false).to_owned(),
            TekkotsuVersion::Tekkotsu4 if b.running => format!("#{}", kind.behavior_name(false)),
            TekkotsuVersion::Tekkotsu4 => format!("-{}", kind.behavior_name(false)),
        }
    }

    /// The behaviour whose displayed name is `name` now.
    pub fn find(&self, name: &str, version: TekkotsuVersion) -> Option<ServerKind> {
        ServerKind::ALL
            .into_iter()
            .find(|&k| self.displayed_name(k, version) == name)
    }

    /// `!select "<name>"`: toggles the behaviour whose displayed name is `name`; returns it and
    /// whether it runs now. A name that matches nothing does nothing.
    pub fn select(&mut self, name: &str, version: TekkotsuVersion) -> Option<(ServerKind, bool)> {
        let kind = self.find(name, version)?;
        let b = self.behaviours.entry(kind).or_default();
        b.created = true;
        b.running = !b.running;
        Some((kind, b.running))
    }

    /// `!set key=value`, with the legacy flat keys (`vision.rawcam_transport`) rewritten to the
    /// dotted ones, as `Config::setValue` does.
    pub fn set(&mut self, key: &str, value: &str) {
        let key = match key.strip_prefix("vision.rawcam_") {
            Some(rest) => format!("vision.rawcam.{rest}"),
            None => key.to_owned(),
        };
        self.settings.insert(key, value.to_owned());
    }

    pub fn setting(&self, key: &str) -> &str {
        self.settings.get(key).map_or("", String::as_str)
    }

    pub fn running(&self, kind: ServerKind) -> bool {
        !self.broken.contains(&kind) && self.behaviours.get(&kind).is_some_and(|b| b.running)
    }

    /// Whether the camera server runs over TCP (`transport` `TCP` or `1`).
    pub fn camera_on_tcp(&self) -> bool {
        matches!(self.setting("vision.rawcam.transport"), "TCP" | "1")
    }

    /// Whether the camera sends one channel (`grayscale` or `1`) rather than colour.
    pub fn camera_single_channel(&self) -> bool {
        matches!(self.setting("vision.rawcam.encoding"), "grayscale" | "1")
    }
}

/// State shared by the fake robot's threads.
pub(crate) struct Shared {
    pub config: FakeAiboConfig,
    robot: Mutex<RobotState>,
    /// Notified when walk or head records arrive (lockstep waits on it).
    pub records: Condvar,
    /// The newest encoded camera message.
    pub camera: Latest<Vec<u8>>,
    /// The newest encoded world-state record.
    pub world_state: Latest<Vec<u8>>,
    pub shutdown: AtomicBool,
    pub events: FaultLog,
    /// A fault the camera server plays on its next frame.
    pub camera_fault: Mutex<Option<CameraFault>>,
}

impl Shared {
    pub fn new(config: FakeAiboConfig, events: FaultLog) -> Self {
        Self {
            config,
            robot: Mutex::new(RobotState::new()),
            records: Condvar::new(),
            camera: Latest::new(),
            world_state: Latest::new(),
            shutdown: AtomicBool::new(false),
            events,
            camera_fault: Mutex::new(None),
        }
    }

    pub fn lock(&self) -> MutexGuard<'_, RobotState> {
        self.robot.lock().unwrap_or_else(|p| p.into_inner())
    }

    pub fn is_shut_down(&self) -> bool {
        self.shutdown.load(Ordering::Relaxed)
    }

    /// Whether `kind`'s TCP port should listen now.
    pub fn listening(&self, kind: ServerKind) -> bool {
        let robot = self.lock();
        robot.running(kind) && (kind != ServerKind::RawCam || robot.camera_on_tcp())
    }
}
