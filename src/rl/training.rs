//! Training runs as the thesis defines them (§2.6, chapter 4): an *experiment* ends at the goal,
//! on leaving the workspace, or truncated (maxIterations = 100 actions, or the tracker lost
//! three actions in a row); a *run* is up to maxExperiments = 20 experiments with one learner,
//! and ends `learned` (the goal in three consecutive experiments), `spent_all_time`, or
//! `left_workspace` (five consecutive experiments ended by leaving it).
//!
//! ```text
//!   DIR/log.csv            one row per action (CONVENTIONS.md "Learning" header)
//!   DIR/checkpoint.json    after every action: the learner, the policy stream's position, the
//!                          experiment's actions so far (the simulator is rebuilt exactly by
//!                          replaying them from the experiment's reset), log.csv's length
//!   DIR/summary.json, DIR/policy.ron, DIR/learning_curve.png   when the run ends
//! ```
//!
//! `resume` continues from the newest good checkpoint: log.csv is cut back to the bytes it
//! covers, the experiment in progress is reset and its actions replayed (the learner does not
//! see them again: its state is the checkpoint's), and the replayed state is checked against
//! the checkpoint's, so a resumed run is byte-identical to one never interrupted (same build,
//! same graphics adapter) or says why it cannot be.

use std::fs::{self, File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::agents::{AgentObs, Learner, NacAgent, OracleQ, SarsaLambda, Transition};
use super::checkpoint::{self, CheckpointError};
use super::env::{Env, EnvBackend, EnvError, EnvTiming, Info, Step, TimeLimit};
use super::memory::Memory;
use super::policy::uniform_action;
use super::presets::preset;
use crate::control::{Action, LoopMode};

/// The header of `log.csv` (CONVENTIONS.md, "Learning"), then our extra columns.
pub const LOG_HEADER: &str = "experiment,step,action,reward,return,track_status,robot_x_m,robot_y_m,robot_heading_deg,distance_m,phi_deg,action_outcome,terminated,truncated,true_x_m,true_y_m,true_yaw_deg";

/// The thesis's maxExperiments.
pub const MAX_EXPERIMENTS: u32 = 20;
/// The thesis's maxIterations (actions per experiment).
pub const MAX_ITERATIONS: u32 = 100;
/// Goals in a row that make a run `learned`.
pub const LEARNED_STREAK: u32 = 3;
/// Experiments in a row ended by leaving the workspace that stop a run.
pub const LEFT_STREAK: u32 = 5;

/// What learns: a NAC preset or a baseline.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum LearnerKind {
    /// NAC with the named preset (`1`, `2`, `3`, `robust`).
    Nac(String),
    /// Uniform random actions.
    Random,
    /// Linear SARSA(λ) on the state vector.
    SarsaLambda,
    /// Linear SARSA(λ) on the state vector and the memory features (`sarsa_lambda:memory=1`).
    SarsaLambdaWithMemory,
    /// Tabular Q-learning on ground truth (an oracle; simulation only).
    OracleQ,
}

impl LearnerKind {
    /// From a name: a preset, or `random`, `sarsa_lambda` (`sarsa_lambda:memory=1` with the
    /// memory features), `oracle_q`.
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "random" => Some(Self::Random),
            "sarsa_lambda" | "sarsa_lambda:memory=0" => Some(Self::SarsaLambda),
            "sarsa_lambda:memory=1" => Some(Self::SarsaLambdaWithMemory),
            "oracle_q" => Some(Self::OracleQ),
            n if preset(n).is_some() => Some(Self::Nac(n.to_string())),
            _ => None,
        }
    }

    /// The name, as `parse` takes it.
    pub fn name(&self) -> String {
        match self {
            Self::Nac(p) => p.clone(),
            Self::Random => "random".into(),
            Self::SarsaLambda => "sarsa_lambda".into(),
            Self::SarsaLambdaWithMemory => "sarsa_lambda:memory=1".into(),
            Self::OracleQ => "oracle_q".into(),
        }
    }

    /// A fresh learner for states of `state_len`, its random draws from the run's seed.
    pub fn build(&self, state_len: usize, seed: u64) -> Learner {
        match self {
            Self::Nac(p) => {
                let config = preset(p).expect("a preset name checked by parse");
                let mut rng = stream(seed, "rbf_centres");
                Learner::Nac(Box::new(NacAgent::new(config, state_len, &mut rng)))
            }
            Self::Random => Learner::Random,
            Self::SarsaLambda => Learner::SarsaLambda(SarsaLambda::new(state_len)),
            Self::SarsaLambdaWithMemory => {
                Learner::SarsaLambda(SarsaLambda::with_memory(state_len))
            }
            Self::OracleQ => Learner::OracleQ(OracleQ::default()),
        }
    }
}

/// The random stream `name` of the run of `seed` (CONVENTIONS.md: one named sub-stream per
/// component).
pub fn stream(seed: u64, name: &str) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(crate::world::fnv1a64(name.as_bytes()));
    rng
}

/// What a run is: recorded in the checkpoint and refused on a mismatching `--resume`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunIdentity {
    /// The learner (`robust`, `1`, …, or a baseline).
    pub config: String,
    /// The run's seed.
    pub seed: u64,
    /// The world's name.
    pub world: String,
    /// A hash of the world file's content.
    pub world_hash: String,
    /// `closed` or `open` (open loop: tests and smoke runs only).
    pub actions: String,
    /// The most experiments.
    pub max_experiments: u32,
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunOutcome {
    /// The goal in three consecutive experiments.
    Learned,
    /// All experiments used without that.
    SpentAllTime,
    /// Five consecutive experiments ended by leaving the workspace.
    LeftWorkspace,
}

impl RunOutcome {
    /// `learned`, `spent_all_time`, `left_workspace`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Learned => "learned",
            Self::SpentAllTime => "spent_all_time",
            Self::LeftWorkspace => "left_workspace",
        }
    }
}

/// How one experiment ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ExperimentResult {
    /// The goal was reached (by the tracker).
    pub goal_reached: bool,
    /// The workspace was left (by the tracker).
    pub left_workspace: bool,
    /// Cut off (time limit or tracker lost).
    pub truncated: bool,
    /// Actions taken.
    pub actions: u32,
    /// The sum of rewards.
    pub return_value: f64,
}

/// Everything the rest of a run depends on (the checkpoint's body).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunState {
    /// What the run is.
    pub identity: RunIdentity,
    /// The learner, whole.
    pub learner: Learner,
    /// The policy stream's position (ChaCha word position, decimal).
    pub rng_word_pos: String,
    /// The experiment in progress (0-based).
    pub experiment: u32,
    /// Its actions so far (replayed on resume).
    pub actions: Vec<u8>,
    /// Its return so far.
    pub current_return: f64,
    /// SHA-256 of the current state vector's bits (checked after a replay).
    pub state_hash: String,
    /// The experiments that ended.
    pub results: Vec<ExperimentResult>,
    /// Actions in all.
    pub total_actions: u64,
    /// Bytes of log.csv this checkpoint covers.
    pub log_bytes: u64,
    /// Set when the run has ended.
    pub outcome: Option<RunOutcome>,
}

/// Why training failed or was refused.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// The environment failed.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// A checkpoint could not be written or none could be read.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// An output file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// The request contradicts what is in the folder.
    #[error("{0}")]
    Refused(String),
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> TrainError + '_ {
    move |source| TrainError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// A progress report after each action.
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    /// Experiment (0-based).
    pub experiment: u32,
    /// Action within it (1-based, after the action).
    pub step: u32,
    /// The last reward.
    pub reward: f64,
    /// Goals so far.
    pub goals: u32,
    /// The most experiments.
    pub max_experiments: u32,
}

/// What a finished run reports.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// The final state (outcome set).
    pub state: RunState,
    /// Whether this call did anything (false: `resume` of a finished run).
    pub trained: bool,
    /// Wall time of this call (seconds; not a result).
    pub wall_s: f64,
    /// The environment's time split (this call).
    pub env_timing: EnvTiming,
    /// Seconds in the learner (this call).
    pub learning_s: f64,
    /// When the newest checkpoint was refused and the previous one used, why.
    pub fell_back: Option<String>,
}

/// Options of [`train`].
#[derive(Debug, Clone)]
pub struct TrainOptions {
    /// What the run is.
    pub identity: RunIdentity,
    /// Continue a run from its checkpoint (a folder without one starts fresh).
    pub resume: bool,
    /// Actions per experiment (default [`MAX_ITERATIONS`]).
    pub max_iterations: u32,
}

fn state_hash(state: &[f32]) -> String {
    let mut h = Sha256::new();
    for v in state {
        h.update(v.to_bits().to_le_bytes());
    }
    checkpoint::hex(&h.finalize())
}

fn fmt_opt(v: Option<f64>, decimals: usize) -> String {
    v.map_or(String::new(), |v| format!("{v:.decimals$}"))
}

/// One `log.csv` row.
pub fn log_row(experiment: u32, step: u32, action: Action, s: &Step, ret: f64) -> String {
    let t = &s.info.track;
    let robot = t.robot.as_ref();
    let truth = s.info.ground_truth;
    format!(
        "{experiment},{step},{},{:.6},{:.6},{},{},{},{},{},{},{},{},{},{},{},{}\n",
        action.index(),
        s.reward,
        ret,
        t.status.as_str(),
        fmt_opt(robot.map(|r| r.x_m), 4),
        fmt_opt(robot.map(|r| r.y_m), 4),
        fmt_opt(robot.map(|r| r.heading_rad.to_degrees()), 2),
        fmt_opt(t.distance_m, 4),
        fmt_opt(t.phi_rad.map(f64::to_degrees), 2),
        s.info.outcome.map_or("", |o| o.as_str()),
        u8::from(s.terminated),
        u8::from(s.truncated),
        fmt_opt(truth.map(|g| g.x_m), 4),
        fmt_opt(truth.map(|g| g.y_m), 4),
        fmt_opt(truth.map(|g| g.yaw_rad.to_degrees()), 2),
    )
}

/// Whether `dir` holds a run (a checkpoint or a log).
pub fn holds_a_run(dir: &Path) -> bool {
    dir.join(checkpoint::CHECKPOINT_FILE).exists()
        || dir.join(checkpoint::PREVIOUS_CHECKPOINT_FILE).exists()
        || dir.join("log.csv").exists()
}

/// Trains (or resumes) the run of `options` in `dir` on `env`.
pub fn train<B: EnvBackend>(
    env: &mut Env<B>,
    dir: &Path,
    options: &TrainOptions,
    progress: &mut dyn FnMut(Progress),
) -> Result<RunReport, TrainError> {
    let started = Instant::now();
    fs::create_dir_all(dir).map_err(io_err(dir))?;
    let log_path = dir.join("log.csv");
    let id = &options.identity;
    let mut fell_back = None;
    let loaded = if options.resume {
        checkpoint::load::<RunState>(dir)?
    } else {
        if holds_a_run(dir) {
            return Err(TrainError::Refused(format!(
                "{} already holds a training run: pass --resume to continue it, or choose another --out",
                dir.display()
            )));
        }
        None
    };
    let mut run = match loaded {
        Some(l) => {
            if l.body.identity != *id {
                return Err(TrainError::Refused(format!(
                    "{}: --resume of another run: the folder holds {:?}, this command asks for {:?}",
                    l.path.display(),
                    l.body.identity,
                    id
                )));
            }
            if let Some(e) = l.fell_back {
                fell_back = Some(format!("{e}; resumed from {}", l.path.display()));
            }
            l.body
        }
        None => {
            if options.resume && log_path.exists() {
                return Err(TrainError::Refused(format!(
                    "{}: a log without a readable checkpoint: cannot resume (move the folder away to start afresh)",
                    dir.display()
                )));
            }
            RunState {
                identity: id.clone(),
                learner: LearnerKind::parse(&id.config)
                    .ok_or_else(|| TrainError::Refused(format!("unknown config {:?}", id.config)))?
                    .build(env.state_len(), id.seed),
                rng_word_pos: "0".into(),
                experiment: 0,
                actions: Vec::new(),
                current_return: 0.0,
                state_hash: String::new(),
                results: Vec::new(),
                total_actions: 0,
                log_bytes: 0,
                outcome: None,
            }
        }
    };
    let env_before = env.timing();
    if run.outcome.is_some() {
        return Ok(RunReport {
            state: run,
            trained: false,
            wall_s: started.elapsed().as_secs_f64(),
            env_timing: EnvTiming::default(),
            learning_s: 0.0,
            fell_back,
        });
    }
    // log.csv: cut back to what the checkpoint covers, or a new file with its header.
    let mut log = if run.log_bytes > 0 {
        let file = OpenOptions::new()
            .write(true)
            .open(&log_path)
            .map_err(io_err(&log_path))?;
        file.set_len(run.log_bytes).map_err(io_err(&log_path))?;
        drop(file);
        let file = OpenOptions::new()
            .append(true)
            .open(&log_path)
            .map_err(io_err(&log_path))?;
        BufWriter::new(file)
    } else {
        let mut w = BufWriter::new(File::create(&log_path).map_err(io_err(&log_path))?);
        writeln!(w, "{LOG_HEADER}").map_err(io_err(&log_path))?;
        w.flush().map_err(io_err(&log_path))?;
        run.log_bytes = (LOG_HEADER.len() + 1) as u64;
        w
    };
    let mut rng = stream(id.seed, "policy");
    let word_pos: u128 = run.rng_word_pos.parse().map_err(|_| {
        TrainError::Refused(format!(
            "checkpoint: bad rng_word_pos {:?}",
            run.rng_word_pos
        ))
    })?;
    rng.set_word_pos(word_pos);
    let mut learning_s = 0.0;
    let mut time_limit = TimeLimit::new(options.max_iterations);

    while run.outcome.is_none() {
        let experiment = run.experiment;
        // The experiment's start, and the replay of its actions after a resume.
        let (mut state, mut info) = env.reset(id.seed, experiment)?;
        let mut memory = Memory::new();
        time_limit.reset();
        for &a in &run.actions.clone() {
            let action = Action::from_index(a as usize).expect("a logged action is 0..4");
            let mut step = env.step(action)?;
            time_limit.apply(&mut step);
            memory.after(a as usize, step.info.outcome, &state, &step.state);
            state = step.state;
            info = step.info;
        }
        if !run.actions.is_empty() && state_hash(&state) != run.state_hash {
            return Err(TrainError::Refused(format!(
                "{}: replaying experiment {experiment}'s {} actions did not reproduce the checkpoint's state (another build or graphics adapter?): cannot resume exactly",
                dir.display(),
                run.actions.len()
            )));
        }
        let mut goals = run.results.iter().filter(|r| r.goal_reached).count() as u32;
        loop {
            let before = memory;
            let obs = AgentObs {
                state: &state,
                memory: before.features(),
                truth: run.learner.visible_truth(info.ground_truth),
            };
            let (u1, u2): (f64, f64) = (rng.random(), rng.random());
            let action_index = run.learner.act(obs, u1, u2);
            let action = Action::from_index(action_index).expect("a learner acts in 0..4");
            let mut step = env.step(action)?;
            time_limit.apply(&mut step);
            memory.after(action_index, step.info.outcome, &state, &step.state);
            let t0 = Instant::now();
            let (u3, u4): (f64, f64) = (rng.random(), rng.random());
            run.learner.learn(
                Transition {
                    obs,
                    action: action_index,
                    reward: step.reward,
                    next: AgentObs {
                        state: &step.state,
                        memory: memory.features(),
                        truth: run.learner.visible_truth(step.info.ground_truth),
                    },
                    terminated: step.terminated,
                    truncated: step.truncated,
                },
                u3,
                u4,
            );
            learning_s += t0.elapsed().as_secs_f64();
            run.current_return += step.reward;
            let row = log_row(
                experiment,
                run.actions.len() as u32,
                action,
                &step,
                run.current_return,
            );
            log.write_all(row.as_bytes()).map_err(io_err(&log_path))?;
            log.flush().map_err(io_err(&log_path))?;
            run.log_bytes += row.len() as u64;
            run.actions.push(action_index as u8);
            run.total_actions += 1;
            let ended = step.terminated || step.truncated;
            if step.info.goal_reached {
                goals += 1;
            }
            progress(Progress {
                experiment,
                step: run.actions.len() as u32,
                reward: step.reward,
                goals,
                max_experiments: id.max_experiments,
            });
            if ended {
                env.end_episode();
                run.results.push(ExperimentResult {
                    goal_reached: step.info.goal_reached,
                    left_workspace: step.info.left_workspace,
                    truncated: step.truncated,
                    actions: run.actions.len() as u32,
                    return_value: run.current_return,
                });
                run.experiment += 1;
                run.actions.clear();
                run.current_return = 0.0;
                run.state_hash.clear();
                run.outcome = outcome_of(&run.results, id.max_experiments);
            } else {
                run.state_hash = state_hash(&step.state);
            }
            run.rng_word_pos = rng.get_word_pos().to_string();
            checkpoint::save(dir, &run)?;
            if ended {
                break;
            }
            state = step.state;
            info = step.info;
        }
    }
    let env_after = env.timing();
    Ok(RunReport {
        state: run,
        trained: true,
        wall_s: started.elapsed().as_secs_f64(),
        env_timing: env_after.since(&env_before),
        learning_s,
        fell_back,
    })
}

/// The run's outcome after these experiments, if it has ended.
pub fn outcome_of(results: &[ExperimentResult], max_experiments: u32) -> Option<RunOutcome> {
    let tail = |f: fn(&ExperimentResult) -> bool, n: u32| {
        results.len() >= n as usize && results[results.len() - n as usize..].iter().all(f)
    };
    if tail(|r| r.goal_reached, LEARNED_STREAK) {
        Some(RunOutcome::Learned)
    } else if tail(|r| r.left_workspace, LEFT_STREAK) {
        Some(RunOutcome::LeftWorkspace)
    } else if results.len() as u32 >= max_experiments {
        Some(RunOutcome::SpentAllTime)
    } else {
        None
    }
}

/// One greedy (or, for `random`, uniform) episode of a learner, without learning: evaluation.
/// With `sampled`, the actions are drawn from the learner as it trained instead
/// ([`Learner::act`]: NAC's policy with its exploration floor, the baselines ε-greedy), from
/// the episode's own `evaluation` stream. Returns the steps and whether the goal was reached.
pub fn evaluate_episode<B: EnvBackend>(
    env: &mut Env<B>,
    learner: &Learner,
    seed: u64,
    experiment: u32,
    max_iterations: u32,
    sampled: bool,
    on_step: &mut dyn FnMut(&Step, Action),
) -> Result<(Vec<Step>, bool, Info), TrainError> {
    let (mut state, mut info) = env.reset(seed, experiment)?;
    let first_info = info.clone();
    let mut rng = stream(seed ^ u64::from(experiment), "evaluation");
    // `act` may keep a plan (SARSA's next action), so a copy acts; the learner is unchanged.
    let mut acting = sampled.then(|| learner.clone());
    let mut limit = TimeLimit::new(max_iterations);
    let mut steps = Vec::new();
    let mut memory = Memory::new();
    loop {
        let obs = AgentObs {
            state: &state,
            memory: memory.features(),
            truth: learner.visible_truth(info.ground_truth),
        };
        let a = if let Some(l) = acting.as_mut() {
            let (u1, u2): (f64, f64) = (rng.random(), rng.random());
            l.act(obs, u1, u2)
        } else if learner.has_greedy() {
            learner.greedy(obs)
        } else {
            // `random`, evaluated as it runs: uniformly (two draws, as `Learner::act` takes).
            let (u1, _u2): (f64, f64) = (rng.random(), rng.random());
            uniform_action(u1)
        };
        let action = Action::from_index(a).expect("0..4");
        let mut step = env.step(action)?;
        limit.apply(&mut step);
        memory.after(a, step.info.outcome, &state, &step.state);
        on_step(&step, action);
        let ended = step.terminated || step.truncated;
        state = step.state.clone();
        info = step.info.clone();
        steps.push(step);
        if ended {
            env.end_episode();
            break;
        }
    }
    let goal = steps.last().is_some_and(|s| s.info.goal_reached);
    Ok((steps, goal, first_info))
}

/// `closed` or `open` (the label every output carries).
pub fn mode_name(mode: LoopMode) -> &'static str {
    match mode {
        LoopMode::Closed => "closed",
        LoopMode::Open => "open",
    }
}
