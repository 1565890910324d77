//! Experiments of the thesis's chapter 4, in simulation, with ground truth.
//!
//! Each experiment is an entry of [`EXPERIMENTS`]: a name (`aibo-nav experiment NAME`), a line
//! of help, and a function from [`ExperimentOptions`] to an [`ExperimentReport`] (a markdown
//! table beside the thesis's figures, and the JSON `{"ours", "thesis", "criterion", "timing"}`
//! that `aibo-nav experiment` writes to `DIR/NAME.json`). Adding an experiment is one file and
//! one entry.
//!
//! ```text
//!   sim_run:      a rendering SimRobot, a schedule of walk commands ─▶ frames + true poses (+ depth)
//!   ground_truth: true heading, true yaw change, match errors from the depth readback
//!   correspondences (Table 4.1) · forward_matching (Table 4.2) · turn_matching (Table 4.4)
//! ```
//!
//! Everything but the `timing` key is a function of the world, the seed and `--quick`.

mod correspondences;
mod forward_matching;
pub mod ground_truth;
pub mod sim_run;
mod turn_matching;

use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::render::RenderError;
use crate::robot::RobotError;
use crate::sim::SimError;
use crate::vision::{SurfParamsError, VisionError};
use crate::world::{World, WorldError};

/// What every experiment is run with.
#[derive(Debug, Clone, PartialEq)]
pub struct ExperimentOptions {
    /// The world file.
    pub world: PathBuf,
    /// The episode's seed.
    pub seed: u64,
    /// A short run (for tests and CI): fewer frame pairs.
    pub quick: bool,
}

/// An experiment's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct ExperimentReport {
    /// A markdown table of ours beside the thesis's figures.
    pub markdown: String,
    /// Our figures (deterministic).
    pub ours: Value,
    /// The thesis's figures.
    pub thesis: Value,
    /// How ours are judged against the thesis's, in words.
    pub criterion: String,
    /// Wall-clock measurements (not deterministic).
    pub timing: Value,
}

impl ExperimentReport {
    /// The JSON written to `DIR/NAME.json`.
    pub fn to_json(&self) -> Value {
        serde_json::json!({
            "ours": self.ours,
            "thesis": self.thesis,
            "criterion": self.criterion,
            "timing": self.timing,
        })
    }
}

/// Why an experiment could not run.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// The world file.
    #[error(transparent)]
    World(#[from] WorldError),
    /// The simulator.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The renderer.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// The robot backend.
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// The vision module.
    #[error(transparent)]
    Vision(#[from] VisionError),
    /// SURF's parameters.
    #[error(transparent)]
    Surf(#[from] SurfParamsError),
}

/// An experiment of the registry.
#[derive(Debug, Clone, Copy)]
pub struct Experiment {
    /// Its name on the command line.
    pub name: &'static str,
    /// One line of help.
    pub about: &'static str,
    /// Runs it.
    pub run: fn(&ExperimentOptions) -> Result<ExperimentReport, ExperimentError>,
}

/// Every experiment, in the order of the thesis's tables.
pub const EXPERIMENTS: &[Experiment] = &[
    Experiment {
        name: "correspondences",
        about: "Table 4.1: exhaustive search against the KD-tree (time, correspondences)",
        run: correspondences::run,
    },
    Experiment {
        name: "forward-matching",
        about: "Table 4.2: 80 forward pairs (correspondences, vanishing points against the truth)",
        run: forward_matching::run,
    },
    Experiment {
        name: "turn-matching",
        about: "Table 4.4: 125 turning pairs (correspondences, steering against the truth)",
        run: turn_matching::run,
    },
];

/// The experiment of this name.
pub fn find(name: &str) -> Option<&'static Experiment> {
    EXPERIMENTS.iter().find(|e| e.name == name)
}

/// The world of the options and the folder its texture files are relative to.
pub fn load_world(options: &ExperimentOptions) -> Result<(World, PathBuf), ExperimentError> {
    let world = World::load(&options.world)?;
    let dir = options
        .world
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."));
    Ok((world, dir))
}

/// A share as a percentage, rounded to 0.01.
pub fn pct(share: f64) -> f64 {
    (share * 10_000.0).round() / 100.0
}

/// A markdown table.
pub fn table(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut out = format!(
        "| {} |\n|{}\n",
        header.join(" | "),
        " --- |".repeat(header.len())
    );
    for r in rows {
        out += &format!("| {} |\n", r.join(" | "));
    }
    out
}
