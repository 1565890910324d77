//! What the fake robot needs from a simulator: apply commands, step one camera frame.

use crate::codec::{Truth, WorldState};

/// A simulator failure, in words.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct BodyError(pub String);

/// An 8-bit single-channel image, row-major.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GrayImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height` bytes.
    pub pixels: Vec<u8>,
}

/// An 8-bit sRGB image, 3 bytes (R, G, B) a pixel, row-major from the top row.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RgbImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height × 3` bytes.
    pub pixels: Vec<u8>,
}

/// What one step of the body produced.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyFrame {
    /// Camera frame number.
    pub camera_frame: u32,
    /// Robot clock at this frame (ms).
    pub timestamp_ms: u32,
    /// The camera image (`None` for a body without a renderer).
    pub image: Option<GrayImage>,
    /// Whether `image` is linear luminance (lockstep) or gamma-coded like the real camera.
    pub linear_luminance: bool,
    /// Joints and sensors; the server sets `timestamp_ms` and `frame` when it sends the record.
    pub world_state: WorldState,
    /// Ground truth, where the body knows it.
    pub truth: Option<Truth>,
}

/// A simulated robot body behind the fake robot's servers.
pub trait RobotBody: Send + 'static {
    /// Sets the walk command (forward, strafe, turn; normalised, as the walk server holds it).
    fn apply_walk(&mut self, walk: [f32; 3]) -> Result<(), BodyError>;
    /// Sets the head command (tilt, pan, nod; head-server wire values).
    fn apply_head(&mut self, head: [f32; 3]) -> Result<(), BodyError>;
    /// Advances to the next camera frame (the first call returns frame 0) and reports it.
    fn step(&mut self) -> Result<BodyFrame, BodyError>;

    /// Whether [`reset`](Self::reset) can restart an episode (the lockstep `RSET`; default: no).
    fn can_reset(&self) -> bool {
        false
    }

    /// Restarts the body for the episode of (`seed`, `experiment`): its time and frame count
    /// from 0, no command applied yet; the next [`step`](Self::step) returns that episode's
    /// frame 0. Only called when [`can_reset`](Self::can_reset) says so.
    fn reset(&mut self, seed: u64, experiment: u32) -> Result<(), BodyError> {
        let _ = (seed, experiment);
        Err(BodyError("this body cannot restart an episode".into()))
    }

    /// Whether [`zenith`](Self::zenith) renders the overhead view (the lockstep `ZNTH`;
    /// default: no).
    fn has_zenith(&self) -> bool {
        false
    }

    /// The zenith camera's view of the body as it is now (after the last step, or the start
    /// pose before the first), or `None` when the body renders nothing.
    fn zenith(&mut self) -> Result<Option<RgbImage>, BodyError> {
        Ok(None)
    }
}
