//! The simulator's view from above: the renderer's zenith camera over an episode in which the
//! robot stands at its (perturbed) start pose; each frame advances simulated time by one camera
//! frame (1/30 s), so the gait's sway, the light schedule and the occluders move as in a run.

use super::{ZenithError, ZenithFrame, ZenithSource};
use crate::sim_robot::SimRobot;
use crate::world::{Assets, World};

/// The renderer's zenith view of a standing robot.
pub struct SimZenith {
    robot: SimRobot,
    /// Whether the first frame (the start pose, before any step) was delivered.
    started: bool,
}

impl std::fmt::Debug for SimZenith {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "SimZenith(started: {})", self.started)
    }
}

fn unavailable(e: impl std::fmt::Display) -> ZenithError {
    ZenithError::Unavailable(format!("--zenith sim: {e}"))
}

impl SimZenith {
    /// Builds the simulator and the renderer for `world` (texture files read from `assets`).
    pub fn open(world: &World, assets: impl Into<Assets>, seed: u64) -> Result<Self, ZenithError> {
        Ok(Self {
            robot: SimRobot::rendering(world, assets, seed).map_err(unavailable)?,
            started: false,
        })
    }
}

impl ZenithSource for SimZenith {
    fn next_frame(&mut self) -> Result<ZenithFrame, ZenithError> {
        if self.started {
            self.robot.simulator_mut().step_frame();
        }
        let image = self
            .robot
            .render_zenith()
            .map_err(unavailable)?
            .ok_or_else(|| unavailable("no renderer attached"))?;
        self.started = true;
        Ok(ZenithFrame { image })
    }

    fn describe(&self) -> String {
        "sim".into()
    }
}
