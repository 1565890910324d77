//! Why rendering failed.

use std::path::PathBuf;

/// The message for a machine without any usable graphics adapter (issue 3, item 6).
pub const NO_ADAPTER_MESSAGE: &str =
    "no graphics adapter found; on Debian/Ubuntu install mesa-vulkan-drivers";

/// Errors of the renderer and of getting a device for it.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter at all on the backends asked for (`WGPU_BACKEND`, default: the primary ones).
    #[error("{NO_ADAPTER_MESSAGE} (backends tried: {backends})")]
    NoAdapter {
        /// The backends that were searched, as wgpu names them.
        backends: String,
    },
    /// `WGPU_ADAPTER_NAME` is set, but no adapter's name contains it.
    #[error(
        "no graphics adapter matches WGPU_ADAPTER_NAME={wanted:?}; available: {}",
        available.join(", ")
    )]
    NoMatchingAdapter {
        /// The value of `WGPU_ADAPTER_NAME`.
        wanted: String,
        /// The names of the adapters that exist.
        available: Vec<String>,
    },
    /// The adapter refused to create a device.
    #[error("the graphics adapter {adapter:?} refused a device: {message}")]
    Device {
        /// The adapter's name.
        adapter: String,
        /// wgpu's reason.
        message: String,
    },
    /// A texture image named in the world file could not be used.
    #[error("{}: cannot use texture image: {message}", path.display())]
    TextureFile {
        /// The image file (resolved against the world file's folder).
        path: PathBuf,
        /// What was wrong.
        message: String,
    },
    /// The world asks for something the renderer does not do.
    #[error("{field}: {message}")]
    Unsupported {
        /// The world-file field, e.g. `robot_camera.distortion`.
        field: String,
        /// What is not supported, and what to do instead.
        message: String,
    },
    /// The device reported an error while building the scene or drawing a frame.
    #[error("graphics device error: {message}")]
    Gpu {
        /// wgpu's message.
        message: String,
    },
    /// Reading a frame back from the device failed.
    #[error("frame readback failed: {message}")]
    Readback {
        /// What failed.
        message: String,
    },
}
