//! The lockstep extension's episodes and zenith view (`RSET`, `ZNTH`, `DENY`), and the head
//! button of the world-state record as the operator's signal, against the fake robot with a
//! kinematic body. The simulator behind them is checked in the main crate
//! (`tests/aibo_lockstep_episodes.rs`).

mod common;

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use common::{KinematicBody, test_timeouts};
use hw_bridge::Ports;
use hw_bridge::client::{AiboLink, LinkConfig, LinkError, LinkMode};
use hw_bridge::codec::world_state_offsets::BUTTON_HEAD;
use hw_bridge::robot_side::{
    BodyError, BodyFrame, FakeAibo, FakeAiboConfig, FakeMode, RgbImage, RobotBody,
};

/// The (seed, experiment) of every reset the body saw.
type Resets = Arc<Mutex<Vec<(u64, u32)>>>;

/// The kinematic body with episodes: `reset` starts a new kinematic body (frame 0 at the
/// origin) and logs the (seed, experiment); `zenith` draws a 4×3 image whose pixels encode the
/// steps of the episode and the last reset's seed.
struct EpisodicBody {
    inner: KinematicBody,
    steps: u32,
    seed: u64,
    resets: Resets,
    episodes: bool,
}

impl EpisodicBody {
    fn zenith_pixels(steps: u32, seed: u64) -> Vec<u8> {
        (0..4 * 3 * 3)
            .map(|i| (i as u32 * 3 + steps * 11 + seed as u32 * 5) as u8)
            .collect()
    }
}

impl RobotBody for EpisodicBody {
    fn apply_walk(&mut self, walk: [f32; 3]) -> Result<(), BodyError> {
        self.inner.apply_walk(walk)
    }
    fn apply_head(&mut self, head: [f32; 3]) -> Result<(), BodyError> {
        self.inner.apply_head(head)
    }
    fn step(&mut self) -> Result<BodyFrame, BodyError> {
        self.steps += 1;
        self.inner.step()
    }
    fn can_reset(&self) -> bool {
        self.episodes
    }
    fn reset(&mut self, seed: u64, experiment: u32) -> Result<(), BodyError> {
        self.inner = KinematicBody::new();
        self.steps = 0;
        self.seed = seed;
        self.resets.lock().unwrap().push((seed, experiment));
        Ok(())
    }
    fn has_zenith(&self) -> bool {
        self.episodes
    }
    fn zenith(&mut self) -> Result<Option<RgbImage>, BodyError> {
        Ok(Some(RgbImage {
            width: 4,
            height: 3,
            pixels: Self::zenith_pixels(self.steps, self.seed),
        }))
    }
}

fn fake(offset: u16, mode: FakeMode, episodes: bool) -> (FakeAibo, Resets) {
    let resets = Arc::new(Mutex::new(Vec::new()));
    let body = EpisodicBody {
        inner: KinematicBody::new(),
        steps: 0,
        seed: 0,
        resets: resets.clone(),
        episodes,
    };
    let config = FakeAiboConfig {
        ports: Ports::default().with_offset(offset).unwrap(),
        mode,
        record_wait: Duration::from_millis(500),
        ..FakeAiboConfig::default()
    };
    (FakeAibo::start(config, Box::new(body)).unwrap(), resets)
}

fn link(offset: u16, mode: LinkMode) -> AiboLink {
    let mut config = LinkConfig::new("127.0.0.1", mode);
    config.ports = Ports::default().with_offset(offset).unwrap();
    config.timeouts = test_timeouts();
    AiboLink::connect(config).unwrap()
}

#[test]
fn a_reset_restarts_the_episode_at_frame_0_and_drops_the_commands_not_yet_stepped() {
    let (fake, resets) = fake(21300, FakeMode::Lockstep, true);
    let mut link = link(21300, LinkMode::Lockstep);
    link.send_walk([1.0, 0.0, 0.0]).unwrap();
    let mut last_ws_frame = 0;
    for k in 0..5 {
        let obs = link.next_observation().unwrap();
        assert_eq!(obs.camera_frame, k);
        last_ws_frame = obs.world_state.frame;
    }
    let zenith = link.zenith_frame().unwrap();
    assert_eq!((zenith.width, zenith.height, zenith.steps_done), (4, 3, 5));
    assert_eq!(zenith.rgb, EpisodicBody::zenith_pixels(5, 0));

    // A command sent after the last step belongs to the episode that ends: dropped.
    link.send_walk([0.0, 0.0, 1.0]).unwrap();
    link.reset_episode(7, 2).unwrap();
    assert_eq!(*resets.lock().unwrap(), vec![(7, 2)]);
    let zenith = link.zenith_frame().unwrap();
    assert_eq!(zenith.steps_done, 0, "before the first step: the start");
    assert_eq!(zenith.rgb, EpisodicBody::zenith_pixels(0, 7));
    for k in 0..4 {
        let obs = link.next_observation().unwrap();
        assert_eq!(obs.camera_frame, k, "the episode's frames count from 0");
        let truth = obs.truth.unwrap();
        assert_eq!(
            (truth.x_m, truth.yaw_rad),
            (0.0, 0.0),
            "frame {k}: no walk applied"
        );
        assert!(
            obs.world_state.frame > last_ws_frame,
            "world-state numbers never repeat"
        );
        last_ws_frame = obs.world_state.frame;
    }
    // Commands after the reset drive the new episode.
    link.send_walk([1.0, 0.0, 0.0]).unwrap();
    let before = link.next_observation().unwrap().truth.unwrap().x_m;
    let after = link.next_observation().unwrap().truth.unwrap().x_m;
    assert!(after > before, "{before} → {after}");

    // A second reset right after the first step: the old frame 0 must not pass for the new one.
    link.reset_episode(8, 3).unwrap();
    let obs = link.next_observation().unwrap();
    assert_eq!(obs.camera_frame, 0);
    link.reset_episode(8, 4).unwrap();
    let again = link.next_observation().unwrap();
    assert_eq!(again.camera_frame, 0);
    assert!(again.world_state.frame > obs.world_state.frame);
    assert_eq!(resets.lock().unwrap().len(), 3);
    link.shutdown();
    fake.shutdown();
}

#[test]
fn a_body_without_episodes_or_zenith_is_refused_clearly_and_the_session_goes_on() {
    let (fake, resets) = fake(21400, FakeMode::Lockstep, false);
    let mut link = link(21400, LinkMode::Lockstep);
    link.next_observation().unwrap();
    let err = link.reset_episode(1, 0).unwrap_err().to_string();
    assert!(err.contains("does not offer the lockstep reset"), "{err}");
    let err = link.zenith_frame().unwrap_err().to_string();
    assert!(err.contains("does not offer its zenith view"), "{err}");
    assert_eq!(link.next_observation().unwrap().camera_frame, 1);
    assert!(resets.lock().unwrap().is_empty());
    link.shutdown();
    fake.shutdown();
}

#[test]
fn free_running_reset_and_zenith_are_refused_and_a_head_button_press_reaches_the_client() {
    let (fake, _) = fake(21500, FakeMode::FreeRunning, true);
    let mut link = link(21500, LinkMode::FreeRunning);
    link.next_observation().unwrap();
    assert!(matches!(
        link.reset_episode(1, 0),
        Err(LinkError::Lockstep(m)) if m.contains("operator")
    ));
    assert!(link.zenith_frame().is_err());
    let pressed = |link: &AiboLink| {
        link.world_states()
            .newest()
            .is_some_and(|(_, ws)| ws.head_button_pressed())
    };
    assert!(!pressed(&link));
    fake.press_head_button(true);
    let seen = link
        .world_states()
        .wait_for(0, Duration::from_secs(2), |ws| ws.head_button_pressed())
        .unwrap()
        .expect("a record with the button pressed");
    assert_eq!(seen.1.buttons[BUTTON_HEAD], 1.0);
    fake.press_head_button(false);
    let until = Instant::now() + Duration::from_secs(2);
    while pressed(&link) && Instant::now() < until {
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(!pressed(&link), "released");
    link.shutdown();
    fake.shutdown();
}
