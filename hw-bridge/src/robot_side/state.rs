//! The fake robot's shared state: which servers run, the settings, the e-stop, the commanded
//! walk and head with their record counts, and the outgoing single-slot queues.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Condvar, Mutex, MutexGuard};
use std::time::Instant;

use super::fake_aibo::{CameraFault, FakeAiboConfig, TekkotsuVersion};
use crate::client::{FaultLog, Latest};
use crate::codec::ServerKind;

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
        }
    }

    /// The name the menu shows for `kind` now.
    pub fn displayed_name(&self, kind: ServerKind, version: TekkotsuVersion) -> String {
        let v5 = version == TekkotsuVersion::Tekkotsu5;
        let b = self.behaviours.get(&kind).copied().unwrap_or_default();
        if !b.created {
            kind.menu_label(v5).to_owned()
        } else if b.running {
            format!("#{}", kind.behavior_name(v5))
        } else {
            format!("-{}", kind.behavior_name(v5))
        }
    }

    /// `!select "<name>"`: toggles the behaviour whose displayed name is `name`; returns it and
    /// whether it runs now. A name that matches nothing does nothing.
    pub fn select(&mut self, name: &str, version: TekkotsuVersion) -> Option<(ServerKind, bool)> {
        let kind = ServerKind::ALL
            .into_iter()
            .find(|&k| self.displayed_name(k, version) == name)?;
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
        self.behaviours.get(&kind).is_some_and(|b| b.running)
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
