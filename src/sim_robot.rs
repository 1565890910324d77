//! `SimRobot`: the simulator (and, once attached, the renderer) behind the `Robot` interface.
//!
//! ```text
//!   send_walk / send_head ──▶ Simulator::apply_walk / apply_head (the walk and head servers)
//!   next_observation      ──▶ Simulator::step_frame, then Simulator::observation
//!                             (+ the camera image, where a renderer is attached)
//!   ground_truth          ──▶ Simulator::ground_truth (always Some)
//! ```
//!
//! The first [`next_observation`](Robot::next_observation) returns frame 0 at t = 0 without
//! stepping, so that a log's row 0 is the start pose before any command; every later call
//! advances one camera frame (1/30 s) and returns it.

use crate::robot::{GroundTruth, HeadCommand, Observation, Robot, RobotError, WalkCommand};
use crate::sim::Simulator;

/// The simulated ERS-7 as a [`Robot`].
#[derive(Debug)]
pub struct SimRobot {
    sim: Simulator,
    /// Whether frame 0 has been handed out (the next call steps).
    started: bool,
}

impl SimRobot {
    /// Wraps a simulator (physics only: observations carry no image).
    pub fn new(sim: Simulator) -> Self {
        Self {
            sim,
            started: false,
        }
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
    /// conversions, and the camera image. This is the one place a renderer fills
    /// `Observation::image` (from `Simulator::world_from_camera` and the world).
    fn observe(&mut self) -> Observation {
        self.sim.observation()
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
            self.sim.step_frame();
        } else {
            self.started = true;
        }
        Ok(self.observe())
    }

    fn ground_truth(&self) -> Option<GroundTruth> {
        Some(self.sim.ground_truth())
    }
}
