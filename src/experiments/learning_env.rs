//! The simulated backend of the learning's environment: a [`SimRobot`] with its renderer (built
//! once per run and reused across experiments) and the zenith camera's rendering of the live
//! robot, behind [`EnvBackend`], so that `rl` knows nothing of `sim` or `render`.
//!
//! ```text
//!   reset(seed, e) ─▶ Simulator::new(world, experiment_seed(seed, e)): start perturbation and
//!                     walk errors from (run seed, experiment index); time from 0
//!   robot()        ─▶ the SimRobot (renders the robot camera when the camera is needed)
//!   zenith_frame() ─▶ the renderer's zenith view of the robot at its current pose
//! ```

use image::RgbImage;

use super::ExperimentError;
use super::episode::action_params_for_world;
use crate::bovw::{Dictionary, StateEncoder};
use crate::control::{ActionParams, LoopMode};
use crate::render::{Gpu, Renderer};
use crate::rl::{BackendTiming, Env, EnvBackend, EnvConfig, EnvError};
use crate::robot::Robot;
use crate::sim::Simulator;
use crate::sim_robot::{SimRobot, SimRobotTiming};
use crate::tracking::Tracker;
use crate::world::{Assets, World};

pub use crate::sim::experiment_seed;

/// The simulator behind the environment.
pub struct SimBackend {
    world: World,
    robot: SimRobot,
    /// The renderer while the camera is not needed (detached from the robot).
    spare: Option<Renderer>,
    /// The physics and rendering time of the robots of earlier experiments, and of the zenith
    /// frames rendered with the spare renderer.
    carried: SimRobotTiming,
}

impl std::fmt::Debug for SimBackend {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "SimBackend({})", self.world.name)
    }
}

impl SimBackend {
    /// The backend of `world`, its renderer built once on `gpu` (texture files from
    /// `assets`).
    pub fn new(world: &World, assets: &Assets, gpu: &Gpu) -> Result<Self, ExperimentError> {
        let renderer = Renderer::new(&gpu.device, &gpu.queue, world, assets)?;
        let sim = Simulator::new(world, 0)?;
        Ok(Self {
            world: world.clone(),
            robot: SimRobot::with_renderer(sim, renderer),
            spare: None,
            carried: SimRobotTiming::default(),
        })
    }

    /// The simulated robot (ground truth, pictures).
    pub fn sim_robot(&self) -> &SimRobot {
        &self.robot
    }

    fn take_renderer(&mut self) -> Option<Renderer> {
        self.robot.take_renderer().or_else(|| self.spare.take())
    }
}

impl EnvBackend for SimBackend {
    fn reset(&mut self, seed: u64, experiment: u32) -> Result<(), EnvError> {
        let sim = Simulator::new(&self.world, experiment_seed(seed, experiment))
            .map_err(|e| EnvError::Backend(e.to_string()))?;
        let renderer = self.take_renderer();
        self.carried += self.robot.timing();
        self.robot = SimRobot::new(sim);
        if let Some(r) = renderer {
            self.robot.attach_renderer(r);
        }
        Ok(())
    }

    fn robot(&mut self) -> &mut dyn Robot {
        &mut self.robot
    }

    fn zenith_frame(&mut self) -> Result<RgbImage, EnvError> {
        let zenith = |e: crate::render::RenderError| EnvError::Zenith(e.to_string());
        if let Some(spare) = self.spare.as_mut() {
            let started = std::time::Instant::now();
            let frame = spare.render_zenith(&self.robot.scene_state());
            self.carried.render_s += started.elapsed().as_secs_f64();
            return frame.map_err(zenith);
        }
        self.robot
            .render_zenith()
            .map_err(zenith)?
            .ok_or_else(|| EnvError::Zenith("the simulated robot has no renderer".into()))
    }

    fn describe(&self) -> String {
        "sim".into()
    }

    fn timing(&self) -> BackendTiming {
        let mut t = self.carried;
        t += self.robot.timing();
        BackendTiming {
            physics_s: t.physics_s,
            render_s: t.render_s,
        }
    }

    fn camera_needed(&mut self, needed: bool) {
        if needed {
            if let Some(r) = self.spare.take() {
                self.robot.attach_renderer(r);
            }
        } else if let Some(r) = self.robot.take_renderer() {
            self.spare = Some(r);
        }
    }
}

/// The default γ of the reward's shaping for a learner without one (the baselines): the
/// `robust` preset's.
pub const DEFAULT_GAMMA: f64 = 0.95;

/// The learning's environment in `world` on the simulator: the state through `dictionary`, the
/// reward from the zenith tracker, actions closed loop (or open loop for tests), the reward's
/// shaping with the learner's `gamma`.
pub fn sim_env(
    world: &World,
    assets: &Assets,
    dictionary: Dictionary,
    mode: LoopMode,
    gamma: f64,
    gpu: &Gpu,
) -> Result<Env<SimBackend>, ExperimentError> {
    let backend = SimBackend::new(world, assets, gpu)?;
    let params = action_params_for_world(world);
    let encoder = StateEncoder::new(dictionary, params.vision.surf.clone())
        .map_err(|e| ExperimentError::Learning(e.to_string()))?;
    let tracker = Tracker::new(world).map_err(|e| ExperimentError::Learning(e.to_string()))?;
    let config = env_config(world, params, mode, gamma);
    Ok(Env::new(backend, encoder, tracker, config))
}

/// The environment's configuration in `world`, whatever the backend: the actions' `params`,
/// `mode`, 6 frames standing before a state, the world's reward shaped with `gamma`, truncated
/// after 3 lost actions.
pub fn env_config(world: &World, params: ActionParams, mode: LoopMode, gamma: f64) -> EnvConfig {
    EnvConfig {
        mode,
        action_params: params,
        settle_frames: 6,
        reward: world.reward.clone(),
        gamma,
        lost_limit: 3,
    }
}
