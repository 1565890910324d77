//! Experiments of the thesis's chapter 4, in simulation, with ground truth. Each prints a
//! markdown table with the thesis's figures beside ours and writes `DIR/NAME.json` (results,
//! `thesis`, and wall-clock figures under `timing`) and `DIR/NAME.csv` (one row per run).
//!
//! | file | experiment |
//! | --- | --- |
//! | `forward_control.rs` | `forward-control`, Table 4.3: FORWARD 1.5 m, closed vs open loop |
//! | `turn_control.rs` | `turn-control`, Table 4.5: turns of ±20, ±45, ±90°, closed vs open loop |
//! | `episode.rs` | one action from the start pose, with its ground-truth path |
//! | `paths.rs` | ground-truth paths over the zenith view |
//! | `stats.rs` | medians and percentiles, stable rounding |

mod episode;
pub mod forward_control;
mod paths;
mod stats;
pub mod turn_control;

pub use episode::{Episode, action_params_for_world, run_episode};
pub use paths::{CLOSED_LOOP_COLOUR, OPEN_LOOP_COLOUR, draw_paths_over_zenith};
pub use stats::{median, quantile, round_to};
