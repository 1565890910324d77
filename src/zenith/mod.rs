//! The overhead (zenith) camera of the lab: a source of top-down sRGB frames for the reward and
//! for recordings.
//!
//! ```text
//!   --zenith sim            the renderer's zenith view, the robot standing at its start pose
//!   --zenith dir:PATH       a folder of recorded frames (PNG/JPEG), replayed in name order
//!   --zenith v4l2:/dev/vN   a V4L2 webcam (cargo feature `v4l2`; its bindings need libclang)
//!   --zenith fake:          the lockstep fake robot's zenith view of its live body, over the
//!                           robot's own lockstep link (`--backend aibo` against `fake-aibo
//!                           --lockstep`; `AiboRobot::zenith_frame`, no source of its own here)
//! ```
//!
//! Every source yields [`ZenithFrame`]s: an RGB image (sRGB, like a webcam; CONVENTIONS.md
//! "Zenith camera").

mod dir;
mod grab;
mod sim;
mod spec;
#[cfg(feature = "v4l2")]
mod v4l2;

pub use dir::DirSource;
pub use grab::{GrabReport, grab_frames};
pub use sim::SimZenith;
pub use spec::ZenithSpec;
#[cfg(feature = "v4l2")]
pub use v4l2::V4l2Source;

use std::path::PathBuf;

/// One zenith frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ZenithFrame {
    /// The image, 8-bit sRGB.
    pub image: image::RgbImage,
}

/// Why a zenith source failed.
#[derive(Debug, thiserror::Error)]
pub enum ZenithError {
    /// The `--zenith` value is not one of the forms.
    #[error(
        "--zenith {given:?}: {reason} (expected sim, dir:PATH or v4l2:/dev/videoN; fake: with --backend aibo against fake-aibo --lockstep)"
    )]
    BadSpec {
        /// The value given.
        given: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A recorded frame could not be read.
    #[error("{}: {reason}", path.display())]
    File {
        /// The file or folder.
        path: PathBuf,
        /// What went wrong.
        reason: String,
    },
    /// The recording has no more frames.
    #[error("{}: the recording ends after {frames} frames", path.display())]
    Exhausted {
        /// The folder.
        path: PathBuf,
        /// Frames it held.
        frames: u32,
    },
    /// The camera device failed.
    #[error("{device}: {reason}")]
    Device {
        /// The device path.
        device: String,
        /// What went wrong.
        reason: String,
    },
    /// The source kind is not available in this build or at this point.
    #[error("{0}")]
    Unavailable(String),
    /// The world of the `sim` source was refused.
    #[error(transparent)]
    World(#[from] crate::world::WorldError),
}

/// A source of zenith frames.
pub trait ZenithSource {
    /// The next frame.
    fn next_frame(&mut self) -> Result<ZenithFrame, ZenithError>;

    /// What the source is, in the `--zenith` syntax.
    fn describe(&self) -> String;
}
