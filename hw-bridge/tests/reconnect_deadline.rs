//! The reconnection deadline holds: with every server of the fake robot gone, or only one, the
//! link's next observation fails with `Unreachable` (the deadline rounded, `4.0 s`) within the
//! deadline plus one second of the loss — the reader and sender threads' attempts never wait on
//! one another; and a robot that comes back within the deadline is picked up before it passes.
//! (A bound on a deadline, checked generously, is behaviour, not a benchmark.)

mod common;

use std::time::{Duration, Instant};

use common::{KinematicBody, test_timeouts};
use hw_bridge::Ports;
use hw_bridge::client::{AiboLink, LinkConfig, LinkError, LinkMode};
use hw_bridge::codec::ServerKind;
use hw_bridge::robot_side::{FakeAibo, FakeAiboConfig};

fn start_fake(ports: Ports) -> FakeAibo {
    let config = FakeAiboConfig {
        ports,
        ..FakeAiboConfig::default()
    };
    FakeAibo::start(config, Box::new(KinematicBody::new())).unwrap()
}

/// A free-running link to the fake robot at `offset`, walking, with a few frames seen.
fn walking_link(offset: u16) -> (FakeAibo, AiboLink, Ports) {
    let ports = Ports::default().with_offset(offset).unwrap();
    let fake = start_fake(ports);
    let mut config = LinkConfig::new("127.0.0.1", LinkMode::FreeRunning);
    config.ports = ports;
    config.timeouts = test_timeouts();
    let mut link = AiboLink::connect(config).unwrap();
    link.send_walk([0.5, 0.0, 0.0]).unwrap();
    for _ in 0..5 {
        link.next_observation().unwrap();
    }
    (fake, link, ports)
}

/// Observes until the link fails; returns the error and how long after `lost` it came.
fn observe_until_failure(link: &mut AiboLink, lost: Instant) -> (LinkError, Duration) {
    loop {
        if let Err(err) = link.next_observation() {
            return (err, lost.elapsed());
        }
        assert!(
            lost.elapsed() < Duration::from_secs(60),
            "the link never failed"
        );
    }
}

fn assert_unreachable_within_the_deadline(err: &LinkError, took: Duration, server: &str) {
    let deadline = test_timeouts().reconnect_deadline;
    let text = err.to_string();
    eprintln!("failed {took:?} after the loss (deadline {deadline:?}): {text}");
    assert!(
        matches!(err, LinkError::Unreachable { server: s, .. } if *s == server),
        "{text}"
    );
    assert!(text.contains("not reachable within 4.0 s"), "{text}");
    assert!(
        took <= deadline + Duration::from_secs(1),
        "failed {took:?} after the loss, deadline {deadline:?}: {text}"
    );
}

#[test]
fn with_every_server_gone_the_link_fails_within_a_second_of_the_deadline() {
    let (fake, mut link, _) = walking_link(20900);
    fake.shutdown();
    let lost = Instant::now();
    let (err, took) = observe_until_failure(&mut link, lost);
    assert_unreachable_within_the_deadline(&err, took, "camera");
    let closing = Instant::now();
    link.shutdown();
    eprintln!("shut down in {:?}", closing.elapsed());
}

#[test]
fn with_only_the_camera_server_gone_the_link_fails_within_a_second_of_the_deadline() {
    let (fake, mut link, _) = walking_link(21000);
    fake.break_server(ServerKind::RawCam);
    let lost = Instant::now();
    let (err, took) = observe_until_failure(&mut link, lost);
    assert_unreachable_within_the_deadline(&err, took, "camera");
    link.shutdown();
    let events: Vec<String> = fake.take_events().iter().map(|e| e.to_string()).collect();
    // The client asked the Controller to start it again, which did nothing.
    assert!(
        events
            .iter()
            .any(|e| e.contains("the camera server is broken")),
        "{events:?}"
    );
    fake.shutdown();
}

#[test]
fn a_robot_that_comes_back_within_the_deadline_is_picked_up_before_it_passes() {
    let (fake, mut link, ports) = walking_link(21100);
    fake.shutdown();
    let lost = Instant::now();
    std::thread::sleep(Duration::from_secs(1));
    // The robot reboots: every server stopped, the e-stop engaged.
    let fake = start_fake(ports);
    let back = Instant::now();
    let obs = link.next_observation();
    let took = back.elapsed();
    eprintln!("picked up {took:?} after the robot came back");
    assert!(obs.is_ok(), "{:?}", obs.err());
    assert!(
        lost.elapsed() < test_timeouts().reconnect_deadline,
        "picked up only {:?} after the loss",
        lost.elapsed()
    );
    for _ in 0..5 {
        link.next_observation().unwrap();
    }
    link.shutdown();
    fake.shutdown();
}
