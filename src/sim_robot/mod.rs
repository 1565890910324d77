//! `SimRobot`: the simulator (and, once attached, the renderer) behind the `Robot` interface.
//!
//! ```text
//!   send_walk / send_head ──▶ Simulator::apply_walk / apply_head (the walk and head servers)
//!   next_observation      ──▶ Simulator::step_frame, then Simulator::observation
//!                             (+ the camera image, where a renderer is attached: posed by
//!                              Simulator::world_from_camera, the gait's bob, sway and roll
//!                              included)
//!   ground_truth          ──▶ Simulator::ground_truth (always Some)
//!   render_zenith         ──▶ the zenith camera's view of the current frame (renderer only)
//! ```
//!
//! The first [`next_observation`](Robot::next_observation) returns frame 0 at t = 0 without
//! stepping, so that a log's row 0 is the start pose before any command; every later call
//! advances one camera frame (1/30 s) and returns it.
//!
//! [`FrameRecorder`] wraps a rendering `SimRobot` and writes every frame's robot and zenith
//! images (`aibo-nav drive --frames`).

mod error;
mod frames;

pub use error::SimRobotError;
pub use frames::{FrameRecorder, FramesError, FramesWritten, draw_path};

use std::time::Instant;

use crate::render::{RenderError, Renderer, RobotView, SceneState, request_device};
use crate::robot::{GroundTruth, HeadCommand, Observation, Robot, RobotError, WalkCommand};
use crate::sim::Simulator;
use crate::world::{Assets, World};

/// Wall-clock seconds a [`SimRobot`] has spent in each part (a profile, never a result: no
/// output but the `timing` of a summary reads it).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SimRobotTiming {
    /// Stepping the physics and reading the sensors.
    pub physics_s: f64,
    /// Rendering: the robot camera's frames and the zenith views.
    pub render_s: f64,
}

impl std::ops::AddAssign for SimRobotTiming {
    fn add_assign(&mut self, other: Self) {
        self.physics_s += other.physics_s;
        self.render_s += other.render_s;
    }
}

/// The simulated ERS-7 as a [`Robot`].
#[derive(Debug)]
pub struct SimRobot {
    sim: Simulator,
    /// Whether frame 0 has been handed out (the next call steps).
    started: bool,
    /// The renderer of the simulator's world, when observations carry images.
    renderer: Option<Renderer>,
    /// Whether the next observation's image is to be rendered (the source's hint, reset to
    /// `true` after each observation).
    image_needed: bool,
    /// Time spent so far.
    timing: SimRobotTiming,
}

impl SimRobot {
    /// Wraps a simulator (physics only: observations carry no image).
    pub fn new(sim: Simulator) -> Self {
        Self {
            sim,
            started: false,
            renderer: None,
            image_needed: true,
            timing: SimRobotTiming::default(),
        }
    }

    /// Wraps a simulator with a renderer: every observation carries the robot camera's image.
    /// The renderer must have been built from the simulator's world
    /// (`Renderer::new(device, queue, sim.world(), assets)`).
    pub fn with_renderer(sim: Simulator, renderer: Renderer) -> Self {
        Self {
            sim,
            started: false,
            renderer: Some(renderer),
            image_needed: true,
            timing: SimRobotTiming::default(),
        }
    }

    /// The simulator of `world` (seeded with `seed`) with a renderer of the same world on a
    /// device of its own (texture files read from `assets`: a folder, or
    /// [`crate::world::ResolvedWorld::assets`]): every observation carries the robot camera's
    /// image.
    pub fn rendering(
        world: &World,
        assets: impl Into<Assets>,
        seed: u64,
    ) -> Result<Self, SimRobotError> {
        let sim = Simulator::new(world, seed)?;
        let gpu = request_device()?;
        let renderer = Renderer::new(&gpu.device, &gpu.queue, world, assets)?;
        Ok(Self::with_renderer(sim, renderer))
    }

    /// The renderer, if one is attached.
    pub fn renderer(&self) -> Option<&Renderer> {
        self.renderer.as_ref()
    }

    /// Attaches a renderer (built from the simulator's world): observations carry images again.
    pub fn attach_renderer(&mut self, renderer: Renderer) {
        self.renderer = Some(renderer);
    }

    /// Detaches and returns the renderer (to reuse it for another episode of the same world).
    pub fn take_renderer(&mut self) -> Option<Renderer> {
        self.renderer.take()
    }

    /// The moving parts of the scene now: the body pose (gait included) and simulated time.
    pub fn scene_state(&self) -> SceneState {
        SceneState {
            world_from_body: self.sim.world_from_body(),
            time_s: self.sim.time_s(),
        }
    }

    /// The zenith camera's view of the current frame (the robot, the light of the schedule,
    /// the occluders), or `None` without a renderer.
    pub fn render_zenith(&mut self) -> Result<Option<image::RgbImage>, RenderError> {
        let started = Instant::now();
        let state = self.scene_state();
        let frame = self
            .renderer
            .as_mut()
            .map(|r| r.render_zenith(&state))
            .transpose();
        self.timing.render_s += started.elapsed().as_secs_f64();
        frame
    }

    /// Wall-clock time spent so far in physics and in rendering (a profile).
    pub fn timing(&self) -> SimRobotTiming {
        self.timing
    }

    /// The robot camera's view of the current frame with its depth (ground-truth
    /// correspondences for experiments), or `None` without a renderer.
    pub fn render_robot_view(&mut self) -> Result<Option<RobotView>, RenderError> {
        let (state, camera) = (self.scene_state(), self.sim.world_from_camera());
        self.renderer
            .as_mut()
            .map(|r| r.render_robot(&camera, &state))
            .transpose()
    }

    /// The simulator, for ground truth, poses and the world.
    pub fn simulator(&self) -> &Simulator {
        &self.sim
    }

    /// The simulator, mutable (teleports in experiments).
    pub fn simulator_mut(&mut self) -> &mut Simulator {
        &mut self.sim
    }

    /// Unwraps the simulator.
    pub fn into_simulator(self) -> Simulator {
        self.sim
    }

    /// The observation of the current frame: the simulator's sensors through the Tekkotsu
    /// conversions, and the camera image (unless the source said nothing will look at it:
    /// [`Robot::hint_image_needed`]). This is the one place a renderer fills
    /// `Observation::image` (from `Simulator::world_from_camera` and the world).
    fn observe(&mut self) -> Result<Observation, RobotError> {
        let started = Instant::now();
        let mut observation = self.sim.observation();
        let state = self.scene_state();
        self.timing.physics_s += started.elapsed().as_secs_f64();
        let needed = std::mem::replace(&mut self.image_needed, true);
        if let Some(renderer) = self.renderer.as_mut().filter(|_| needed) {
            let started = Instant::now();
            let image = renderer
                .render_robot_image(&self.sim.world_from_camera(), &state)
                .map_err(|e| RobotError::Backend {
                    component: "render",
                    reason: e.to_string(),
                })?;
            observation.image = Some(image);
            self.timing.render_s += started.elapsed().as_secs_f64();
        }
        Ok(observation)
    }
}

impl Robot for SimRobot {
    fn send_walk(&mut self, command: WalkCommand) -> Result<(), RobotError> {
        self.sim.apply_walk(command);
        Ok(())
    }

    fn send_head(&mut self, command: HeadCommand) -> Result<(), RobotError> {
        self.sim.apply_head(command);
        Ok(())
    }

    fn next_observation(&mut self) -> Result<Observation, RobotError> {
        if self.started {
            let started = Instant::now();
            self.sim.step_frame();
            self.timing.physics_s += started.elapsed().as_secs_f64();
        } else {
            self.started = true;
        }
        self.observe()
    }

    fn ground_truth(&self) -> Option<GroundTruth> {
        Some(self.sim.ground_truth())
    }

    /// Skips rendering the next frame when `needed` is false (the renderer is what costs; the
    /// physics and the other sensors are the same either way).
    fn hint_image_needed(&mut self, needed: bool) {
        self.image_needed = needed;
    }
}
