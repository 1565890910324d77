//! Why a rendering [`SimRobot`](super::SimRobot) could not be built.

use crate::render::RenderError;
use crate::sim::SimError;

/// Errors of [`SimRobot::rendering`](super::SimRobot::rendering): the simulator or the renderer
/// (no graphics adapter, a texture file that cannot be used) could not be built.
#[derive(Debug, thiserror::Error)]
pub enum SimRobotError {
    /// The simulator refused the world.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// No device, or the renderer refused the world.
    #[error(transparent)]
    Render(#[from] RenderError),
}
