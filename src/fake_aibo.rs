//! The fake Aibo: [`SimRobot`] behind the robot side of `hw-bridge`, so that `--backend aibo`
//! can be driven and tested without a robot (`aibo-nav fake-aibo`).
//!
//! ```text
//!   hw-bridge FakeAibo (servers, clock) ── RobotBody ──▶ SimBody ──▶ SimRobot (sim [+ render])
//!     apply_walk [f, s, r]   ──▶ SimRobot::send_walk(WalkCommand)
//!     apply_head [t, p, n]   ──▶ SimRobot::send_head(HeadCommand)
//!     step                   ──▶ SimRobot::next_observation + ground_truth
//!                                Observation → world-state record + camera frame
//!     reset (seed, e)        ──▶ SimRobot::new(Simulator::new(world, experiment_seed(seed, e))),
//!                                the renderer moved over (as the learning's SimBackend does)
//!     zenith                 ──▶ SimRobot::render_zenith (480×360 sRGB of the live robot)
//! ```
//!
//! The world-state record carries what an [`Observation`] holds, at Tekkotsu's indices (head
//! joints in `outputs[12..15]`, IR in `sensors[0..3]`, the accelerometer in `sensors[3..6]`);
//! the rest is zero. Frames: in lockstep the simulator's linear grey, sent as is (flagged linear);
//! free running they are gamma-coded like the real camera's (`aibo_robot::linear_to_coded_table`).
//! The fake robot renders the robot camera by default; without a renderer (`--no-render`) it
//! sends no frames in lockstep and black frames of the robot camera's size free running, so a
//! free-running client still gets its 30 Hz stream.

use std::net::IpAddr;

use hw_bridge::Ports;
use hw_bridge::codec::{Truth, WorldState, world_state_offsets as ws};
use hw_bridge::robot_side::{
    BodyError, BodyFrame, FakeAibo, FakeAiboConfig, FakeMode, GrayImage, RgbImage, RobotBody,
    TekkotsuVersion,
};

use crate::aibo_robot::{apply_luminance_table, linear_to_coded_table};
use crate::robot::{HeadCommand, Observation, Robot, WalkCommand};
use crate::sim::{Simulator, experiment_seed};
use crate::sim_robot::SimRobot;
use crate::world::{Assets, World};

/// [`SimRobot`] as the fake robot's body.
pub struct SimBody {
    robot: SimRobot,
    lockstep: bool,
    to_coded: [u8; 256],
    camera_size: (u32, u32),
}

impl SimBody {
    /// Wraps `robot`; `lockstep` chooses linear frames (and no frame without a renderer).
    pub fn new(robot: SimRobot, lockstep: bool) -> Self {
        let camera = &robot.simulator().world().robot_camera;
        let camera_size = (camera.width, camera.height);
        Self {
            robot,
            lockstep,
            to_coded: linear_to_coded_table(),
            camera_size,
        }
    }
}

/// The world-state record of an observation.
pub fn world_state_of(obs: &Observation) -> WorldState {
    let mut record = WorldState {
        timestamp_ms: obs.timestamp_ms,
        ..WorldState::default()
    };
    record.outputs[ws::OUTPUT_NECK_TILT] = obs.head.tilt_rad;
    record.outputs[ws::OUTPUT_NECK_PAN] = obs.head.pan_rad;
    record.outputs[ws::OUTPUT_NECK_NOD] = obs.head.nod_rad;
    record.sensors[ws::SENSOR_NEAR_IR] = obs.ir.near_mm;
    record.sensors[ws::SENSOR_FAR_IR] = obs.ir.far_mm;
    record.sensors[ws::SENSOR_CHEST_IR] = obs.ir.chest_mm;
    record.sensors[ws::SENSOR_B_ACCEL..ws::SENSOR_B_ACCEL + 3].copy_from_slice(&obs.accel_m_per_s2);
    record
}

fn body_error(e: impl std::fmt::Display) -> BodyError {
    BodyError(e.to_string())
}

impl RobotBody for SimBody {
    fn apply_walk(&mut self, [forward, strafe, turn]: [f32; 3]) -> Result<(), BodyError> {
        self.robot
            .send_walk(WalkCommand::new(forward, strafe, turn))
            .map_err(body_error)
    }

    fn apply_head(&mut self, [tilt, pan, nod]: [f32; 3]) -> Result<(), BodyError> {
        self.robot
            .send_head(HeadCommand { tilt, pan, nod })
            .map_err(body_error)
    }

    fn step(&mut self) -> Result<BodyFrame, BodyError> {
        let mut obs = self.robot.next_observation().map_err(body_error)?;
        let truth = self.robot.ground_truth().map(Truth::from);
        let image = match (obs.image.take(), self.lockstep) {
            (Some(frame), lockstep) => {
                let (width, height) = (frame.width(), frame.height());
                let mut pixels = frame.into_pixels();
                if !lockstep {
                    apply_luminance_table(&self.to_coded, &mut pixels);
                }
                Some(GrayImage {
                    width,
                    height,
                    pixels,
                })
            }
            (None, true) => None,
            (None, false) => {
                let (w, h) = self.camera_size;
                Some(GrayImage {
                    width: w,
                    height: h,
                    pixels: vec![0; w as usize * h as usize],
                })
            }
        };
        Ok(BodyFrame {
            camera_frame: obs.frame,
            timestamp_ms: obs.timestamp_ms,
            image,
            linear_luminance: self.lockstep,
            world_state: world_state_of(&obs),
            truth,
        })
    }

    fn can_reset(&self) -> bool {
        true
    }

    /// A new episode exactly as the learning's simulated backend starts one: a fresh simulator
    /// of the same world seeded with [`experiment_seed`], time and frames from 0, the renderer
    /// reused.
    fn reset(&mut self, seed: u64, experiment: u32) -> Result<(), BodyError> {
        let world = self.robot.simulator().world().clone();
        let sim = Simulator::new(&world, experiment_seed(seed, experiment)).map_err(body_error)?;
        let renderer = self.robot.take_renderer();
        self.robot = SimRobot::new(sim);
        if let Some(r) = renderer {
            self.robot.attach_renderer(r);
        }
        Ok(())
    }

    fn has_zenith(&self) -> bool {
        self.robot.renderer().is_some()
    }

    fn zenith(&mut self) -> Result<Option<RgbImage>, BodyError> {
        let view = self.robot.render_zenith().map_err(body_error)?;
        Ok(view.map(|image| RgbImage {
            width: image.width(),
            height: image.height(),
            pixels: image.into_raw(),
        }))
    }
}

/// How to run a fake Aibo.
#[derive(Debug, Clone)]
pub struct FakeAiboOptions {
    /// Address to listen on (default 127.0.0.1).
    pub listen: IpAddr,
    /// Added to every port.
    pub port_offset: u16,
    /// Lockstep instead of real time.
    pub lockstep: bool,
    /// The Controller's menu names.
    pub version: TekkotsuVersion,
    /// Attach the renderer, so the camera server sends the simulated robot camera (otherwise no
    /// frames in lockstep, black ones free running).
    pub render: bool,
}

/// Builds the simulator for `world` (texture files read from `assets`,
/// [`crate::world::ResolvedWorld::assets`]) and `seed` and starts a fake Aibo serving it.
pub fn start_fake_aibo(
    world: &World,
    assets: &Assets,
    seed: u64,
    options: &FakeAiboOptions,
) -> anyhow::Result<FakeAibo> {
    let in_world = |e: &dyn std::fmt::Display| anyhow::anyhow!("world \"{}\": {e}", world.name);
    let robot = if options.render {
        SimRobot::rendering(world, assets, seed).map_err(|e| in_world(&e))?
    } else {
        SimRobot::new(Simulator::new(world, seed).map_err(|e| in_world(&e))?)
    };
    let body = SimBody::new(robot, options.lockstep);
    let ports = Ports::default().with_offset(options.port_offset)?;
    let config = FakeAiboConfig {
        listen: options.listen,
        ports,
        mode: if options.lockstep {
            FakeMode::Lockstep
        } else {
            FakeMode::FreeRunning
        },
        // The simulator's walk has the walk server's 3 s dead-man already.
        walk_timeout: None,
        // 5.x: the e-stop's 400 ms fade and a head released at its target, as on 5.04.
        ..FakeAiboConfig::for_version(options.version)
    };
    Ok(FakeAibo::start(config, Box::new(body))?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::DEFAULT_WORLD;

    fn robot() -> SimRobot {
        let world = World::load(DEFAULT_WORLD).unwrap();
        SimRobot::new(Simulator::new(&world, 5).unwrap())
    }

    #[test]
    fn a_step_carries_the_observation_at_tekkotsus_indices_and_the_truth() {
        let mut reference = robot();
        let mut body = SimBody::new(robot(), true);
        for _ in 0..3 {
            reference
                .send_walk(WalkCommand::new(1.0, 0.0, 0.2))
                .unwrap();
            body.apply_walk([1.0, 0.0, 0.2]).unwrap();
            let obs = reference.next_observation().unwrap();
            let frame = body.step().unwrap();
            assert_eq!(frame.camera_frame, obs.frame);
            assert_eq!(frame.timestamp_ms, obs.timestamp_ms);
            let ws = &frame.world_state;
            assert_eq!(
                ws.head_angles_rad(),
                (obs.head.tilt_rad, obs.head.pan_rad, obs.head.nod_rad)
            );
            assert_eq!(ws.ir_mm(), (obs.ir.near_mm, obs.ir.far_mm, obs.ir.chest_mm));
            assert_eq!(ws.accel_m_per_s2(), obs.accel_m_per_s2);
            let truth = frame.truth.unwrap();
            assert_eq!(truth.x_m, reference.ground_truth().unwrap().x_m);
            assert!(frame.linear_luminance);
        }
    }

    #[test]
    fn without_a_renderer_lockstep_sends_no_frame_and_free_running_a_black_one() {
        assert!(SimBody::new(robot(), true).step().unwrap().image.is_none());
        let frame = SimBody::new(robot(), false).step().unwrap();
        let image = frame.image.unwrap();
        assert_eq!((image.width, image.height), (208, 160));
        assert!(image.pixels.iter().all(|&p| p == 0));
        assert!(!frame.linear_luminance);
    }
}
