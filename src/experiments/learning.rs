//! Training runs' outputs and the learning experiment (thesis §4.8, Table 4.10), in simulation.
//!
//! ```text
//!   run_training(dir)     rl::train on a SimBackend env ─▶ log.csv, checkpoint.json (rl)
//!                         then summary.json, policy.ron, learning_curve.png, learned.gif (here)
//!   experiment learning   (config × world × run) training runs in parallel (rayon), each
//!                         resumable in DIR/learning-runs/…; fresh greedy episodes on evaluation
//!                         seeds scored by GROUND TRUTH ─▶ learning.json, learning.png
//! ```
//!
//! Seeds. The experiment's runs use seeds from `--seed` (default [`LEARNING_SEED`] = 10 000)
//! upwards; the presets were tuned on [`TUNING_SEEDS`] only, which no default evaluation uses.
//! Fresh episodes of a run of seed s are experiments 0.. of the run seed
//! [`EVALUATION_SEED_OFFSET`] + s, whose episode seeds no training run draws.

use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::learning_env::{DEFAULT_GAMMA, sim_env};
use super::{ExperimentError, ExperimentOptions, ExperimentReport};
use crate::bovw::Dictionary;
use crate::control::{Action, LoopMode};
use crate::plot::{Chart, PALETTE, Series};
use crate::render::Gpu;
use crate::rl::{
    Env, EnvBackend, EnvTiming, Learner, RunIdentity, RunOutcome, RunReport, Step, TrainError,
    TrainOptions, evaluate_episode, mode_name, preset, train,
};
use crate::robot::GroundTruth;
use crate::world::{ResolvedWorld, World};

/// The experiment's default first run seed.
pub const LEARNING_SEED: u64 = 10_000;
/// The run seeds the `robust` preset and the baselines' parameters were tuned on (never an
/// evaluation's): 900–903 from the start, 904–911 added on 2026-12-17 for the open-loop sweep of
/// the kernels (README, "The learning").
pub const TUNING_SEEDS: [u64; 12] = [900, 901, 902, 903, 904, 905, 906, 907, 908, 909, 910, 911];
/// Fresh episodes of run seed s use run seed `EVALUATION_SEED_OFFSET + s`.
pub const EVALUATION_SEED_OFFSET: u64 = 1_000_000;
/// The greedy episode after `train` (learned.gif) is this experiment index of the run's seed.
pub const GREEDY_EPISODE: u32 = 1_000;

/// The thesis's verdict on Table 4.10 (it prints no figures).
pub const THESIS_VERDICT: &str = "results obtained from Reinforcement Learning experiment are not enough to consider solved Goal 6: To achieve Aibo find the exit of a T-maze in the real world. But it seems that results are sensible to parameters modification and its behavior changes along the experiment.";

/// The policy file (`policy.ron`): the learner, whole, with what it was trained on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PolicyFile {
    /// `aibo-nav-policy`.
    pub format: String,
    /// 1.
    pub version: u32,
    /// The run's identity.
    pub identity: RunIdentity,
    /// The state's length (dictionary words + 3).
    pub state_len: usize,
    /// The learner.
    pub learner: Learner,
}

impl PolicyFile {
    /// Reads a policy file, naming it in any error.
    pub fn load(path: &Path) -> Result<PolicyFile, ExperimentError> {
        let text = fs::read_to_string(path)
            .map_err(|e| ExperimentError::Learning(format!("{}: {e}", path.display())))?;
        let file: PolicyFile = ron::from_str(&text).map_err(|e| {
            ExperimentError::Learning(format!("{}: not a policy file: {e}", path.display()))
        })?;
        if file.format != "aibo-nav-policy" || file.version != 1 {
            return Err(ExperimentError::Learning(format!(
                "{}: not a version 1 aibo-nav policy (format {:?}, version {})",
                path.display(),
                file.format,
                file.version
            )));
        }
        Ok(file)
    }
}

/// The γ a learner's reward is shaped with: its preset's, or [`DEFAULT_GAMMA`].
pub fn gamma_of(config: &str) -> f64 {
    preset(config).map_or(DEFAULT_GAMMA, |c| c.nac.gamma)
}

/// What `train` needs besides the env.
#[derive(Debug, Clone)]
pub struct TrainingJob {
    /// The run.
    pub identity: RunIdentity,
    /// `--resume`.
    pub resume: bool,
    /// Where the dictionary came from (for summary.json).
    pub dictionary_path: PathBuf,
    /// The world's name / file (for summary.json).
    pub world_json: Value,
    /// Write learned.gif (one greedy episode after training).
    pub greedy_gif: bool,
    /// The time limit of an experiment (the thesis's maxIterations, [`crate::rl::MAX_ITERATIONS`];
    /// less only in tests, `train --max-iterations`).
    pub max_iterations: u32,
}

/// Trains the job's run in `dir` on `env`, then writes summary.json, policy.ron and
/// learning_curve.png (and learned.gif). Returns the run's report and summary.
pub fn run_training<B: EnvBackend>(
    env: &mut Env<B>,
    world: &World,
    dir: &Path,
    job: &TrainingJob,
    progress: &mut dyn FnMut(crate::rl::Progress),
) -> Result<(RunReport, Value), ExperimentError> {
    let options = TrainOptions {
        identity: job.identity.clone(),
        resume: job.resume,
        max_iterations: job.max_iterations,
    };
    let report = train(env, dir, &options, progress).map_err(train_error)?;
    let summary_path = dir.join("summary.json");
    if !report.trained && summary_path.exists() {
        let text = fs::read_to_string(&summary_path)
            .map_err(|e| ExperimentError::Learning(format!("{}: {e}", summary_path.display())))?;
        let summary = serde_json::from_str(&text)?;
        return Ok((report, summary));
    }
    let state = &report.state;
    let policy = PolicyFile {
        format: "aibo-nav-policy".into(),
        version: 1,
        identity: state.identity.clone(),
        state_len: env.state_len(),
        learner: state.learner.clone(),
    };
    let ron_text = ron::ser::to_string_pretty(&policy, ron::ser::PrettyConfig::default())
        .map_err(|e| ExperimentError::Learning(format!("serialising the policy: {e}")))?;
    write_atomic(&dir.join("policy.ron"), ron_text.as_bytes())?;
    write_atomic(&dir.join("learning_curve.png"), &learning_curve_png(state)?)?;
    let greedy = if job.greedy_gif {
        let (goal, actions, gif) = greedy_gif(
            env,
            world,
            &state.learner,
            state.identity.seed,
            job.max_iterations,
        )?;
        write_atomic(&dir.join("learned.gif"), &gif)?;
        json!({"goal_reached": goal, "actions": actions, "file": "learned.gif",
               "seed": state.identity.seed, "experiment": GREEDY_EPISODE})
    } else {
        Value::Null
    };
    let t = report.env_timing;
    let actions_this_call = state.total_actions.max(1) as f64;
    let summary = json!({
        "outcome": state.outcome.map(RunOutcome::as_str),
        "experiments": state.results.len(),
        "goal_reached": state.results.iter().map(|r| r.goal_reached).collect::<Vec<_>>(),
        "left_workspace": state.results.iter().map(|r| r.left_workspace).collect::<Vec<_>>(),
        "returns": state.results.iter().map(|r| crate::experiments::round_to(r.return_value, 6)).collect::<Vec<_>>(),
        "experiment_actions": state.results.iter().map(|r| r.actions).collect::<Vec<_>>(),
        "actions": state.total_actions,
        "seed": state.identity.seed,
        "config": state.identity.config,
        "world": job.world_json,
        "backend": env.backend_describe(),
        "action_mode": state.identity.actions,
        "action_mode_note": if state.identity.actions == "open" { "open loop: for tests and smoke runs only, not the learning" } else { "closed loop by vision" },
        "max_experiments": state.identity.max_experiments,
        "max_iterations": job.max_iterations,
        "nac_updates": state.learner.updates(),
        "dictionary": job.dictionary_path.display().to_string(),
        "greedy_episode": greedy,
        "timing": {
            "wall_s": report.wall_s,
            "actions_s": t.actions_s,
            "state_s": t.state_s,
            "tracking_s": t.tracking_s,
            "reset_s": t.reset_s,
            "learning_s": report.learning_s,
            "physics_s": t.physics_s,
            "render_s": t.render_s,
            "vision_s": t.vision_s,
            "state_encoding_s": t.encoding_s,
            "tracker_s": t.tracker_s,
            "shares": timing_shares(&t, report.learning_s, report.wall_s),
            "mean_wall_s_per_action": report.wall_s / actions_this_call,
            "note": "this invocation only (a resumed run counts its own part); wall clock, not a result",
        },
    });
    write_atomic(
        &summary_path,
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    Ok((report, summary))
}

/// The shares of a run's wall time by component (fractions that add up to 1): `render`
/// (robot camera and zenith frames), `vision` (the actions' vision step and the state's SURF
/// and histogram), `physics`, `tracking` (the tracker on rendered frames), `learning` (the
/// learner's choices and updates) and `other` (control, checkpoints, logs, pictures). All zero
/// for a run that did nothing in this invocation.
pub fn timing_shares(t: &EnvTiming, learning_s: f64, wall_s: f64) -> Value {
    if wall_s <= 0.0 {
        return json!({"render": 0.0, "vision": 0.0, "physics": 0.0, "tracking": 0.0,
                      "learning": 0.0, "other": 0.0});
    }
    let parts = [
        t.render_s,
        t.vision_s + t.encoding_s,
        t.physics_s,
        t.tracker_s,
        learning_s,
    ];
    let share = |x: f64| crate::experiments::round_to(x / wall_s, 4);
    let other = (wall_s - parts.iter().sum::<f64>()).max(0.0);
    json!({
        "render": share(parts[0]),
        "vision": share(parts[1]),
        "physics": share(parts[2]),
        "tracking": share(parts[3]),
        "learning": share(parts[4]),
        "other": share(other),
    })
}

fn train_error(e: TrainError) -> ExperimentError {
    ExperimentError::Learning(e.to_string())
}

/// Writes a file through a temporary file and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ExperimentError> {
    let tmp = path.with_extension("tmp");
    let fail = |e: std::io::Error| ExperimentError::Learning(format!("{}: {e}", path.display()));
    fs::write(&tmp, bytes).map_err(fail)?;
    fs::rename(&tmp, path).map_err(fail)
}

/// Return and actions per experiment of one run.
pub fn learning_curve_png(state: &crate::rl::RunState) -> Result<Vec<u8>, ExperimentError> {
    let pts = |f: &dyn Fn(&crate::rl::ExperimentResult) -> f64| -> Vec<(f64, f64)> {
        state
            .results
            .iter()
            .enumerate()
            .map(|(i, r)| ((i + 1) as f64, f(r)))
            .collect()
    };
    let title = format!(
        "{} · seed {} · {}",
        state.identity.config, state.identity.seed, state.identity.world
    );
    let charts = [
        Chart {
            title: format!("return per experiment ({title})"),
            x_label: "experiment".into(),
            y_label: "return".into(),
            series: vec![Series {
                name: "return".into(),
                points: pts(&|r| r.return_value),
                band: vec![],
                colour: PALETTE[0],
            }],
        },
        Chart {
            title: "actions per experiment (goal: green)".into(),
            x_label: "experiment".into(),
            y_label: "actions".into(),
            series: vec![
                Series {
                    name: "actions".into(),
                    points: pts(&|r| f64::from(r.actions)),
                    band: vec![],
                    colour: PALETTE[1],
                },
                Series {
                    name: "goal reached".into(),
                    points: state
                        .results
                        .iter()
                        .enumerate()
                        .filter(|(_, r)| r.goal_reached)
                        .map(|(i, r)| ((i + 1) as f64, f64::from(r.actions)))
                        .collect(),
                    band: vec![],
                    colour: PALETTE[2],
                },
            ],
        },
    ];
    crate::plot::png(&charts, 560, 380).map_err(|e| ExperimentError::Learning(e.to_string()))
}

/// One greedy episode of `learner` as an animated GIF of the zenith view (half size, the true
/// path in yellow, as `drive --frames`): (goal reached, actions, GIF bytes).
pub fn greedy_gif<B: EnvBackend>(
    env: &mut Env<B>,
    world: &World,
    learner: &Learner,
    seed: u64,
    max_iterations: u32,
) -> Result<(bool, usize, Vec<u8>), ExperimentError> {
    let mut frames: Vec<image::RgbImage> = Vec::new();
    let mut path: Vec<(f64, f64)> = Vec::new();
    let zc = world.zenith_camera.clone();
    let project = |g: &GroundTruth| {
        let (u, v) = zc.project(g.x_m, g.y_m, 0.0);
        (u / 2.0, v / 2.0)
    };
    let (steps, goal, _) = {
        let mut on_step = |s: &Step, _a: Action| {
            path.extend(s.info.path.iter().map(project));
            frames.extend(s.info.zenith.clone());
        };
        evaluate_episode(
            env,
            learner,
            seed,
            GREEDY_EPISODE,
            max_iterations,
            false,
            &mut on_step,
        )
        .map_err(train_error)?
    };
    let goal_truth = scored_goal(world, steps.last().and_then(|s| s.info.ground_truth));
    if frames.is_empty() {
        frames.extend(env.last_zenith().cloned());
    }
    let bytes = episode_gif(&frames, &path, "learned.gif")?;
    Ok((goal || goal_truth, steps.len(), bytes))
}

/// An animated GIF of zenith frames (one per action), each at half size with the true path so
/// far (`path_half_px`, in half-size pixels) drawn in yellow, as `drive --frames` draws it.
pub fn episode_gif(
    frames: &[image::RgbImage],
    path_half_px: &[(f64, f64)],
    name: &str,
) -> Result<Vec<u8>, ExperimentError> {
    let fail = |e: &dyn std::fmt::Display| ExperimentError::Learning(format!("{name}: {e}"));
    let mut bytes = Vec::new();
    {
        let (w, h) = frames.first().map_or((240, 180), |f| {
            ((f.width() / 2) as u16, (f.height() / 2) as u16)
        });
        let mut encoder = gif::Encoder::new(&mut bytes, w, h, &[]).map_err(|e| fail(&e))?;
        let _ = encoder.set_repeat(gif::Repeat::Infinite);
        let n = frames.len();
        for (k, f) in frames.iter().enumerate() {
            let mut small = image::imageops::resize(
                f,
                u32::from(w),
                u32::from(h),
                image::imageops::FilterType::Triangle,
            );
            let upto = ((k + 1) * path_half_px.len())
                .div_ceil(n.max(1))
                .min(path_half_px.len());
            crate::sim_robot::draw_path(&mut small, &path_half_px[..upto], [255, 230, 0]);
            let mut frame = gif::Frame::from_rgb_speed(w, h, small.as_raw(), 10);
            frame.delay = if k + 1 == n { 200 } else { 50 };
            encoder.write_frame(&frame).map_err(|e| fail(&e))?;
        }
    }
    Ok(bytes)
}

/// Whether ground truth puts the robot's body origin within the reward's goal radius of the
/// goal landmark's centre (how evaluations score an episode).
pub fn scored_goal(world: &World, truth: Option<GroundTruth>) -> bool {
    truth.is_some_and(|t| {
        let (dx, dy) = (t.x_m - world.goal.x_m, t.y_m - world.goal.y_m);
        (dx * dx + dy * dy).sqrt() <= world.reward.goal_radius_m
    })
}

/// The Wilson score interval (95 %) of k successes in n trials, as [low, high].
pub fn wilson(k: usize, n: usize) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let (k, n, z) = (k as f64, n as f64, 1.959_963_984_540_054);
    let p = k / n;
    let denom = 1.0 + z * z / n;
    let centre = (p + z * z / (2.0 * n)) / denom;
    let half = z * ((p * (1.0 - p) / n) + z * z / (4.0 * n * n)).sqrt() / denom;
    [
        crate::experiments::round_to((centre - half).max(0.0), 4),
        crate::experiments::round_to((centre + half).min(1.0), 4),
    ]
}

impl<B: EnvBackend> Env<B> {
    /// What the backend is (`sim`, `aibo HOST`).
    pub fn backend_describe(&self) -> String {
        self.backend().describe()
    }
}

/// One (learner, world, run) of the experiment.
#[derive(Debug, Clone)]
pub(crate) struct Job {
    pub(crate) config: String,
    pub(crate) world_index: usize,
    pub(crate) run: usize,
    pub(crate) seed: u64,
}

/// One run's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct RunResult {
    pub(crate) config: String,
    pub(crate) world: String,
    pub(crate) seed: u64,
    pub(crate) outcome: String,
    pub(crate) experiments_to_learn: Option<usize>,
    pub(crate) returns: Vec<f64>,
    pub(crate) goal_reached: Vec<bool>,
    pub(crate) fresh_goals: usize,
    pub(crate) fresh_episodes: usize,
    /// The fresh episodes sampled from the policy (`--fresh-sampled`; 0 of 0 without).
    #[serde(default)]
    pub(crate) fresh_sampled_goals: usize,
    #[serde(default)]
    pub(crate) fresh_sampled_episodes: usize,
    pub(crate) actions: u64,
    pub(crate) wall_s: f64,
}

/// What the experiment's (learner, world, run) grid is, without the dictionaries: everything
/// its report depends on besides the runs' results (a shard records it, so that a merge needs
/// nothing else).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct GridSpec {
    /// The worlds as given (`--world`), in order.
    pub(crate) world_args: Vec<PathBuf>,
    /// Their names.
    pub(crate) world_names: Vec<String>,
    /// The NAC presets learned.
    pub(crate) configs: Vec<String>,
    /// The baselines.
    pub(crate) baselines: Vec<String>,
    /// Runs per (learner, world).
    pub(crate) runs: usize,
    /// Fresh episodes per run.
    pub(crate) fresh_episodes: usize,
    /// The fresh episodes also sampled from the policy (`--fresh-sampled`).
    #[serde(default)]
    pub(crate) fresh_sampled: bool,
    /// Experiments per run.
    pub(crate) max_experiments: u32,
    /// `closed` or `open`.
    pub(crate) actions: String,
    /// The first run's seed.
    pub(crate) first_seed: u64,
}

impl GridSpec {
    fn mode(&self) -> LoopMode {
        if self.actions == "open" {
            LoopMode::Open
        } else {
            LoopMode::Closed
        }
    }

    /// Every job of the grid, in the order the report lists their runs: learner (presets, then
    /// baselines), world, run.
    pub(crate) fn jobs(&self) -> Vec<Job> {
        let mut jobs = Vec::new();
        for name in self.configs.iter().chain(&self.baselines) {
            for wi in 0..self.world_names.len() {
                for run in 0..self.runs {
                    jobs.push(Job {
                        config: name.clone(),
                        world_index: wi,
                        run,
                        seed: self.first_seed + run as u64,
                    });
                }
            }
        }
        jobs
    }
}

/// The grid with what its runs need: each world resolved, with its dictionary and that
/// dictionary's file.
pub(crate) struct Grid {
    pub(crate) spec: GridSpec,
    pub(crate) loaded: Vec<(ResolvedWorld, PathBuf, Dictionary, PathBuf)>,
}

/// The grid of `options` (see [`run_experiment`]): worlds and dictionaries resolved.
pub(crate) fn plan(options: &ExperimentOptions) -> Result<Grid, ExperimentError> {
    let mut worlds: Vec<PathBuf> = options.worlds.clone();
    if worlds.is_empty() {
        worlds.push(options.world.clone());
        if !options.quick && !options.smoke {
            worlds.push(PathBuf::from("tmaze-mirrored"));
        }
    }
    let loaded: Vec<(ResolvedWorld, PathBuf, Dictionary, PathBuf)> = worlds
        .iter()
        .map(|w| {
            let resolved = crate::world::resolve(w)?;
            let (dictionary, dpath) =
                super::resolve_dictionary(&resolved.world, w, options.dictionary.as_deref())?;
            Ok((resolved, w.clone(), dictionary, dpath))
        })
        .collect::<Result<_, ExperimentError>>()?;
    let chosen: Vec<&str> = options.learners.iter().map(String::as_str).collect();
    for name in &chosen {
        if crate::rl::LearnerKind::parse(name).is_none() {
            return Err(ExperimentError::Learning(format!(
                "unknown learner `{name}` (NAC presets 1, 2, 3, robust, with PRESET:key=value \
                 overrides; baselines random, sarsa_lambda (sarsa_lambda:memory=1 with the \
                 memory features), oracle_q)"
            )));
        }
    }
    let (configs, baselines): (Vec<&str>, Vec<&str>) = if !chosen.is_empty() {
        chosen.iter().partition(|name| preset(name).is_some())
    } else if options.quick || options.smoke {
        (vec!["robust"], vec!["random"])
    } else {
        (
            vec!["1", "2", "3", "robust"],
            // SARSA(λ) on the state alone (the issue's baseline) and on the state with the
            // memory `robust` reads (the same features as NAC's beside its kernels).
            vec![
                "random",
                "sarsa_lambda",
                "sarsa_lambda:memory=1",
                "oracle_q",
            ],
        )
    };
    // --smoke (reproduce's pipeline check): one run of one experiment and one fresh episode,
    // open loop, labelled so; not a result.
    let smoke = options.smoke;
    let runs = options.runs.unwrap_or(if smoke {
        1
    } else if options.quick {
        4
    } else {
        10
    });
    let fresh = options.fresh_episodes.unwrap_or(if smoke {
        1
    } else if options.quick {
        10
    } else {
        20
    });
    let max_experiments =
        options
            .max_experiments
            .unwrap_or(if smoke { 1 } else { crate::rl::MAX_EXPERIMENTS });
    let mode = if options.open_loop || smoke {
        LoopMode::Open
    } else {
        LoopMode::Closed
    };
    let spec = GridSpec {
        world_args: worlds,
        world_names: loaded.iter().map(|l| l.0.world.name.clone()).collect(),
        configs: configs.iter().map(|c| c.to_string()).collect(),
        baselines: baselines.iter().map(|c| c.to_string()).collect(),
        runs,
        fresh_episodes: fresh,
        fresh_sampled: options.fresh_sampled,
        max_experiments,
        actions: mode_name(mode).into(),
        first_seed: options.seed,
    };
    Ok(Grid { spec, loaded })
}

/// Runs `jobs` of `grid` in parallel (rayon) on `gpu`, each resumable in
/// `out_root/CONFIG-WORLD-RUN`; the results in the jobs' order.
pub(crate) fn run_jobs(
    grid: &Grid,
    jobs: &[Job],
    out_root: &Path,
    gpu: &Gpu,
) -> Result<Vec<RunResult>, ExperimentError> {
    let spec = &grid.spec;
    let total = jobs.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let bar = std::sync::Mutex::new(super::progress_bar("learning"));
    let results: Vec<Result<RunResult, ExperimentError>> = jobs
        .par_iter()
        .map(|job| {
            let (resolved, _, dictionary, dpath) = &grid.loaded[job.world_index];
            let r = one_run(
                job,
                resolved,
                dictionary,
                dpath,
                gpu,
                out_root,
                spec.mode(),
                spec.max_experiments,
                spec.fresh_episodes,
                spec.fresh_sampled,
            );
            let n = done.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1;
            if let Ok(mut b) = bar.lock() {
                (b)(n, total);
            }
            r
        })
        .collect();
    results.into_iter().collect()
}

/// `experiment learning`.
pub fn run_experiment(options: &ExperimentOptions) -> Result<ExperimentReport, ExperimentError> {
    let started = Instant::now();
    let grid = plan(options)?;
    let out_root = options
        .out
        .clone()
        .unwrap_or_else(|| std::env::temp_dir().join("aibo-nav-learning"))
        .join("learning-runs");
    let gpu = crate::render::request_device()?;
    let results = run_jobs(&grid, &grid.spec.jobs(), &out_root, &gpu)?;
    let wall = started.elapsed().as_secs_f64();
    report(&grid.spec, &results, wall)
}

/// The experiment's report (learning.json, the markdown table, learning.png) from the results
/// of every run of the grid, in the grid's order; `wall_s` only goes to `timing`.
pub(crate) fn report(
    spec: &GridSpec,
    results: &[RunResult],
    wall_s: f64,
) -> Result<ExperimentReport, ExperimentError> {
    let configs: Vec<&str> = spec.configs.iter().map(String::as_str).collect();
    let baselines: Vec<&str> = spec.baselines.iter().map(String::as_str).collect();
    let mode = spec.mode();
    let (first_seed, runs, fresh, max_experiments) = (
        spec.first_seed,
        spec.runs,
        spec.fresh_episodes,
        spec.max_experiments,
    );
    let group = |names: &[&str]| -> Vec<Value> {
        let mut rows = Vec::new();
        for name in names {
            for world_name in &spec.world_names {
                let rs: Vec<&RunResult> = results
                    .iter()
                    .filter(|r| r.config == *name && r.world == *world_name)
                    .collect();
                let count = |o: &str| rs.iter().filter(|r| r.outcome == o).count();
                let learned = count("learned");
                let mut to_learn: Vec<f64> = rs
                    .iter()
                    .filter_map(|r| r.experiments_to_learn.map(|e| e as f64))
                    .collect();
                to_learn.sort_by(f64::total_cmp);
                let (goals, episodes) = rs.iter().fold((0, 0), |(g, e), r| {
                    (g + r.fresh_goals, e + r.fresh_episodes)
                });
                let mut row = json!({
                    "name": name,
                    "world": world_name,
                    "runs": rs.len(),
                    "learned": learned,
                    "spent_all_time": count("spent_all_time"),
                    "left_workspace": count("left_workspace"),
                    "learned_rate": if rs.is_empty() { 0.0 } else { crate::experiments::round_to(learned as f64 / rs.len() as f64, 4) },
                    "learned_rate_ci95": wilson(learned, rs.len()),
                    "experiments_to_learn_median": crate::experiments::median(&to_learn),
                    "fresh_success_rate": if episodes == 0 { 0.0 } else { crate::experiments::round_to(goals as f64 / episodes as f64, 4) },
                    "fresh_success_rate_ci95": wilson(goals, episodes),
                    "fresh_episodes": episodes,
                    "oracle": *name == "oracle_q",
                });
                if spec.fresh_sampled {
                    let (goals, episodes) = rs.iter().fold((0, 0), |(g, e), r| {
                        (g + r.fresh_sampled_goals, e + r.fresh_sampled_episodes)
                    });
                    row["fresh_sampled_success_rate"] = json!(if episodes == 0 {
                        0.0
                    } else {
                        crate::experiments::round_to(goals as f64 / episodes as f64, 4)
                    });
                    row["fresh_sampled_success_rate_ci95"] = json!(wilson(goals, episodes));
                    row["fresh_sampled_episodes"] = json!(episodes);
                }
                rows.push(row);
            }
        }
        rows
    };
    let configs_json = group(&configs);
    let baselines_json = group(&baselines);
    let mut markdown = String::from(
        "Table 4.10 (learning, in simulation; fresh episodes scored by ground truth)\n\n",
    );
    let mut header = vec![
        "learner",
        "world",
        "runs",
        "learned",
        "spent all time",
        "left workspace",
        "experiments to learn (median)",
        "fresh success [95 % CI]",
    ];
    if spec.fresh_sampled {
        header.push("fresh success, sampled [95 % CI]");
    }
    let percent = |row: &Value, key: &str| {
        let ci = &row[format!("{key}_ci95")];
        format!(
            "{:.0} % [{:.0}, {:.0}]",
            row[key].as_f64().unwrap_or(0.0) * 100.0,
            ci[0].as_f64().unwrap_or(0.0) * 100.0,
            ci[1].as_f64().unwrap_or(0.0) * 100.0
        )
    };
    let mut rows = Vec::new();
    for row in configs_json.iter().chain(&baselines_json) {
        let mut cells = vec![
            format!(
                "{}{}",
                row["name"].as_str().unwrap_or(""),
                if row["oracle"] == true {
                    " (oracle: ground truth state)"
                } else {
                    ""
                }
            ),
            row["world"].as_str().unwrap_or("").to_string(),
            row["runs"].to_string(),
            row["learned"].to_string(),
            row["spent_all_time"].to_string(),
            row["left_workspace"].to_string(),
            row["experiments_to_learn_median"]
                .as_f64()
                .map_or("–".into(), |v| format!("{v}")),
            percent(row, "fresh_success_rate"),
        ];
        if spec.fresh_sampled {
            cells.push(percent(row, "fresh_sampled_success_rate"));
        }
        rows.push(cells);
    }
    markdown.push_str(&super::table(&header, &rows));
    markdown.push_str(&format!("\nThesis (no figures): \"{THESIS_VERDICT}\"\n"));
    if mode == LoopMode::Open {
        markdown.push_str("\nOPEN-LOOP actions: a test/smoke mode, not the learning experiment.\n");
    }
    let png = learning_png(results, &spec.world_names, max_experiments)?;
    let wall = wall_s;
    let json = json!({
        "configs": configs_json,
        "baselines": baselines_json,
        "runs": results.iter().map(|r| {
            let mut run = json!({"config": r.config, "world": r.world, "seed": r.seed, "outcome": r.outcome,
                "goal_reached": r.goal_reached, "returns": r.returns, "fresh_goals": r.fresh_goals, "fresh_episodes": r.fresh_episodes});
            if spec.fresh_sampled {
                run["fresh_sampled_goals"] = json!(r.fresh_sampled_goals);
                run["fresh_sampled_episodes"] = json!(r.fresh_sampled_episodes);
            }
            run
        }).collect::<Vec<_>>(),
        "actions": mode_name(mode),
        "seeds": {"first_run_seed": first_seed, "runs": runs, "tuning_seeds": TUNING_SEEDS,
                  "evaluation_seed_offset": EVALUATION_SEED_OFFSET, "fresh_episodes_per_run": fresh},
        "max_experiments": max_experiments,
        "criterion": "fresh episode successful when ground truth puts the body origin within reward.goal_radius_m of the goal centre",
        "thesis": Value::Null,
        "thesis_verdict": THESIS_VERDICT,
        "timing": {"total_s": wall, "runs_wall_s": results.iter().map(|r| r.wall_s).sum::<f64>(),
                   "actions": results.iter().map(|r| r.actions).sum::<u64>()},
    });
    Ok(ExperimentReport {
        markdown,
        json,
        files: vec![("learning.png".into(), png)],
    })
}

/// The fresh greedy episodes of one finished run, episode by episode (`DIR/fresh.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct FreshRecord {
    /// The evaluation seed the episodes reset with.
    eval_seed: u64,
    /// The run's actions when it finished (which policy was evaluated).
    run_actions: u64,
    /// Whether episode e reached the goal, by ground truth.
    goals: Vec<bool>,
    /// The same for episode e sampled from the policy (`--fresh-sampled`).
    #[serde(default)]
    sampled: Vec<bool>,
}

impl FreshRecord {
    /// The record at `path`; `None` if missing or unreadable (the episodes are then redone).
    fn load(path: &Path) -> Option<Self> {
        serde_json::from_slice(&fs::read(path).ok()?).ok()
    }

    /// Written whole to a temporary file, then renamed over `path`.
    fn save(&self, path: &Path) -> Result<(), ExperimentError> {
        let tmp = path.with_extension("json.tmp");
        let file = |source| ExperimentError::File {
            path: path.to_path_buf(),
            source,
        };
        fs::write(&tmp, serde_json::to_vec_pretty(self)?).map_err(file)?;
        fs::rename(&tmp, path).map_err(file)?;
        Ok(())
    }
}

#[allow(clippy::too_many_arguments)]
fn one_run(
    job: &Job,
    resolved: &ResolvedWorld,
    dictionary: &Dictionary,
    dictionary_path: &Path,
    gpu: &Gpu,
    out_root: &Path,
    mode: LoopMode,
    max_experiments: u32,
    fresh: usize,
    fresh_sampled: bool,
) -> Result<RunResult, ExperimentError> {
    let started = Instant::now();
    let world = &resolved.world;
    let mut env = sim_env(
        world,
        &resolved.assets,
        dictionary.clone(),
        mode,
        gamma_of(&job.config),
        gpu,
    )?;
    let identity = RunIdentity {
        config: job.config.clone(),
        seed: job.seed,
        world: world.name.clone(),
        world_hash: resolved.world_ref.sha256.clone(),
        actions: mode_name(mode).into(),
        max_experiments,
    };
    let dir = out_root.join(format!("{}-{}-{}", job.config, world.name, job.run));
    let tj = TrainingJob {
        identity,
        resume: true,
        dictionary_path: dictionary_path.to_path_buf(),
        world_json: serde_json::to_value(&resolved.world_ref)?,
        greedy_gif: false,
        max_iterations: crate::rl::MAX_ITERATIONS,
    };
    let (report, _) = run_training(&mut env, world, &dir, &tj, &mut |_| {})?;
    let state = &report.state;
    let eval_seed = EVALUATION_SEED_OFFSET + job.seed;
    // Each fresh episode's result is kept in DIR/fresh.json as it ends, so that an
    // interrupted experiment resumes its evaluation where it stopped; the results belong to
    // this finished run's policy (its seed and action count) and are redone otherwise.
    let fresh_path = dir.join("fresh.json");
    let mut record = FreshRecord::load(&fresh_path)
        .filter(|r| r.eval_seed == eval_seed && r.run_actions == state.total_actions)
        .unwrap_or(FreshRecord {
            eval_seed,
            run_actions: state.total_actions,
            goals: Vec::new(),
            sampled: Vec::new(),
        });
    record.goals.truncate(fresh);
    let sampled_episodes = if fresh_sampled { fresh } else { 0 };
    record.sampled.truncate(sampled_episodes);
    // The greedy episodes first, then the sampled ones from the same starts (experiment e).
    for sampled in [false, true] {
        let (n, done) = if sampled {
            (sampled_episodes, record.sampled.len())
        } else {
            (fresh, record.goals.len())
        };
        for e in done..n {
            let (steps, _, _) = evaluate_episode(
                &mut env,
                &state.learner,
                eval_seed,
                e as u32,
                crate::rl::MAX_ITERATIONS,
                sampled,
                &mut |_, _| {},
            )
            .map_err(train_error)?;
            let goal = scored_goal(world, steps.last().and_then(|s| s.info.ground_truth));
            if sampled {
                record.sampled.push(goal);
            } else {
                record.goals.push(goal);
            }
            record.save(&fresh_path)?;
        }
    }
    let fresh_goals = record.goals.iter().filter(|g| **g).count();
    let fresh_sampled_goals = record.sampled.iter().filter(|g| **g).count();
    let experiments_to_learn =
        (state.outcome == Some(RunOutcome::Learned)).then_some(state.results.len());
    Ok(RunResult {
        config: job.config.clone(),
        world: world.name.clone(),
        seed: job.seed,
        outcome: state
            .outcome
            .map_or("unfinished", RunOutcome::as_str)
            .into(),
        experiments_to_learn,
        returns: state
            .results
            .iter()
            .map(|r| crate::experiments::round_to(r.return_value, 6))
            .collect(),
        goal_reached: state.results.iter().map(|r| r.goal_reached).collect(),
        fresh_goals,
        fresh_episodes: fresh,
        fresh_sampled_goals,
        fresh_sampled_episodes: sampled_episodes,
        actions: state.total_actions,
        wall_s: started.elapsed().as_secs_f64(),
    })
}

/// SHA-256 of a file's bytes (hex; empty if unreadable).
pub fn file_hash(path: &Path) -> String {
    use sha2::{Digest, Sha256};
    fs::read(path).map_or(String::new(), |b| crate::rl::hex(&Sha256::digest(&b)))
}

/// Learning curves: mean return per experiment with its spread (min–max) across runs, one line
/// per learner, one chart per world.
fn learning_png(
    results: &[RunResult],
    worlds: &[String],
    max_experiments: u32,
) -> Result<Vec<u8>, ExperimentError> {
    let mut names: Vec<String> = Vec::new();
    for r in results {
        if !names.contains(&r.config) {
            names.push(r.config.clone());
        }
    }
    let charts: Vec<Chart> = worlds
        .iter()
        .map(|w| Chart {
            title: format!("return per experiment · {w} (mean, min–max over runs)"),
            x_label: "experiment".into(),
            y_label: "return".into(),
            series: names
                .iter()
                .enumerate()
                .map(|(k, name)| {
                    let rs: Vec<&RunResult> = results
                        .iter()
                        .filter(|r| &r.config == name && &r.world == w)
                        .collect();
                    let mut points = Vec::new();
                    let mut band = Vec::new();
                    for e in 0..max_experiments as usize {
                        let vals: Vec<f64> = rs
                            .iter()
                            .filter_map(|r| r.returns.get(e).copied())
                            .collect();
                        if vals.is_empty() {
                            continue;
                        }
                        let mean = vals.iter().sum::<f64>() / vals.len() as f64;
                        let (lo, hi) = vals
                            .iter()
                            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                                (a.min(v), b.max(v))
                            });
                        points.push(((e + 1) as f64, mean));
                        band.push(((e + 1) as f64, lo, hi));
                    }
                    Series {
                        name: name.clone(),
                        points,
                        band,
                        colour: PALETTE[k % PALETTE.len()],
                    }
                })
                .collect(),
        })
        .collect();
    crate::plot::png(&charts, 620, 400).map_err(|e| ExperimentError::Learning(e.to_string()))
}
