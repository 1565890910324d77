//! Experiments of the thesis's chapter 4, in simulation, with ground truth.
//!
//! Each experiment is an entry of [`EXPERIMENTS`]: a name (`aibo-nav experiment NAME`), a line
//! of help, and a function from [`ExperimentOptions`] to an [`ExperimentReport`] (a markdown
//! table beside the thesis's figures, and the JSON `{"ours", "thesis", "criterion", "timing"}`
//! that `aibo-nav experiment` writes to `DIR/NAME.json`). Adding an experiment is one file and
//! one entry. The control experiments keep the JSON layout their issue fixes (`closed_loop`,
//! `open_loop`, `thesis`, `timing`, or `rows`, `thesis`, `timing`) in [`ExperimentReport::json`]
//! and write more files beside it (`NAME.csv`, one row per run; `forward-control.png`).
//!
//! ```text
//!   sim_run:      a rendering SimRobot, a schedule of walk commands ─▶ frames + true poses (+ depth)
//!   ground_truth: true heading, true yaw change, match errors from the depth readback
//!   correspondences (Table 4.1) · forward_matching (Table 4.2) · turn_matching (Table 4.4)
//!   episode:      one action (control::ActionRunner) from the start pose ─▶ its true path
//!   forward_control (Table 4.3) · turn_control (Table 4.5), closed vs open loop; paths, stats
//!   views:        free space reachable from the start, poses in it, robot-camera views at them
//!   dictionary:   a world's Bag-of-Visual-Words dictionary from its views; the cache of the
//!                 default one and `resolve_dictionary` (the one resolver of `--dictionary`)
//!   retrieval (Tables 4.6–4.8): `DIR/retrieval.json` and `DIR/retrieval.png`
//!   tracking (Table 4.9): the zenith tracker, ROI vs full frame, clear vs occluded drives
//! ```
//!
//! Everything but the `timing` key is a function of the world, the seed, `--quick` and
//! `--runs` (and, for `retrieval`, the dictionary world and seed, and the graphics adapter the
//! views are rendered on).

pub mod aibo_env;
pub mod chapter4;
mod correspondences;
pub mod dictionary;
mod episode;
mod figures;
pub mod forward_control;
mod forward_matching;
pub mod ground_truth;
pub mod learning;
pub mod learning_env;
pub mod learning_shard;
mod paths;
mod retrieval;
pub mod sim_run;
pub mod stats;
mod tracking;
pub mod turn_control;
mod turn_matching;
pub mod views;

pub use dictionary::resolve_dictionary;
pub use episode::{
    ControlConfig, Episode, EpisodeSpec, Prepared, action_params_for_world, prepare, run_episode,
};
pub use figures::vanishing_point_overlay;
pub use paths::{CLOSED_LOOP_COLOUR, OPEN_LOOP_COLOUR, draw_paths_over_zenith};
pub use stats::{median, quantile, round_to, wilson};

use std::ops::Range;
use std::path::PathBuf;

use serde_json::Value;

use crate::bovw::{BovwError, DictionaryError};
use crate::recording::DriveError;
use crate::render::RenderError;
use crate::robot::RobotError;
use crate::sim::SimError;
use crate::vision::{SurfParamsError, VisionError};
use crate::world::{Assets, World, WorldError};

/// The seeds the controllers and estimators were tuned on: every parameter of `vision` and
/// `control` that was chosen by looking at experiment figures was chosen at the experiments'
/// old default seed 0, whose runs drew seeds 0.. upwards (forward-control's 50 runs: 0–49,
/// turn-control's 6 × 20: 0–119, the matching experiments: 0). No default evaluation uses them.
pub const TUNING_SEEDS: Range<u64> = 0..120;

/// The default first seed of every experiment (`--seed`): evaluations run on seeds from here
/// up (at most 6 × 20 of them in the thesis's run counts), disjoint from [`TUNING_SEEDS`].
pub const EVALUATION_SEED: u64 = 10_000;

/// Whether the seeds `first..first + count` avoid every tuning seed.
pub fn disjoint_from_tuning(first: u64, count: u64) -> bool {
    let end = first.saturating_add(count);
    !(first < TUNING_SEEDS.end && TUNING_SEEDS.start < end)
}

/// What every experiment is run with.
#[derive(Debug, Clone, PartialEq)]
pub struct ExperimentOptions {
    /// The world: a file or a built-in name (`--world`, as [`crate::world::resolve`] takes it).
    pub world: PathBuf,
    /// The episode's seed (the control experiments: the first run's; default
    /// [`EVALUATION_SEED`]).
    pub seed: u64,
    /// A short run (for tests and CI): fewer frame pairs, fewer runs.
    pub quick: bool,
    /// The smallest run that still exercises the experiment's code (`reproduce --smoke`): a
    /// few frame pairs, one run per mode (and angle). Its figures are not results. Wins over
    /// `quick`; `runs` wins over both.
    pub smoke: bool,
    /// Runs (the control experiments: per mode, or per angle and mode); `None`: the
    /// experiment's default for `quick`.
    pub runs: Option<usize>,
    /// The world whose views the dictionaries are built from (`retrieval`); `None`: `world`.
    pub world_dictionary: Option<PathBuf>,
    /// The dictionaries' own seed (`retrieval`; default 0).
    pub dictionary_seed: u64,
    /// More worlds (`learning`: every world is learned; empty: the experiment's default).
    pub worlds: Vec<PathBuf>,
    /// The experiment's output folder (`learning` keeps its resumable runs under it).
    pub out: Option<PathBuf>,
    /// A dictionary file (`learning`; `None`: each world's default).
    pub dictionary: Option<PathBuf>,
    /// Fresh evaluation episodes per run (`learning`; `None`: 20, quick 10).
    pub fresh_episodes: Option<usize>,
    /// Also play each final policy's fresh episodes sampled from it, as it trained
    /// (`learning`: reported beside the greedy ones, never instead).
    pub fresh_sampled: bool,
    /// Experiments per run (`learning`; `None`: the thesis's 20).
    pub max_experiments: Option<u32>,
    /// Open-loop actions (`learning`: tests and smoke runs only).
    pub open_loop: bool,
    /// The learners (`learning`: NAC presets and baselines by name, as `train --config` takes
    /// them; empty: the experiment's default set).
    pub learners: Vec<String>,
}

impl Default for ExperimentOptions {
    /// The default world ([`crate::world::DEFAULT_WORLD`]), [`EVALUATION_SEED`], the thesis's
    /// sizes (neither quick nor smoke), each experiment's default runs.
    fn default() -> Self {
        Self {
            world: PathBuf::from(crate::world::DEFAULT_WORLD),
            seed: EVALUATION_SEED,
            quick: false,
            smoke: false,
            runs: None,
            world_dictionary: None,
            dictionary_seed: 0,
            worlds: Vec::new(),
            out: None,
            dictionary: None,
            fresh_episodes: None,
            fresh_sampled: false,
            max_experiments: None,
            open_loop: false,
            learners: Vec::new(),
        }
    }
}

/// An experiment's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct ExperimentReport {
    /// A markdown table of ours beside the thesis's figures.
    pub markdown: String,
    /// The JSON written to `DIR/NAME.json`: [`standard_json`]'s layout, or the one an
    /// experiment's issue fixes (the control experiments). Everything but its `timing` key is
    /// deterministic.
    pub json: Value,
    /// More files to write beside `NAME.json`: (file name, bytes).
    pub files: Vec<(String, Vec<u8>)>,
}

/// The standard JSON of an experiment: `{"ours", "thesis", "criterion", "timing"}`, with our
/// figures (deterministic), the thesis's, how ours are judged against the thesis's (in words)
/// and wall-clock measurements (not deterministic).
pub fn standard_json(ours: Value, thesis: Value, criterion: &str, timing: Value) -> Value {
    serde_json::json!({
        "ours": ours,
        "thesis": thesis,
        "criterion": criterion,
        "timing": timing,
    })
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
    /// A drive (an action's episode).
    #[error(transparent)]
    Drive(#[from] DriveError),
    /// Encoding an image.
    #[error(transparent)]
    Image(#[from] image::ImageError),
    /// Encoding JSON.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// The zenith tracker.
    #[error(transparent)]
    Tracker(#[from] crate::tracking::TrackerError),
    /// The learning (environment, training, checkpoints, policy files).
    #[error("{0}")]
    Learning(String),
    /// A dictionary file.
    #[error(transparent)]
    Dictionary(#[from] DictionaryError),
    /// The state encoder.
    #[error(transparent)]
    Bovw(#[from] BovwError),
    /// A file the experiment reads (a world's texture, say) or a folder it makes.
    #[error("{}: {source}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Neither `XDG_CACHE_HOME` nor `HOME` says where the dictionary cache is.
    #[error(
        "no cache folder for the default dictionary: set XDG_CACHE_HOME or HOME, or pass --dictionary FILE"
    )]
    NoCacheDir,
    /// The world leaves no room for the views asked for.
    #[error("cannot place the {what}: {why}")]
    Poses {
        /// Which views ("database views").
        what: &'static str,
        /// Why not.
        why: &'static str,
    },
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
        name: "forward-control",
        about: "Table 4.3: FORWARD 1.5 m down the stem, closed loop (vanishing point) and open loop",
        run: forward_control::run_experiment,
    },
    Experiment {
        name: "turn-matching",
        about: "Table 4.4: 125 turning pairs (correspondences, steering against the truth)",
        run: turn_matching::run,
    },
    Experiment {
        name: "turn-control",
        about: "Table 4.5: turns of ±20, ±45, ±90° in place, closed loop (head leads) and open loop",
        run: turn_control::run_experiment,
    },
    Experiment {
        name: "retrieval",
        about: "Tables 4.6–4.8: image retrieval with Bag-of-Visual-Words dictionaries of 25–200 words",
        run: retrieval::run,
    },
    Experiment {
        name: "learning",
        about: "Table 4.10: NAC (presets 1, 2, 3, robust) and baselines learning the T-maze, fresh greedy episodes",
        run: learning::run_experiment,
    },
    Experiment {
        name: "tracking",
        about: "Table 4.9: the zenith tracker with and without its ROI, clear and occluded drives",
        run: tracking::run,
    },
];

/// The experiment of this name.
pub fn find(name: &str) -> Option<&'static Experiment> {
    EXPERIMENTS.iter().find(|e| e.name == name)
}

/// The world of the options (a file or a built-in name, as [`crate::world::resolve`]) and
/// where its texture files are read from.
pub fn load_world(options: &ExperimentOptions) -> Result<(World, Assets), ExperimentError> {
    let resolved = crate::world::resolve(&options.world)?;
    Ok((resolved.world, resolved.assets))
}

/// A share as a percentage, rounded to 0.01.
pub fn pct(share: f64) -> f64 {
    (share * 10_000.0).round() / 100.0
}

/// A progress bar on stderr for long experiments (hidden when stderr is not a terminal):
/// call it with (runs done, runs in all).
pub fn progress_bar(name: &str) -> impl FnMut(usize, usize) {
    progress_bar_with_unit(name, "runs")
}

/// As [`progress_bar`], counting `unit` (e.g. "views").
pub fn progress_bar_with_unit(name: &str, unit: &str) -> impl FnMut(usize, usize) {
    let bar = indicatif::ProgressBar::new(0);
    if let Ok(style) = indicatif::ProgressStyle::with_template(&format!(
        "{{prefix}} [{{bar:30}}] {{pos}}/{{len}} {unit}, {{elapsed}} (eta {{eta}})"
    )) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix(name.to_string());
    move |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
        if done >= total {
            bar.finish_and_clear();
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_evaluation_seeds_avoid_the_tuning_seeds() {
        // The largest default run count is turn-control's 6 × 20.
        assert!(disjoint_from_tuning(EVALUATION_SEED, 120));
        assert!(!disjoint_from_tuning(0, 50));
        assert!(!disjoint_from_tuning(100, 50));
        assert!(disjoint_from_tuning(TUNING_SEEDS.end, 1000));
        assert_eq!(ExperimentOptions::default().seed, EVALUATION_SEED);
        for name in ["correspondences", "forward-matching", "forward-control"] {
            assert!(find(name).is_some(), "{name}");
        }
    }
}
