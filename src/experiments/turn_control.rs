//! `turn-control`: the thesis's Table 4.5, in simulation, with ground truth.
//!
//! For each angle of −90, −45, −20, 20, 45, 90° (positive: LEFT, counter-clockwise), each run
//! turns in place at the T-maze's start pose, perturbed by the run's seed, once closed loop (the
//! head leads, the body follows, Table 3.4) and once open loop (the nominal turn command for
//! the nominal time), with the same seed. Fixed criteria:
//!
//! ```text
//!   error       final heading change − target (degrees; ground truth)
//!   correct     the action completed (not lost_lock, timed_out) and |error| ≤ 5°
//!   understeer  otherwise, turned less than the target
//!   oversteer   otherwise, turned more
//! ```
//!
//! Every rate comes with its 95 % Wilson interval, and the JSON counts the actions' outcomes
//! (`outcomes`). The default `--seed` is [`super::EVALUATION_SEED`], disjoint from the
//! [`super::TUNING_SEEDS`] the turn was tuned on.
//!
//! `error_median_deg` is the median of |error|. Outputs: `DIR/turn-control.json` (`rows`,
//! `thesis`, `timing`), `DIR/turn-control.csv` (one row per run and mode), and a markdown table.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::Serialize;

use super::episode::{ControlConfig, Episode, EpisodeSpec, Prepared, prepare, run_episode};
use super::forward_control::{mode_name, outcome_counts, outcomes_text};
use super::stats::{count_with_interval, median, round_to, wilson_pct};
use super::{ExperimentError, ExperimentOptions, ExperimentReport, progress_bar, table};
use crate::control::{Action, LoopMode, Outcome};
use crate::render::{Gpu, request_device};

/// The experiment's name (file stem of its outputs).
pub const NAME: &str = "turn-control";

/// The angles of Table 4.5 (degrees, positive counter-clockwise).
pub const ANGLES_DEG: [f64; 6] = [-90.0, -45.0, -20.0, 20.0, 45.0, 90.0];
/// Correct: final |error| at most this (degrees).
pub const ERROR_LIMIT_DEG: f64 = 5.0;

/// What to run (see [`ControlConfig`]).
pub type Config = ControlConfig;

/// How a turn ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TurnClass {
    /// Within ±5° of the target.
    Correct,
    /// Turned less.
    Understeer,
    /// Turned more.
    Oversteer,
}

/// One run in one mode.
#[derive(Debug, Clone)]
pub struct TurnRun {
    /// The target (degrees).
    pub angle_deg: f64,
    /// Run index within the angle.
    pub run: usize,
    /// Closed or open loop.
    pub mode: LoopMode,
    /// The episode.
    pub episode: Episode,
    /// The heading change (degrees).
    pub turned_deg: f64,
    /// turned − target (degrees).
    pub error_deg: f64,
    /// The class.
    pub class: TurnClass,
}

impl TurnRun {
    fn new(angle_deg: f64, run: usize, mode: LoopMode, episode: Episode) -> Self {
        let (_, _, heading) = episode.final_in_start_frame();
        let turned = heading.to_degrees();
        let error = turned - angle_deg;
        let completed = episode.report.outcome == Some(Outcome::Completed);
        let class = if completed && error.abs() <= ERROR_LIMIT_DEG {
            TurnClass::Correct
        } else if error * angle_deg.signum() < 0.0 {
            TurnClass::Understeer
        } else {
            TurnClass::Oversteer
        };
        Self {
            angle_deg,
            run,
            mode,
            episode,
            turned_deg: turned,
            error_deg: error,
            class,
        }
    }
}

/// One mode's cell of a row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TurnSummary {
    /// Runs.
    pub runs: usize,
    /// Completed within ±5°.
    pub correct: usize,
    /// The share of correct runs (percent).
    pub correct_pct: f64,
    /// Its 95 % Wilson interval `[low, high]` (percent).
    pub correct_ci95_pct: [f64; 2],
    /// Turned less (not correct).
    pub understeer: usize,
    /// Turned more (not correct).
    pub oversteer: usize,
    /// Median |error| (degrees).
    pub error_median_deg: Option<f64>,
    /// How the actions ended, by outcome (`completed`, `lost_lock`, `timed_out`).
    pub outcomes: BTreeMap<String, usize>,
}

impl TurnSummary {
    fn of(runs: &[&TurnRun]) -> Self {
        let errors: Vec<f64> = runs.iter().map(|r| r.error_deg.abs()).collect();
        let count = |c: TurnClass| runs.iter().filter(|r| r.class == c).count();
        let correct = count(TurnClass::Correct);
        Self {
            runs: runs.len(),
            correct,
            correct_pct: round_to(100.0 * correct as f64 / runs.len().max(1) as f64, 1),
            correct_ci95_pct: wilson_pct(correct, runs.len()),
            understeer: count(TurnClass::Understeer),
            oversteer: count(TurnClass::Oversteer),
            error_median_deg: median(&errors).map(|v| round_to(v, 3)),
            outcomes: outcome_counts(runs.iter().map(|r| &r.episode)),
        }
    }
}

/// One angle's row of the JSON.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TurnRow {
    /// The target (degrees).
    pub angle_deg: f64,
    /// Closed loop.
    pub closed_loop: TurnSummary,
    /// Open loop.
    pub open_loop: TurnSummary,
}

/// One row of the thesis's Table 4.5.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ThesisTurnRow {
    /// The target (degrees).
    pub angle_deg: f64,
    /// Experiments.
    pub runs: usize,
    /// Correct.
    pub correct: usize,
    /// Understeer.
    pub understeer: usize,
    /// Oversteer.
    pub oversteer: usize,
}

/// The thesis's Table 4.5.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ThesisTurn {
    /// Its rows, −90° to 90°.
    pub rows: Vec<ThesisTurnRow>,
}

/// Table 4.5: (angle, correct, understeer, oversteer) of 20 experiments each.
const THESIS_ROWS: [(f64, usize, usize, usize); 6] = [
    (-90.0, 14, 1, 5),
    (-45.0, 19, 0, 1),
    (-20.0, 18, 0, 2),
    (20.0, 19, 0, 1),
    (45.0, 17, 1, 2),
    (90.0, 16, 0, 4),
];

/// The thesis's table.
pub fn thesis() -> ThesisTurn {
    ThesisTurn {
        rows: THESIS_ROWS
            .iter()
            .map(
                |&(angle_deg, correct, understeer, oversteer)| ThesisTurnRow {
                    angle_deg,
                    runs: 20,
                    correct,
                    understeer,
                    oversteer,
                },
            )
            .collect(),
    }
}

/// Wall-clock figures (not results).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TurnTiming {
    // `total_s`, the whole experiment, is added by `aibo-nav experiment` (as for every
    // experiment's JSON).
    /// Mean wall-clock time of a closed-loop turn (seconds).
    pub closed_loop_run_mean_s: f64,
    /// Mean wall-clock time of an open-loop turn (seconds).
    pub open_loop_run_mean_s: f64,
}

/// `DIR/turn-control.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TurnReport {
    /// One row per angle.
    pub rows: Vec<TurnRow>,
    /// Table 4.5.
    pub thesis: ThesisTurn,
    /// Wall-clock times.
    pub timing: TurnTiming,
}

/// Everything the experiment produced.
#[derive(Debug, Clone)]
pub struct TurnResult {
    /// The JSON report.
    pub report: TurnReport,
    /// Every run.
    pub runs: Vec<TurnRun>,
}

/// Runs the experiment on `gpu`; `progress` is called after each run with (done, total).
pub fn run(
    config: &Config,
    gpu: &Gpu,
    mut progress: impl FnMut(usize, usize),
) -> Result<TurnResult, ExperimentError> {
    let Prepared {
        world,
        mut renderer,
        params,
    } = prepare(config, gpu)?;
    let mut runs = Vec::new();
    let (mut closed_s, mut open_s) = (0.0, 0.0);
    let total = ANGLES_DEG.len() * config.runs;
    for (i, &angle) in ANGLES_DEG.iter().enumerate() {
        let action = if angle > 0.0 {
            Action::Left
        } else {
            Action::Right
        };
        for j in 0..config.runs {
            let seed = config.seed.wrapping_add((i * config.runs + j) as u64);
            for mode in [LoopMode::Closed, LoopMode::Open] {
                let spec = EpisodeSpec {
                    world: &world,
                    seed,
                    action,
                    extent: angle.abs().to_radians(),
                    mode,
                    params: &params,
                };
                let (episode, r) = run_episode(&spec, renderer.take())?;
                renderer = r;
                match mode {
                    LoopMode::Closed => closed_s += episode.wall_s,
                    LoopMode::Open => open_s += episode.wall_s,
                }
                runs.push(TurnRun::new(angle, j, mode, episode));
            }
            progress(i * config.runs + j + 1, total);
        }
    }
    let rows = ANGLES_DEG
        .iter()
        .map(|&angle| {
            let of = |mode| {
                let selected: Vec<&TurnRun> = runs
                    .iter()
                    .filter(|r| r.angle_deg == angle && r.mode == mode)
                    .collect();
                TurnSummary::of(&selected)
            };
            TurnRow {
                angle_deg: angle,
                closed_loop: of(LoopMode::Closed),
                open_loop: of(LoopMode::Open),
            }
        })
        .collect();
    let n = total.max(1) as f64;
    Ok(TurnResult {
        report: TurnReport {
            rows,
            thesis: thesis(),
            timing: TurnTiming {
                closed_loop_run_mean_s: round_to(closed_s / n, 4),
                open_loop_run_mean_s: round_to(open_s / n, 4),
            },
        },
        runs,
    })
}

impl TurnResult {
    /// The markdown table, the thesis's figures beside ours.
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "Turn control (thesis Table 4.5): turns in place at the start pose; correct = the \
             action completed and the final heading is within ±{ERROR_LIMIT_DEG:.0}° of the \
             target (ground truth); counts are correct (share, 95 % Wilson interval) / \
             understeer / oversteer, error = median |final − target|.\n"
        );
        let thesis = thesis();
        let cell = |m: &TurnSummary| {
            format!(
                "{} / {} / {}",
                count_with_interval(m.correct, m.runs),
                m.understeer,
                m.oversteer
            )
        };
        let err = |m: &TurnSummary| {
            m.error_median_deg
                .map_or("–".to_string(), |e| format!("{e:.2}°"))
        };
        let rows: Vec<Vec<String>> = self
            .report
            .rows
            .iter()
            .map(|row| {
                let t = thesis.rows.iter().find(|t| t.angle_deg == row.angle_deg);
                vec![
                    format!("{:+.0}°", row.angle_deg),
                    t.map_or("–".to_string(), |t| {
                        format!(
                            "{} / {} / {}",
                            count_with_interval(t.correct, t.runs),
                            t.understeer,
                            t.oversteer
                        )
                    }),
                    cell(&row.closed_loop),
                    err(&row.closed_loop),
                    cell(&row.open_loop),
                    err(&row.open_loop),
                    format!(
                        "{}; {}",
                        outcomes_text(&row.closed_loop.outcomes),
                        outcomes_text(&row.open_loop.outcomes)
                    ),
                ]
            })
            .collect();
        s += &table(
            &[
                "angle",
                "thesis (real Aibo)",
                "closed loop",
                "closed-loop error",
                "open loop",
                "open-loop error",
                "outcomes (closed; open)",
            ],
            &rows,
        );
        s
    }

    /// The per-run CSV.
    pub fn csv(&self) -> String {
        let mut s = String::from(
            "angle_deg,run,seed,mode,outcome,start_yaw_deg,turned_deg,error_deg,class,frames,\
             estimated_deg\n",
        );
        for r in &self.runs {
            let e = &r.episode;
            let class = match r.class {
                TurnClass::Correct => "correct",
                TurnClass::Understeer => "understeer",
                TurnClass::Oversteer => "oversteer",
            };
            let _ = writeln!(
                s,
                "{:.0},{},{},{},{},{:.3},{:.3},{:.3},{},{},{:.3}",
                r.angle_deg,
                r.run,
                e.seed,
                mode_name(r.mode),
                e.report.outcome.map_or("none", |o| o.as_str()),
                e.start.2.to_degrees(),
                r.turned_deg,
                r.error_deg,
                class,
                e.path.len(),
                e.report.estimated_rotation_rad.to_degrees(),
            );
        }
        s
    }

    /// The report of the experiment registry: the JSON layout of the issue and the CSV.
    pub fn into_report(self) -> Result<ExperimentReport, ExperimentError> {
        Ok(ExperimentReport {
            markdown: self.markdown(),
            json: serde_json::to_value(&self.report)?,
            files: vec![(format!("{NAME}.csv"), self.csv().into_bytes())],
        })
    }
}

/// The registry's entry: runs per angle per `--runs` (default 20, `--quick` 5) on a device of
/// its own.
pub fn run_experiment(options: &ExperimentOptions) -> Result<ExperimentReport, ExperimentError> {
    let gpu = request_device()?;
    let config = Config {
        world_file: options.world.clone(),
        runs: options.runs.unwrap_or(if options.smoke {
            1
        } else if options.quick {
            5
        } else {
            20
        }),
        seed: options.seed,
        params: None,
    };
    run(&config, &gpu, progress_bar(NAME))?.into_report()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::ActionReport;
    use crate::robot::GroundTruth;

    fn turned(deg: f64, outcome: Option<Outcome>) -> Episode {
        let at = |yaw_rad| GroundTruth {
            x_m: 0.0,
            y_m: 0.0,
            yaw_rad,
            in_contact: false,
            contact_onsets: 0,
        };
        Episode {
            seed: 0,
            start: (0.0, 0.0, 0.0),
            path: vec![at(0.0), at(deg.to_radians())],
            report: ActionReport {
                outcome,
                decisions: 0,
                odometry_m: 0.0,
                estimated_rotation_rad: deg.to_radians(),
                estimates: 0,
                refusals: 0,
            },
            contact_frames: 0,
            wall_s: 0.0,
        }
    }

    #[test]
    fn a_turn_is_correct_only_when_completed_within_five_degrees() {
        let class = |deg, o| TurnRun::new(90.0, 0, LoopMode::Closed, turned(deg, o)).class;
        let done = Some(Outcome::Completed);
        assert_eq!(class(86.0, done), TurnClass::Correct);
        assert_eq!(class(84.0, done), TurnClass::Understeer);
        assert_eq!(class(96.0, done), TurnClass::Oversteer);
        assert_eq!(class(88.0, Some(Outcome::LostLock)), TurnClass::Understeer);
        assert_ne!(class(90.5, Some(Outcome::TimedOut)), TurnClass::Correct);
        let runs = [
            TurnRun::new(90.0, 0, LoopMode::Closed, turned(89.0, done)),
            TurnRun::new(
                90.0,
                1,
                LoopMode::Closed,
                turned(60.0, Some(Outcome::TimedOut)),
            ),
        ];
        let s = TurnSummary::of(&runs.iter().collect::<Vec<_>>());
        assert_eq!((s.correct, s.understeer), (1, 1));
        assert_eq!(s.outcomes.get("timed_out"), Some(&1));
        assert_eq!(
            s.correct_ci95_pct,
            crate::experiments::stats::wilson_pct(1, 2)
        );
    }
}
