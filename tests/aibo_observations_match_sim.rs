//! Over the bridge in lockstep, every observation — rendered camera image, head angles, IR,
//! accelerometer, frame number, timestamp — and the ground truth equal the in-process
//! simulator's, bit for bit, for the same world, seed and commands.

use aibo_nav::aibo_robot::{AiboConfig, AiboRobot, LinkMode};
use aibo_nav::fake_aibo::{FakeAiboOptions, start_fake_aibo};
use aibo_nav::render::{Renderer, request_device};
use aibo_nav::robot::{HeadCommand, Robot, WalkCommand};
use aibo_nav::sim::Simulator;
use aibo_nav::sim_robot::SimRobot;
use aibo_nav::world::{DEFAULT_WORLD, resolve};
use hw_bridge::robot_side::TekkotsuVersion;

#[test]
fn rendered_observations_over_the_bridge_equal_the_simulators() {
    let tmaze = resolve(DEFAULT_WORLD).unwrap();
    let world = &tmaze.world;
    let seed = 4;
    let fake = start_fake_aibo(
        world,
        &tmaze.assets,
        seed,
        &FakeAiboOptions {
            listen: "127.0.0.1".parse().unwrap(),
            port_offset: 10400,
            lockstep: true,
            version: TekkotsuVersion::Tekkotsu5,
            render: true,
        },
    )
    .unwrap();
    let mut config = AiboConfig::new("127.0.0.1");
    config.port_offset = 10400;
    config.mode = LinkMode::Lockstep;
    let mut aibo = AiboRobot::connect(&config).unwrap();

    let gpu = request_device().unwrap();
    let renderer = Renderer::new(&gpu.device, &gpu.queue, world, &tmaze.assets).unwrap();
    let mut sim = SimRobot::with_renderer(Simulator::new(world, seed).unwrap(), renderer);

    for k in 0..40u32 {
        if k % 10 == 1 {
            let walk = WalkCommand::new(1.0, 0.1 * (k as f32 / 10.0), 0.3);
            let head = HeadCommand::from_angles_rad(-0.2, 0.02 * k as f32, 0.1);
            for robot in [&mut sim as &mut dyn Robot, &mut aibo] {
                robot.send_walk(walk).unwrap();
                robot.send_head(head).unwrap();
            }
        }
        let expected = sim.next_observation().unwrap();
        let got = aibo.next_observation().unwrap();
        assert!(expected.image.is_some(), "the simulator renders");
        assert_eq!(got, expected, "frame {k}");
        assert_eq!(aibo.ground_truth(), sim.ground_truth(), "frame {k}");
    }
    aibo.shutdown();
    fake.shutdown();
}
