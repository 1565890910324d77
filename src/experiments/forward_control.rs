//! `forward-control`: the thesis's Table 4.3, in simulation, with ground truth.
//!
//! Each run walks FORWARD 1.5 m down the T-maze's stem from the world's start pose, perturbed by
//! the run's seed (±2 cm, ±3°), once closed loop (the vanishing point, Table 3.2) and once open
//! loop (full speed for the nominal time), with the same seed: the same start pose and the same
//! walk errors. The criteria are fixed so that the numbers mean the same in every run:
//!
//! ```text
//!   start pose's line: through the perturbed start, along its heading
//!   correct          the action completed (not vetoed, lost_lock, timed_out), walked 1.5 m
//!                    ± 10 % along the line, final |lateral| < 10 cm, |heading error| < 5°,
//!                    no wall contact on the way
//!   left deviation   otherwise, ended at +y of the line (in the start frame)
//!   right deviation  otherwise, ended at −y
//! ```
//!
//! Every rate comes with its 95 % Wilson interval; the JSON counts the actions' outcomes
//! (`outcomes`) and the median distance walked (`along_m_median`). Run i uses seed
//! `--seed + i`; the default `--seed` is [`super::EVALUATION_SEED`], disjoint from the
//! [`super::TUNING_SEEDS`] the controller was tuned on.
//!
//! Outputs: `DIR/forward-control.json` (`closed_loop`, `open_loop`, `thesis`, `timing`),
//! `DIR/forward-control.csv` (one row per run and mode), `DIR/forward-control.png` (the
//! ground-truth paths over the zenith view: closed loop white, open loop orange), and a
//! markdown table.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::Serialize;

use super::episode::{ControlConfig, Episode, EpisodeSpec, Prepared, prepare, run_episode};
use super::paths::draw_paths_over_zenith;
use super::stats::{count_with_interval, quantile, round_to, wilson_pct};
use super::{ExperimentError, ExperimentOptions, ExperimentReport, progress_bar};
use crate::control::{Action, LoopMode, Outcome};
use crate::render::{Gpu, request_device};

/// The experiment's name (file stem of its outputs).
pub const NAME: &str = "forward-control";

/// Correct: final |lateral error| below this (metres).
pub const LATERAL_LIMIT_M: f64 = 0.10;
/// Correct: final |heading error| below this (degrees).
pub const HEADING_LIMIT_DEG: f64 = 5.0;
/// The walk's extent (metres).
pub const EXTENT_M: f64 = 1.5;
/// Correct: the distance walked along the line within this share of the extent (±10 %).
pub const EXTENT_TOLERANCE: f64 = 0.10;

/// What to run (see [`ControlConfig`]).
pub type Config = ControlConfig;

/// How a run ended, by the criteria of the module docs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ForwardClass {
    /// Within 10 cm and 5° of the start pose's line, no wall contact.
    Correct,
    /// Otherwise, ended left of the line.
    LeftDeviation,
    /// Otherwise, ended right of the line.
    RightDeviation,
}

/// One run in one mode.
#[derive(Debug, Clone)]
pub struct ForwardRun {
    /// Run index.
    pub run: usize,
    /// Closed or open loop.
    pub mode: LoopMode,
    /// The episode (ground truth, the action's report).
    pub episode: Episode,
    /// Distance along the start pose's line (metres).
    pub along_m: f64,
    /// Lateral offset from the line, + left (metres).
    pub lateral_m: f64,
    /// Heading change from the start heading (degrees).
    pub heading_error_deg: f64,
    /// Whether the robot touched a wall.
    pub wall_contact: bool,
    /// The class.
    pub class: ForwardClass,
}

impl ForwardRun {
    fn new(run: usize, mode: LoopMode, episode: Episode) -> Self {
        let (along, lateral, heading) = episode.final_in_start_frame();
        let heading_deg = heading.to_degrees();
        let wall_contact = episode.touched_a_wall();
        let completed = episode.report.outcome == Some(Outcome::Completed);
        let class = if completed
            && (along - EXTENT_M).abs() <= EXTENT_TOLERANCE * EXTENT_M
            && lateral.abs() < LATERAL_LIMIT_M
            && heading_deg.abs() < HEADING_LIMIT_DEG
            && !wall_contact
        {
            ForwardClass::Correct
        } else if lateral > 0.0 {
            ForwardClass::LeftDeviation
        } else {
            ForwardClass::RightDeviation
        };
        Self {
            run,
            mode,
            episode,
            along_m: along,
            lateral_m: lateral,
            heading_error_deg: heading_deg,
            wall_contact,
            class,
        }
    }
}

/// One mode's row of the table (the JSON's `closed_loop` and `open_loop`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ForwardSummary {
    /// Runs.
    pub runs: usize,
    /// Correct runs.
    pub correct: usize,
    /// The share of correct runs (percent).
    pub correct_pct: f64,
    /// Its 95 % Wilson interval `[low, high]` (percent).
    pub correct_ci95_pct: [f64; 2],
    /// Runs that ended left of the line (not correct).
    pub left_deviation: usize,
    /// Runs that ended right of the line (not correct).
    pub right_deviation: usize,
    /// Median of |lateral error| (metres).
    pub lateral_error_median_m: Option<f64>,
    /// 95th percentile of |lateral error| (metres).
    pub lateral_error_p95_m: Option<f64>,
    /// Median distance walked along the start pose's line (metres; the extent is 1.5 m).
    pub along_m_median: Option<f64>,
    /// How the actions ended, by outcome (`completed`, `vetoed`, `lost_lock`, `timed_out`).
    pub outcomes: BTreeMap<String, usize>,
}

impl ForwardSummary {
    fn of(runs: &[&ForwardRun]) -> Self {
        let lateral: Vec<f64> = runs.iter().map(|r| r.lateral_m.abs()).collect();
        let along: Vec<f64> = runs.iter().map(|r| r.along_m).collect();
        let count = |c: ForwardClass| runs.iter().filter(|r| r.class == c).count();
        let correct = count(ForwardClass::Correct);
        Self {
            runs: runs.len(),
            correct,
            correct_pct: round_to(100.0 * correct as f64 / runs.len().max(1) as f64, 1),
            correct_ci95_pct: wilson_pct(correct, runs.len()),
            left_deviation: count(ForwardClass::LeftDeviation),
            right_deviation: count(ForwardClass::RightDeviation),
            lateral_error_median_m: quantile(&lateral, 0.5).map(|v| round_to(v, 4)),
            lateral_error_p95_m: quantile(&lateral, 0.95).map(|v| round_to(v, 4)),
            along_m_median: quantile(&along, 0.5).map(|v| round_to(v, 4)),
            outcomes: outcome_counts(runs.iter().map(|r| &r.episode)),
        }
    }
}

/// The thesis's Table 4.3.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ThesisForward {
    /// Experiments.
    pub runs: usize,
    /// Correct (86.0 %).
    pub correct: usize,
    /// Left deviations.
    pub left_deviation: usize,
    /// Right deviations.
    pub right_deviation: usize,
}

/// Table 4.3: 50 experiments, 43 correct, 5 left, 1 right (the thesis's counts; they add up to
/// 49).
pub const THESIS: ThesisForward = ThesisForward {
    runs: 50,
    correct: 43,
    left_deviation: 5,
    right_deviation: 1,
};

/// Wall-clock figures (not results).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ForwardTiming {
    // `total_s`, the whole experiment, is added by `aibo-nav experiment` (as for every
    // experiment's JSON).
    /// Mean wall-clock time of a closed-loop run (seconds; rendering and vision included).
    pub closed_loop_run_mean_s: f64,
    /// Mean wall-clock time of an open-loop run (seconds; physics only).
    pub open_loop_run_mean_s: f64,
}

/// `DIR/forward-control.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ForwardReport {
    /// Closed loop.
    pub closed_loop: ForwardSummary,
    /// Open loop.
    pub open_loop: ForwardSummary,
    /// Table 4.3.
    pub thesis: ThesisForward,
    /// Wall-clock times.
    pub timing: ForwardTiming,
}

/// Everything the experiment produced.
#[derive(Debug, Clone)]
pub struct ForwardResult {
    /// The JSON report.
    pub report: ForwardReport,
    /// Every run, closed and open loop, in run order.
    pub runs: Vec<ForwardRun>,
    /// The ground-truth paths over the zenith view.
    pub image: image::RgbImage,
}

/// Runs the experiment on `gpu`; `progress` is called after each run with (done, total).
pub fn run(
    config: &Config,
    gpu: &Gpu,
    mut progress: impl FnMut(usize, usize),
) -> Result<ForwardResult, ExperimentError> {
    let Prepared {
        world,
        mut renderer,
        params,
    } = prepare(config, gpu)?;
    let mut runs = Vec::with_capacity(2 * config.runs);
    let (mut closed_s, mut open_s) = (0.0, 0.0);
    for i in 0..config.runs {
        let seed = config.seed.wrapping_add(i as u64);
        for mode in [LoopMode::Closed, LoopMode::Open] {
            let spec = EpisodeSpec {
                world: &world,
                seed,
                action: Action::Forward,
                extent: EXTENT_M,
                mode,
                params: &params,
            };
            let (episode, r) = run_episode(&spec, renderer.take())?;
            renderer = r;
            match mode {
                LoopMode::Closed => closed_s += episode.wall_s,
                LoopMode::Open => open_s += episode.wall_s,
            }
            runs.push(ForwardRun::new(i, mode, episode));
        }
        progress(i + 1, config.runs);
    }
    let of = |mode| {
        let selected: Vec<&ForwardRun> = runs.iter().filter(|r| r.mode == mode).collect();
        ForwardSummary::of(&selected)
    };
    let mut renderer = renderer.expect("run_episode hands the renderer back");
    let image = draw_paths_over_zenith(
        &mut renderer,
        &world,
        &runs
            .iter()
            .map(|r| (r.mode, r.episode.path.as_slice()))
            .collect::<Vec<_>>(),
    )?;
    let n = config.runs.max(1) as f64;
    let report = ForwardReport {
        closed_loop: of(LoopMode::Closed),
        open_loop: of(LoopMode::Open),
        thesis: THESIS,
        timing: ForwardTiming {
            closed_loop_run_mean_s: round_to(closed_s / n, 4),
            open_loop_run_mean_s: round_to(open_s / n, 4),
        },
    };
    Ok(ForwardResult {
        report,
        runs,
        image,
    })
}

impl ForwardResult {
    /// The markdown table, the thesis's figures beside ours.
    pub fn markdown(&self) -> String {
        let r = &self.report;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "Forward control (thesis Table 4.3): FORWARD {EXTENT_M} m down the stem; correct = \
             the action completed, walked {EXTENT_M} m ± {:.0} % along the start pose's line, \
             final |lateral| < {:.0} cm and |heading| < {HEADING_LIMIT_DEG:.0}° against that \
             line, no wall contact. Correct: count (share, 95 % Wilson interval).\n",
            EXTENT_TOLERANCE * 100.0,
            LATERAL_LIMIT_M * 100.0
        );
        let _ = writeln!(
            s,
            "| | runs | correct | left deviation | right deviation | median \\|lateral\\| | p95 \\|lateral\\| | median distance | outcomes |"
        );
        let _ = writeln!(s, "| --- | --- | --- | --- | --- | --- | --- | --- | --- |");
        let t = &r.thesis;
        let _ = writeln!(
            s,
            "| thesis (real Aibo) | {} | {} | {} | {} | – | – | – | – |",
            t.runs,
            count_with_interval(t.correct, t.runs),
            t.left_deviation,
            t.right_deviation
        );
        for (name, m) in [
            ("closed loop (vanishing point)", &r.closed_loop),
            ("open loop", &r.open_loop),
        ] {
            let cm =
                |v: Option<f64>| v.map_or("–".to_string(), |v| format!("{:.1} cm", v * 100.0));
            let _ = writeln!(
                s,
                "| {name} | {} | {} | {} | {} | {} | {} | {} | {} |",
                m.runs,
                count_with_interval(m.correct, m.runs),
                m.left_deviation,
                m.right_deviation,
                cm(m.lateral_error_median_m),
                cm(m.lateral_error_p95_m),
                m.along_m_median
                    .map_or("–".to_string(), |v| format!("{v:.2} m")),
                outcomes_text(&m.outcomes)
            );
        }
        s
    }

    /// The per-run CSV.
    pub fn csv(&self) -> String {
        let mut s = String::from(
            "run,seed,mode,outcome,start_x_m,start_y_m,start_yaw_deg,final_x_m,final_y_m,\
             final_yaw_deg,along_m,lateral_m,heading_error_deg,wall_contact,class,frames,\
             odometry_m\n",
        );
        for r in &self.runs {
            let e = &r.episode;
            let t = e.final_truth();
            let _ = writeln!(
                s,
                "{},{},{},{},{:.5},{:.5},{:.3},{:.5},{:.5},{:.3},{:.5},{:.5},{:.3},{},{},{},{:.5}",
                r.run,
                e.seed,
                mode_name(r.mode),
                e.report.outcome.map_or("none", |o| o.as_str()),
                e.start.0,
                e.start.1,
                e.start.2.to_degrees(),
                t.x_m,
                t.y_m,
                t.yaw_rad.to_degrees(),
                r.along_m,
                r.lateral_m,
                r.heading_error_deg,
                r.wall_contact as u8,
                class_name(r.class),
                e.path.len(),
                e.report.odometry_m,
            );
        }
        s
    }

    /// The report of the experiment registry: the JSON layout of the issue, the CSV and the
    /// PNG.
    pub fn into_report(self) -> Result<ExperimentReport, ExperimentError> {
        let mut png = Vec::new();
        self.image
            .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)?;
        Ok(ExperimentReport {
            markdown: self.markdown(),
            json: serde_json::to_value(&self.report)?,
            files: vec![
                (format!("{NAME}.csv"), self.csv().into_bytes()),
                (format!("{NAME}.png"), png),
            ],
        })
    }
}

/// How many of `episodes` ended with each outcome (`none`: still running at the drive's limit).
pub fn outcome_counts<'a>(episodes: impl Iterator<Item = &'a Episode>) -> BTreeMap<String, usize> {
    let mut counts = BTreeMap::new();
    for e in episodes {
        let name = e.report.outcome.map_or("none", |o| o.as_str());
        *counts.entry(name.to_string()).or_insert(0) += 1;
    }
    counts
}

/// The outcome counts as "completed 49, vetoed 1".
pub fn outcomes_text(outcomes: &BTreeMap<String, usize>) -> String {
    if outcomes.is_empty() {
        return "–".to_string();
    }
    outcomes
        .iter()
        .map(|(k, v)| format!("{k} {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The registry's entry: runs per `--runs` (default 50, `--quick` 10) on a device of its own.
pub fn run_experiment(options: &ExperimentOptions) -> Result<ExperimentReport, ExperimentError> {
    let gpu = request_device()?;
    let config = Config {
        world_file: options.world.clone(),
        runs: options.runs.unwrap_or(if options.smoke {
            1
        } else if options.quick {
            10
        } else {
            50
        }),
        seed: options.seed,
        params: None,
    };
    run(&config, &gpu, progress_bar(NAME))?.into_report()
}

/// `closed_loop` or `open_loop`.
pub fn mode_name(mode: LoopMode) -> &'static str {
    match mode {
        LoopMode::Closed => "closed_loop",
        LoopMode::Open => "open_loop",
    }
}

fn class_name(class: ForwardClass) -> &'static str {
    match class {
        ForwardClass::Correct => "correct",
        ForwardClass::LeftDeviation => "left_deviation",
        ForwardClass::RightDeviation => "right_deviation",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::ActionReport;
    use crate::robot::GroundTruth;

    /// An episode from (0, 0, 0) that ends at (x, y, yaw) with `outcome`.
    fn episode(x: f64, y: f64, yaw_rad: f64, outcome: Option<Outcome>) -> Episode {
        let at = |x_m, y_m, yaw_rad| GroundTruth {
            x_m,
            y_m,
            yaw_rad,
            in_contact: false,
            contact_onsets: 0,
        };
        Episode {
            seed: 0,
            start: (0.0, 0.0, 0.0),
            path: vec![at(0.0, 0.0, 0.0), at(x, y, yaw_rad)],
            report: ActionReport {
                outcome,
                decisions: 0,
                odometry_m: x,
                estimated_rotation_rad: 0.0,
                estimates: 0,
                refusals: 0,
            },
            contact_frames: 0,
            wall_s: 0.0,
        }
    }

    #[test]
    fn a_forward_run_is_correct_only_when_completed_over_its_extent() {
        let done = Some(Outcome::Completed);
        let class = |e| ForwardRun::new(0, LoopMode::Closed, e).class;
        assert_eq!(class(episode(1.5, 0.02, 0.01, done)), ForwardClass::Correct);
        // ±10 % of 1.5 m: 1.36 m is within, 1.30 m and 1.70 m are not.
        assert_eq!(class(episode(1.36, 0.0, 0.0, done)), ForwardClass::Correct);
        assert_eq!(
            class(episode(1.30, 0.01, 0.0, done)),
            ForwardClass::LeftDeviation
        );
        assert_eq!(
            class(episode(1.70, -0.01, 0.0, done)),
            ForwardClass::RightDeviation
        );
        // On the line and the extent, but vetoed, lost or timed out: not correct.
        for o in [Outcome::Vetoed, Outcome::LostLock, Outcome::TimedOut] {
            assert_ne!(
                class(episode(1.5, 0.0, 0.0, Some(o))),
                ForwardClass::Correct
            );
        }
        assert_ne!(class(episode(1.5, 0.0, 0.0, None)), ForwardClass::Correct);
        // The lateral and heading bounds still hold.
        assert_eq!(
            class(episode(1.5, 0.11, 0.0, done)),
            ForwardClass::LeftDeviation
        );
        assert_ne!(class(episode(1.5, 0.0, 0.1, done)), ForwardClass::Correct);
    }

    #[test]
    fn the_summary_counts_outcomes_distance_and_the_interval() {
        let runs: Vec<ForwardRun> = [
            episode(1.5, 0.0, 0.0, Some(Outcome::Completed)),
            episode(1.4, 0.0, 0.0, Some(Outcome::Completed)),
            episode(0.6, 0.0, 0.0, Some(Outcome::Vetoed)),
        ]
        .into_iter()
        .map(|e| ForwardRun::new(0, LoopMode::Closed, e))
        .collect();
        let s = ForwardSummary::of(&runs.iter().collect::<Vec<_>>());
        assert_eq!(s.correct, 2);
        assert_eq!(s.along_m_median, Some(1.4));
        assert_eq!(s.outcomes.get("completed"), Some(&2));
        assert_eq!(s.outcomes.get("vetoed"), Some(&1));
        assert_eq!(
            s.correct_ci95_pct,
            crate::experiments::stats::wilson_pct(2, 3)
        );
        let json = serde_json::to_value(&s).unwrap();
        for key in [
            "outcomes",
            "along_m_median",
            "correct_ci95_pct",
            "correct_pct",
        ] {
            assert!(json.get(key).is_some(), "{key}");
        }
    }
}
