//! World files: the plot, the maze, the robot and every simulation parameter, in RON.
//!
//! A world file deserialises straight into [`World`] and the simulator's own parameter structs
//! (no parallel schema). Rules:
//! - every top-level section is required (a parameter section may be written `()` to take all its
//!   defaults), except `tracker` and `reward`, which may be left out;
//! - fields inside a parameter section take their documented defaults when left out;
//! - unknown fields are errors;
//! - angles are written as `*_deg` fields and converted to radians at load.
//!
//! `--world` takes a file or a built-in name ([`BUILT_IN_WORLDS`]: `tmaze`, the default,
//! `tmaze-mirrored`, `empty`, compiled in with anything they reference); [`resolve`] gives the
//! [`World`], the [`Assets`] its file references are read from and the [`WorldRef`] outputs
//! record. A file on disk wins when the argument names an existing path.
//!
//! A malformed file is refused with a [`WorldError`] that names the file and, for syntax, type,
//! missing and unknown fields, the line and column; semantic errors name the field path
//! (`walls[3].end`).
//!
//! ```text
//!        +y (2.5 m side)
//!         ^
//!         |   plot 3.4 m × 2.5 m, origin at its centre, z up
//!   ------+------> +x (3.4 m side)
//! ```

mod appearance;
mod builtin;
mod camera;
mod fnv;
mod geometry;
mod robot_params;
mod source;
mod tracking;
mod units;
mod validate;

pub use appearance::{LightChange, Lighting, Marker, Occluder, Surroundings, Texture};
pub use builtin::{BUILT_IN_WORLDS, BuiltInWorld, built_in};
pub use camera::{FrameSizeMismatch, RobotCamera, ZenithCamera};
pub use geometry::{Goal, Plot, StartPose, Wall, Workspace};
pub use robot_params::{
    HeadParams, IrSensor, PhysicsParams, RobotBody, SensorParams, WalkNoise, WalkParams,
};
pub use source::{Assets, ResolvedWorld, WorldRef, resolve, resolve_built_in};
pub use tracking::{
    GOAL_HEIGHT_M, RewardParams, TRUNK_TOP_IN_BODY_M, TrackerParams, marker_centres_in_body,
};
pub use validate::InvalidField;

pub(crate) use fnv::fnv1a64;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// The default `--world`: the built-in T-maze (the shipped `worlds/tmaze.ron`).
pub const DEFAULT_WORLD: &str = "tmaze";

/// A whole world: what a world file holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct World {
    /// A short name for logs and summaries.
    pub name: String,
    /// Seed of the world's procedural content (textures); the episode seed is separate.
    pub seed: u64,
    /// The plot of artificial grass.
    pub plot: Plot,
    /// The maze walls (may be empty, e.g. `worlds/empty.ron`).
    pub walls: Vec<Wall>,
    /// The goal landmark on the floor.
    pub goal: Goal,
    /// The robot's start pose and its random perturbation.
    pub start: StartPose,
    /// The rectangle the robot must stay in.
    pub workspace: Workspace,
    /// The robot camera's intrinsics.
    pub robot_camera: RobotCamera,
    /// The zenith camera above the plot.
    pub zenith_camera: ZenithCamera,
    /// Ambient and directional light, with scripted changes.
    pub lighting: Lighting,
    /// The lab around the plot.
    pub surroundings: Surroundings,
    /// Moving opaque occluders over the zenith view (may be empty).
    pub occluders: Vec<Occluder>,
    /// The robot's body and marker.
    pub robot: RobotBody,
    /// The walk engine.
    pub walk: WalkParams,
    /// Random errors of the walk.
    pub walk_noise: WalkNoise,
    /// The head's joints.
    pub head: HeadParams,
    /// The IR sensors and the accelerometer.
    pub sensors: SensorParams,
    /// Fixed-step physics.
    pub physics: PhysicsParams,
    /// The zenith tracker (optional section; default: [`TrackerParams::default`]).
    #[serde(default)]
    pub tracker: TrackerParams,
    /// The reward's radius and weights (optional section; default: [`RewardParams::default`]).
    #[serde(default)]
    pub reward: RewardParams,
}

/// Why a world file was refused.
#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    /// Neither an existing file nor a built-in world's name.
    #[error(
        "{}: no such world file (looked in {}) and no built-in world of that name (built-in: {})",
        path.display(),
        folder.display(),
        builtin::built_in_names()
    )]
    NotFound {
        /// The path as given.
        path: PathBuf,
        /// The folder it was looked for in: the current folder for a relative path.
        folder: PathBuf,
    },
    /// The file exists but could not be read.
    #[error("{}: cannot read world file: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error (its text is this error's; not a separate cause).
        error: std::io::Error,
    },
    /// Syntax, type, missing or unknown field: ron's message and position.
    #[error("{}:{line}:{column}: {message}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// Line (1-based).
        line: usize,
        /// Column (1-based).
        column: usize,
        /// What ron reports.
        message: String,
    },
    /// The file parsed but describes an impossible world.
    #[error("{}: {field}: {message}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Path of the offending field, e.g. `walls[3].end`.
        field: String,
        /// What is wrong.
        message: String,
    },
}

/// The folder a world file's relative file references (texture images) are resolved against:
/// the file's own folder (`.` for a bare file name). [`ResolvedWorld::assets`] says it for
/// built-in worlds too.
pub fn asset_dir(world_file: &Path) -> &Path {
    world_file.parent().unwrap_or(Path::new("."))
}

impl World {
    /// Loads and validates a world file, or a built-in world by name (as [`resolve`], which
    /// also gives the world's assets and its [`WorldRef`]).
    pub fn load(path: impl AsRef<Path>) -> Result<World, WorldError> {
        resolve(path).map(|r| r.world)
    }

    /// Parses and validates world text; `path` names it in errors.
    pub fn from_ron_str(text: &str, path: &Path) -> Result<World, WorldError> {
        let mut world: World = ron::de::from_str(text).map_err(|e| WorldError::Parse {
            path: path.to_path_buf(),
            line: e.span.start.line,
            column: e.span.start.col,
            message: e.code.to_string(),
        })?;
        world.validate().map_err(|e| WorldError::Invalid {
            path: path.to_path_buf(),
            field: e.field,
            message: e.message,
        })?;
        world.normalise();
        Ok(world)
    }

    /// Checks a world built in code as the loader checks a file: the first semantic error, named
    /// by its field path. [`World::load`] already does this.
    pub fn validate(&self) -> Result<(), InvalidField> {
        validate::validate(self)
    }

    /// The world with every random bias and noise source off (`--no-noise`); the gait's
    /// deterministic head motion stays.
    pub fn without_noise(mut self) -> World {
        self.walk_noise = WalkNoise::none();
        self.start.perturb_xy_m = 0.0;
        self.start.perturb_yaw_rad = 0.0;
        for s in [
            &mut self.sensors.near,
            &mut self.sensors.far,
            &mut self.sensors.chest,
        ] {
            s.relative_sigma = 0.0;
            s.absolute_sigma_mm = 0.0;
        }
        self.sensors.accel_sigma_m_per_s2 = 0.0;
        self
    }

    fn normalise(&mut self) {
        let (x, y, z) = self.lighting.direction;
        let n = (x * x + y * y + z * z).sqrt();
        self.lighting.direction = (x / n, y / n, z / n);
    }
}
