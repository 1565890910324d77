//! Whole sessions over loopback TCP between `AiboLink` and the fake robot's servers (with a
//! kinematic body): bring-up through the Controller for Tekkotsu 4.0 and 5.x menus, lockstep
//! stepping that applies every announced command before each step, the lockstep protocol's
//! idempotence and record wait, recovery from injected camera faults, and free running.

mod common;

use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::time::Duration;

use std::sync::{Arc, Mutex};

use common::{BodyLog, KinematicBody, frame_pixels, test_timeouts};
use hw_bridge::Ports;
use hw_bridge::client::{
    AiboLink, Endpoint, FaultLog, LinkConfig, LinkMode, LinkObservation, LockstepClient,
};
use hw_bridge::codec::{ChannelPayload, EStopState, StepStatus};
use hw_bridge::robot_side::{CameraFault, FakeAibo, FakeAiboConfig, FakeMode, TekkotsuVersion};

fn fake(
    offset: u16,
    mode: FakeMode,
    version: TekkotsuVersion,
) -> (FakeAibo, Arc<Mutex<BodyLog>>, Ports) {
    let ports = Ports::default().with_offset(offset).unwrap();
    let body = KinematicBody::new();
    let config = FakeAiboConfig {
        ports,
        mode,
        version,
        record_wait: Duration::from_millis(500),
        ..FakeAiboConfig::default()
    };
    let log = body.log.clone();
    let fake = FakeAibo::start(config, Box::new(body)).unwrap();
    (fake, log, ports)
}

fn link(ports: Ports, mode: LinkMode) -> AiboLink {
    let mut config = LinkConfig::new("127.0.0.1", mode);
    config.ports = ports;
    config.timeouts = test_timeouts();
    AiboLink::connect(config).unwrap()
}

fn assert_whole(obs: &LinkObservation) {
    let image = obs.image.as_ref().expect("an image");
    assert_eq!(
        image.luminance_block().unwrap().payload,
        ChannelPayload::Raw(frame_pixels(image.frame, 32, 24)),
        "frame {} is not whole",
        image.frame
    );
}

#[test]
fn lockstep_applies_every_announced_command_before_the_step_and_sends_each_command_once() {
    let (fake, body, ports) = fake(20100, FakeMode::Lockstep, TekkotsuVersion::Tekkotsu5);
    let mut link = link(ports, LinkMode::Lockstep);
    assert_eq!(link.estop_state(), Some(EStopState::Off));

    let first = link.next_observation().unwrap();
    assert_eq!(first.image.as_ref().unwrap().frame, 0);
    assert_eq!(first.truth.unwrap().x_m, 0.0);
    assert!(first.linear_luminance);

    link.send_walk([1.0, 0.0, 0.0]).unwrap();
    link.send_head([-0.5, 0.25, 1.0]).unwrap();
    let mut x = 0.0;
    for n in 1..=65u32 {
        let obs = link.next_observation().unwrap();
        assert_whole(&obs);
        assert_eq!(obs.image.as_ref().unwrap().frame, n);
        let truth = obs.truth.unwrap();
        x += 0.16 / 30.0;
        assert!(
            (truth.x_m - x).abs() < 1e-12,
            "frame {n}: x = {}",
            truth.x_m
        );
        // The head command reached the body before the first step after it.
        assert_eq!(obs.world_state.head_angles_rad(), (-0.5, 0.25, 1.0));
    }
    let log = body.lock().unwrap();
    // Applied once before step 1 (the body had done 1 step, frame 0); the link sends each
    // command once (the caller keeps it alive: the drive loop, every second).
    assert_eq!(log.walk_calls, [(1, [1.0, 0.0, 0.0])]);
    assert_eq!(log.head_calls, [(1, [-0.5, 0.25, 1.0])]);
    drop(log);

    let lines = link.controller_lines();
    let set_at = lines
        .iter()
        .position(|l| l == "!set vision.rawcam.transport=TCP")
        .expect("transport set");
    let select_at = lines
        .iter()
        .position(|l| l == "!select \"RawCam\"")
        .expect("RawCam selected");
    assert!(set_at < select_at, "{lines:?}");
    link.shutdown();
    fake.shutdown();
}

#[test]
fn servers_start_through_a_tekkotsu_4_menu_with_the_default_menu_names() {
    let (fake, _body, ports) = fake(20200, FakeMode::Lockstep, TekkotsuVersion::Tekkotsu4);
    let mut link = link(ports, LinkMode::Lockstep);
    let obs = link.next_observation().unwrap();
    assert_whole(&obs);
    let lines = link.controller_lines();
    // The 5.x names are tried first and do nothing; the 4.0 labels start the servers.
    assert!(
        lines.iter().any(|l| l == "!select \"WalkController\""),
        "{lines:?}"
    );
    assert!(
        lines.iter().any(|l| l == "!select \"Walk Remote Control\""),
        "{lines:?}"
    );
    assert!(
        lines.iter().any(|l| l == "!select \"Raw Cam Server\""),
        "{lines:?}"
    );
    assert!(
        !lines.iter().any(|l| l.starts_with("!select \"#")),
        "{lines:?}"
    );
    let events: Vec<String> = fake.take_events().iter().map(|e| e.to_string()).collect();
    assert!(
        events
            .iter()
            .any(|e| e.contains("\"Walk Remote Control\": walk server started")),
        "{events:?}"
    );
    link.shutdown();
    fake.shutdown();
}

#[test]
fn lockstep_steps_are_idempotent_wait_for_announced_records_and_refuse_skips() {
    let (fake, _body, ports) = fake(20300, FakeMode::Lockstep, TekkotsuVersion::Tekkotsu5);
    let mut client = LockstepClient::connect(
        Endpoint {
            server: "lockstep",
            addr: SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), ports.lockstep),
            kind: None,
        },
        test_timeouts(),
        FaultLog::new(),
    )
    .unwrap();
    let first = client.step(1, 0, 0).unwrap();
    assert_eq!(
        (first.status, first.steps_done, first.camera_frame),
        (StepStatus::Stepped, 1, 0)
    );
    let again = client.step(1, 0, 0).unwrap();
    assert_eq!((again.status, again.camera_frame), (StepStatus::Resent, 0));
    assert_eq!(again.world_state_frame, first.world_state_frame);
    let skip = client.step(3, 0, 0).unwrap();
    assert_eq!((skip.status, skip.steps_done), (StepStatus::OutOfOrder, 1));
    // Five walk records announced, none written: the fake robot waits, then says so.
    let missing = client.step(2, 5, 0).unwrap();
    assert_eq!(missing.status, StepStatus::RecordsMissing);
    assert_eq!((missing.walk_records_applied, missing.steps_done), (0, 1));
    fake.shutdown();
}

#[test]
fn lockstep_survives_every_camera_fault_the_fake_robot_injects() {
    let (fake, _body, ports) = fake(20400, FakeMode::Lockstep, TekkotsuVersion::Tekkotsu5);
    let mut link = link(ports, LinkMode::Lockstep);
    link.next_observation().unwrap();
    let faults = [
        CameraFault::DropMidFrame,
        CameraFault::CutFrame,
        CameraFault::Garbage,
        CameraFault::Stall(Duration::from_millis(1500)),
    ];
    for (i, fault) in faults.into_iter().enumerate() {
        let done = 1 + 2 * i as u32; // frames observed before this fault
        fake.inject_camera_fault(fault);
        let obs = link.next_observation().unwrap();
        assert_whole(&obs);
        assert_eq!(obs.image.as_ref().unwrap().frame, done, "{fault:?}");
        let next = link.next_observation().unwrap();
        assert_whole(&next);
        assert_eq!(next.image.as_ref().unwrap().frame, done + 1, "{fault:?}");
        let (reported, _) = link.take_faults();
        assert!(
            reported.iter().any(|f| f.server == "camera"),
            "{fault:?}: nothing reported: {reported:?}"
        );
    }
    link.shutdown();
    fake.shutdown();
}

#[test]
fn free_running_streams_frames_and_world_states_in_real_time_and_walks() {
    let (fake, _body, ports) = fake(20500, FakeMode::FreeRunning, TekkotsuVersion::Tekkotsu5);
    let mut link = link(ports, LinkMode::FreeRunning);
    let first = link.next_observation().unwrap();
    assert!(first.truth.is_none());
    assert!(!first.linear_luminance);
    let ir_before = first.world_state.sensors[0];
    link.send_walk([1.0, 0.0, 0.0]).unwrap();
    let mut last_frame = first.image.as_ref().unwrap().frame;
    let mut last_ts = first.world_state.timestamp_ms;
    for _ in 0..20 {
        let obs = link.next_observation().unwrap();
        assert_whole(&obs);
        let frame = obs.image.as_ref().unwrap().frame;
        assert!(frame > last_frame, "{frame} after {last_frame}");
        assert!(obs.world_state.timestamp_ms >= last_ts);
        last_frame = frame;
        last_ts = obs.world_state.timestamp_ms;
    }
    let obs = link.next_observation().unwrap();
    assert!(
        obs.world_state.sensors[0] < ir_before,
        "the body did not walk: {} then {}",
        ir_before,
        obs.world_state.sensors[0]
    );
    // World-state records are 32 ms apart on the robot clock, in multiples of 32.
    assert_eq!(obs.world_state.timestamp_ms % 32, 0);
    link.shutdown();
    fake.shutdown();
}

#[test]
fn without_walk_records_for_3_s_of_simulated_time_the_walk_stops() {
    let (fake, body, ports) = fake(20600, FakeMode::Lockstep, TekkotsuVersion::Tekkotsu5);
    let mut config = LinkConfig::new("127.0.0.1", LinkMode::Lockstep);
    config.ports = ports;
    config.timeouts = test_timeouts();
    let mut link = AiboLink::connect(config).unwrap();
    link.next_observation().unwrap();
    link.send_walk([1.0, 0.0, 0.0]).unwrap();
    for _ in 0..100 {
        link.next_observation().unwrap();
    }
    // Applied before frame 1; 90 frames (3 s) later the walk server's dead-man zeroes it.
    assert_eq!(
        body.lock().unwrap().walk_calls,
        [(1, [1.0, 0.0, 0.0]), (91, [0.0, 0.0, 0.0])]
    );
    link.shutdown();
    fake.shutdown();
}

#[test]
fn free_running_recovers_from_a_dropped_and_a_stalled_camera_connection() {
    let (fake, _body, ports) = fake(20700, FakeMode::FreeRunning, TekkotsuVersion::Tekkotsu5);
    let mut link = link(ports, LinkMode::FreeRunning);
    let mut last = link.next_observation().unwrap().camera_frame;
    for fault in [
        CameraFault::DropMidFrame,
        CameraFault::Stall(Duration::from_millis(1500)),
    ] {
        fake.inject_camera_fault(fault);
        for _ in 0..5 {
            let obs = link.next_observation().unwrap();
            assert_whole(&obs);
            assert!(obs.camera_frame > last);
            last = obs.camera_frame;
        }
        let (reported, _) = link.take_faults();
        assert!(
            reported.iter().any(|f| f.server == "camera"),
            "{fault:?}: {reported:?}"
        );
    }
    link.shutdown();
    fake.shutdown();
}

#[test]
fn a_walk_server_stopped_behind_the_clients_back_is_started_again_through_the_controller() {
    use std::io::Write;
    let (fake, body, ports) = fake(20800, FakeMode::Lockstep, TekkotsuVersion::Tekkotsu5);
    let mut link = link(ports, LinkMode::Lockstep);
    link.next_observation().unwrap();
    link.send_walk([1.0, 0.0, 0.0]).unwrap();
    link.next_observation().unwrap();
    // Someone else stops the walk server (its menu name is "#WalkController" while it runs).
    let mut controller = std::net::TcpStream::connect(SocketAddr::new(
        IpAddr::V4(Ipv4Addr::LOCALHOST),
        ports.controller,
    ))
    .unwrap();
    controller
        .write_all(b"!select \"#WalkController\"\n")
        .unwrap();
    drop(controller);
    std::thread::sleep(Duration::from_millis(300));
    // The next command finds the connection closed and the port shut, restarts the server
    // through the Controller, and gets through.
    link.send_walk([0.5, 0.0, 0.0]).unwrap();
    link.next_observation().unwrap();
    let calls = body.lock().unwrap().walk_calls.clone();
    assert_eq!(calls.last(), Some(&(2, [0.5, 0.0, 0.0])), "{calls:?}");
    // 5.04 lists the stopped behaviour by its plain name again: the same name restarts it.
    let lines = link.controller_lines();
    let walk_selects = lines
        .iter()
        .filter(|l| *l == "!select \"WalkController\"")
        .count();
    assert_eq!(walk_selects, 2, "{lines:?}");
    assert!(!lines.iter().any(|l| l.contains("\"-")), "{lines:?}");
    link.shutdown();
    fake.shutdown();
}

/// Takes the fake robot's events until one contains `until` (the servers report disconnects
/// from their own threads), failing after 20 s.
fn events_until(fake: &FakeAibo, until: &str) -> Vec<String> {
    let mut events = Vec::new();
    let give_up = std::time::Instant::now() + Duration::from_secs(20);
    loop {
        events.extend(fake.take_events().iter().map(|e| e.to_string()));
        if events.iter().any(|e| e.contains(until)) {
            return events;
        }
        assert!(
            std::time::Instant::now() < give_up,
            "no {until:?} in {events:?}"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// One free-running session: bring-up, a walk, shutdown; returns the Controller lines sent
/// and the fake robot's events up to the walk server stopping itself.
fn walking_session(fake: &FakeAibo, ports: Ports) -> (Vec<String>, Vec<String>) {
    let mut link = link(ports, LinkMode::FreeRunning);
    link.send_walk([0.5, 0.0, 0.0]).unwrap();
    for _ in 0..5 {
        link.next_observation().unwrap();
    }
    let lines = link.controller_lines();
    link.shutdown();
    let mut events = events_until(fake, "WalkController stopped itself");
    // A run that follows starts after every server saw its client leave (and listens again,
    // which each does right after), as a second command run after the first would.
    for server in [
        "controller",
        "e-stop",
        "walk",
        "head",
        "world state",
        "camera",
    ] {
        let left = format!("{server} server: client");
        while !events
            .iter()
            .any(|e| e.starts_with(&left) && e.ends_with(" disconnected"))
        {
            events.extend(events_until(fake, "disconnected"));
        }
    }
    std::thread::sleep(Duration::from_millis(300));
    (lines, events)
}

#[test]
fn two_sessions_in_a_row_against_a_tekkotsu_5_menu_select_each_server_once_without_retries() {
    let (fake, _body, ports) = fake(21200, FakeMode::FreeRunning, TekkotsuVersion::Tekkotsu5);
    let runs = [walking_session(&fake, ports), walking_session(&fake, ports)];
    for (run, (lines, events)) in runs.iter().enumerate() {
        let selects: Vec<&String> = events.iter().filter(|e| e.contains("!select")).collect();
        // Every select started its server at the first try: no name the menu lacks, none that
        // stopped a running server, no server selected twice.
        assert!(
            selects.iter().all(|e| e.contains("server started")),
            "run {run}: {selects:?}"
        );
        let mut servers: Vec<&str> = selects
            .iter()
            .map(|e| e.split(": ").nth(2).unwrap_or_default())
            .collect();
        let count = servers.len();
        servers.sort();
        servers.dedup();
        assert_eq!(servers.len(), count, "run {run}: {selects:?}");
        // One Controller connection per run: nothing was retried.
        let controller_connections = events
            .iter()
            .filter(|e| e.starts_with("controller server: client") && e.ends_with(" connected"))
            .count();
        assert_eq!(controller_connections, 1, "run {run}: {events:?}");
        let select_lines = lines.iter().filter(|l| l.starts_with("!select")).count();
        assert_eq!(select_lines, count, "run {run}: {lines:?}");
    }
    // The first run starts the four servers; the second finds all but the walk running (5.x's
    // WalkController stopped itself when its client left) and starts it by the same name.
    let first: Vec<&String> = runs[0].1.iter().filter(|e| e.contains("!select")).collect();
    assert_eq!(first.len(), 4, "{first:?}");
    let second: Vec<&String> = runs[1].1.iter().filter(|e| e.contains("!select")).collect();
    assert_eq!(second.len(), 1, "{second:?}");
    assert!(
        second[0].contains("!select \"WalkController\": walk server started"),
        "{second:?}"
    );
    fake.shutdown();
}
