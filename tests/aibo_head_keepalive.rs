//! The head over the bridge against a fake robot that behaves as Tekkotsu 5.04 does (the
//! e-stop's 400 ms fade after a release, a head motion that lets go of the joints at its
//! target): a head command sent at once after bring-up reaches its target and holds it (the
//! link waits out the fade); a head pushed away is brought back by the drive loop's keep-alive
//! within about a second; a command that does land inside the fade falls back to the frozen pose
//! and is restored by the keep-alive.

mod common;

use std::time::Duration;

use aibo_nav::aibo_robot::{AiboConfig, AiboRobot, LinkMode};
use aibo_nav::fake_aibo::SimBody;
use aibo_nav::recording::{
    CommandSource, Commands, DriveLimits, KEEP_ALIVE_MS, TrajectoryWriter, drive,
};
use aibo_nav::robot::{HeadCommand, Observation};
use aibo_nav::sim::Simulator;
use aibo_nav::sim_robot::SimRobot;
use hw_bridge::Ports;
use hw_bridge::robot_side::{FakeAibo, FakeAiboConfig, TekkotsuVersion};

/// Port offsets of this file's fake robots (ARCHITECTURE.md lists the tests' offsets).
const PUSH_OFFSET: u16 = 11200;
const FADE_OFFSET: u16 = 11300;

const TARGET_PAN_DEG: f32 = 45.0;

fn start_fake(offset: u16, estop_fade: Duration) -> FakeAibo {
    let world = common::world("empty");
    let body = SimBody::new(SimRobot::new(Simulator::new(&world, 0).unwrap()), false);
    let config = FakeAiboConfig {
        ports: Ports::default().with_offset(offset).unwrap(),
        walk_timeout: None,
        estop_fade: Some(estop_fade),
        ..FakeAiboConfig::for_version(TekkotsuVersion::Tekkotsu5)
    };
    FakeAibo::start(config, Box::new(body)).unwrap()
}

/// Connects to `fake`; a failure shows the fake robot's event log (which servers it started,
/// what it could not listen on), so a failed bring-up explains itself.
fn connect(fake: &FakeAibo, offset: u16, estop_release_wait: Duration) -> AiboRobot {
    let mut config = AiboConfig::new("127.0.0.1");
    config.port_offset = offset;
    config.mode = LinkMode::FreeRunning;
    config.timeouts.estop_release_wait = estop_release_wait;
    AiboRobot::connect(&config).unwrap_or_else(|e| {
        panic!(
            "connecting: {e:?}; the fake robot's events: {:#?}",
            events(fake)
        )
    })
}

/// Sends `head pan=45°` at the first decision, once; optionally pushes the head back to 0 on
/// the fake robot halfway between two keep-alives; records (robot time since the first
/// observation in ms, pan in degrees) for `duration_ms`.
struct HeadOnce<'a> {
    push: Option<&'a FakeAibo>,
    duration_ms: u32,
    first_ms: Option<u32>,
    pushed_at_ms: Option<u32>,
    samples: Vec<(u32, f32)>,
}

impl HeadOnce<'_> {
    /// When the head is pushed (robot time since the first observation).
    fn push_at_ms() -> u32 {
        // Mid-period: the keep-alives go out at 1000 and 2000 ms.
        1500
    }
}

impl CommandSource for HeadOnce<'_> {
    fn next_commands(&mut self, obs: &Observation) -> Option<Commands> {
        let first = *self.first_ms.get_or_insert(obs.timestamp_ms);
        let t = obs.timestamp_ms.wrapping_sub(first);
        self.samples.push((t, obs.head.pan_rad.to_degrees()));
        if t >= self.duration_ms {
            return None;
        }
        if let Some(fake) = self.push
            && self.pushed_at_ms.is_none()
            && t >= Self::push_at_ms()
        {
            fake.push_head([0.0, 0.0, 0.0]);
            self.pushed_at_ms = Some(t);
        }
        let head =
            (t == 0).then(|| HeadCommand::from_angles_rad(0.0, TARGET_PAN_DEG.to_radians(), 0.0));
        Some(Commands { walk: None, head })
    }
}

fn run(robot: &mut AiboRobot, source: &mut HeadOnce<'_>) {
    let mut writer = TrajectoryWriter::with_extra_columns(std::io::sink(), &[]).unwrap();
    drive(robot, source, &mut writer, DriveLimits::default()).unwrap();
}

fn on_target(pan_deg: f32) -> bool {
    (pan_deg - TARGET_PAN_DEG).abs() < 1.0
}

fn events(fake: &FakeAibo) -> Vec<String> {
    fake.take_events().iter().map(|e| e.to_string()).collect()
}

#[test]
fn a_head_sent_at_once_after_the_release_holds_and_a_pushed_head_comes_back_within_about_a_second()
{
    let fake = start_fake(PUSH_OFFSET, hw_bridge::client::ESTOP_FADE_OUT);
    let mut robot = connect(&fake, PUSH_OFFSET, hw_bridge::client::ESTOP_FADE_OUT);
    let mut source = HeadOnce {
        push: Some(&fake),
        duration_ms: 3500,
        first_ms: None,
        pushed_at_ms: None,
        samples: Vec::new(),
    };
    run(&mut robot, &mut source);
    robot.shutdown();
    let (samples, pushed) = (source.samples, source.pushed_at_ms);
    let pushed = pushed.expect("the head was pushed");
    let samples = &samples;
    let log = events(&fake);
    fake.shutdown();

    // Reached, and held until the push: nothing of the e-stop's fade took it away.
    let before: Vec<_> = samples.iter().filter(|(t, _)| *t < pushed).collect();
    let reached = before
        .iter()
        .position(|(_, p)| on_target(*p))
        .unwrap_or_else(|| panic!("pan never reached 45°: {before:?}"));
    assert!(
        before[reached..].iter().all(|(_, p)| on_target(*p)),
        "the head did not hold 45°: {before:?}"
    );
    assert!(
        !log.iter().any(|e| e.contains("lost to the pose it froze")),
        "{log:?}"
    );

    // Pushed away (the motion does not hold), then back by the keep-alive.
    let after: Vec<_> = samples.iter().filter(|(t, _)| *t > pushed).collect();
    let away = after
        .iter()
        .position(|(_, p)| *p < TARGET_PAN_DEG - 5.0)
        .unwrap_or_else(|| panic!("the push did not move the head: {after:?}"));
    let back = after[away..]
        .iter()
        .find(|(_, p)| on_target(*p))
        .unwrap_or_else(|| panic!("the head never came back: {after:?}"));
    let took_ms = back.0 - pushed;
    eprintln!("pushed at {pushed} ms of robot time, back on target {took_ms} ms later");
    // The keep-alive period, plus the head's travel and a generous margin.
    assert!(
        u64::from(took_ms) <= KEEP_ALIVE_MS + 1000,
        "back only after {took_ms} ms: {after:?}"
    );
    assert!(on_target(samples.last().unwrap().1), "{samples:?}");
}

#[test]
fn a_head_inside_the_estop_fade_falls_back_to_the_frozen_pose_and_the_keep_alive_restores_it() {
    // A client that does not wait out the fade (and a fade long enough that its first command
    // surely lands inside it): the command loses to the pose the e-stop froze, as on 5.04.
    let fade = Duration::from_millis(1500);
    let fake = start_fake(FADE_OFFSET, fade);
    let mut robot = connect(&fake, FADE_OFFSET, Duration::ZERO);
    let mut source = HeadOnce {
        push: None,
        duration_ms: 4000,
        first_ms: None,
        pushed_at_ms: None,
        samples: Vec::new(),
    };
    run(&mut robot, &mut source);
    robot.shutdown();
    let log = events(&fake);
    fake.shutdown();
    let samples = &source.samples;
    assert!(
        log.iter().any(|e| e.contains("lost to the pose it froze")),
        "{log:?}"
    );
    // It moved, fell back to 0, and is on target and holding at the end.
    let moved = samples
        .iter()
        .position(|(_, p)| *p > 5.0)
        .unwrap_or_else(|| panic!("{samples:?}"));
    let fell = samples[moved..]
        .iter()
        .position(|(_, p)| p.abs() < 1.0)
        .unwrap_or_else(|| panic!("never fell back: {samples:?}"))
        + moved;
    let back = samples[fell..]
        .iter()
        .position(|(_, p)| on_target(*p))
        .unwrap_or_else(|| panic!("never restored: {samples:?}"))
        + fell;
    assert!(
        samples[back..].iter().all(|(_, p)| on_target(*p)),
        "{samples:?}"
    );
    eprintln!(
        "fell back at {} ms, restored at {} ms of robot time",
        samples[fell].0, samples[back].0
    );
}
