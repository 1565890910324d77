//! The learning's episodes over the bridge: after a lockstep reset (seed, experiment) the fake
//! robot's observations and ground truth equal, bit for bit, those of an in-process `SimRobot`
//! of `Simulator::new(world, experiment_seed(seed, experiment))` (as the learning's simulated
//! backend resets); its zenith view over the link equals `SimRobot::render_zenith` of the same
//! pose; a free-running robot's reset asks for the operator, whose head-button press the
//! client sees.

use std::time::Duration;

use aibo_nav::aibo_robot::{AiboConfig, AiboRobot, LinkMode};
use aibo_nav::fake_aibo::{FakeAiboOptions, start_fake_aibo};
use aibo_nav::render::{Renderer, request_device};
use aibo_nav::robot::{HeadCommand, Robot, RobotError, WalkCommand};
use aibo_nav::sim::{Simulator, experiment_seed};
use aibo_nav::sim_robot::SimRobot;
use aibo_nav::world::DEFAULT_WORLD;
use hw_bridge::robot_side::TekkotsuVersion;

fn options(port_offset: u16, lockstep: bool, render: bool) -> FakeAiboOptions {
    FakeAiboOptions {
        listen: "127.0.0.1".parse().unwrap(),
        port_offset,
        lockstep,
        version: TekkotsuVersion::Tekkotsu5,
        render,
    }
}

fn connect(port_offset: u16, mode: LinkMode) -> AiboRobot {
    let mut config = AiboConfig::new("127.0.0.1");
    config.port_offset = port_offset;
    config.mode = mode;
    AiboRobot::connect(&config).unwrap()
}

/// Drives both robots `frames` frames with the same commands and checks every observation
/// and ground truth.
fn same_frames(sim: &mut SimRobot, aibo: &mut AiboRobot, frames: u32, what: &str) {
    for k in 0..frames {
        if k % 4 == 1 {
            let walk = WalkCommand::new(1.0, 0.05 * k as f32, 0.4 - 0.1 * k as f32);
            let head = HeadCommand::from_angles_rad(-0.15, 0.03 * k as f32, 0.05);
            for robot in [&mut *sim as &mut dyn Robot, &mut *aibo] {
                robot.send_walk(walk).unwrap();
                robot.send_head(head).unwrap();
            }
        }
        let expected = sim.next_observation().unwrap();
        let got = aibo.next_observation().unwrap();
        assert!(expected.image.is_some(), "the simulator renders");
        assert_eq!(got, expected, "{what}: frame {k}");
        assert_eq!(aibo.ground_truth(), sim.ground_truth(), "{what}: frame {k}");
    }
}

#[test]
fn after_a_lockstep_reset_observations_truth_and_zenith_equal_the_simulators_episode() {
    let resolved = aibo_nav::world::resolve(DEFAULT_WORLD).unwrap();
    let world = resolved.world.clone();
    let fake = start_fake_aibo(&world, &resolved.assets, 99, &options(11400, true, true)).unwrap();
    let mut aibo = connect(11400, LinkMode::Lockstep);
    assert!(aibo.is_lockstep());

    let gpu = request_device().unwrap();
    let renderer = Renderer::new(&gpu.device, &gpu.queue, &world, &resolved.assets).unwrap();
    let mut sim = SimRobot::with_renderer(Simulator::new(&world, 0).unwrap(), renderer);

    // Some frames of the fake robot's own first episode, with a command left unstepped.
    for _ in 0..3 {
        aibo.send_walk(WalkCommand::new(1.0, 0.0, 1.0)).unwrap();
        aibo.next_observation().unwrap();
    }
    aibo.send_walk(WalkCommand::new(0.0, 1.0, 0.0)).unwrap();

    let (seed, experiments) = (11u64, [2u32, 3]);
    for experiment in experiments {
        aibo.reset_episode(seed, experiment).unwrap();
        // The learning's simulated backend's reset: a fresh simulator, the renderer moved over.
        let renderer = sim.take_renderer().unwrap();
        sim = SimRobot::with_renderer(
            Simulator::new(&world, experiment_seed(seed, experiment)).unwrap(),
            renderer,
        );
        let what = format!("seed {seed}, experiment {experiment}");
        // The zenith view of the start, before the first observation.
        let expected = sim.render_zenith().unwrap().unwrap();
        let got = aibo.zenith_frame().unwrap();
        assert_eq!((got.width(), got.height()), (480, 360));
        assert!(
            got == expected,
            "{what}: the zenith view of the start differs"
        );
        same_frames(&mut sim, &mut aibo, 10, &what);
        // The zenith view of the live robot, where it walked to.
        let expected = sim.render_zenith().unwrap().unwrap();
        let got = aibo.zenith_frame().unwrap();
        assert!(
            got == expected,
            "{what}: the zenith view after 10 frames differs"
        );
    }
    aibo.shutdown();
    fake.shutdown();
}

#[test]
fn a_free_running_reset_asks_for_the_operator_whose_head_button_the_client_sees() {
    let resolved = aibo_nav::world::resolve(DEFAULT_WORLD).unwrap();
    let world = resolved.world.clone();
    let fake = start_fake_aibo(&world, &resolved.assets, 1, &options(11500, false, false)).unwrap();
    let mut aibo = connect(11500, LinkMode::FreeRunning);
    assert!(!aibo.is_lockstep());
    aibo.next_observation().unwrap();
    match aibo.reset_episode(1, 0) {
        Err(RobotError::OperatorNeeded { what }) => {
            assert!(what.contains("head button"), "{what}")
        }
        other => panic!("{other:?}"),
    }
    assert!(aibo.zenith_frame().is_err());
    assert!(!aibo.head_button_pressed());
    assert!(
        !aibo
            .wait_for_head_press(Duration::from_millis(100))
            .unwrap()
    );
    fake.press_head_button(true);
    assert!(aibo.wait_for_head_press(Duration::from_secs(2)).unwrap());
    assert!(aibo.head_button_pressed());
    assert_eq!(aibo.head_button(), Some(1.0));
    aibo.shutdown();
    fake.shutdown();
}
