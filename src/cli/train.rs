//! `aibo-nav train`: a training run of the learning (thesis §2.6, Table 4.10) in a simulated
//! T-maze (or on the real robot): NAC (`--config 1|2|3|robust`) or a baseline, up to 20
//! experiments of up to 100 closed-loop actions, a checkpoint after every action, `--resume`
//! to continue a killed run byte-identically. Writes `DIR/log.csv`, `DIR/summary.json`,
//! `DIR/learning_curve.png`, `DIR/policy.ron` and `DIR/learned.gif` (one greedy episode of the
//! final policy). `--backend aibo --addr HOST --zenith SRC` trains on an Aibo: a free-running
//! (real) robot is put at each experiment's start by the operator, who answers with Enter or the
//! robot's head button; against `fake-aibo --lockstep` with `--zenith fake:` no one is needed and
//! the log equals the simulator's.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, bail};

use super::backend::{Backend, BackendArgs, open_aibo_backend};
use crate::control::LoopMode;
use crate::experiments::aibo_env::aibo_env;
use crate::experiments::learning::{TrainingJob, gamma_of, run_training};
use crate::experiments::learning_env::sim_env;
use crate::rl::{
    Env, EnvBackend, LearnerKind, MAX_EXPERIMENTS, MAX_ITERATIONS, RunIdentity, mode_name,
};
use crate::world::{self, DEFAULT_WORLD, World};
use crate::zenith::ZenithSpec;

/// Arguments of `train`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The world: a world file (RON) or a built-in world's name (`aibo-nav worlds`).
    #[arg(long, value_name = "FILE|NAME", default_value = DEFAULT_WORLD)]
    pub world: PathBuf,
    /// The learner: a NAC preset (`1`, `2`, `3`: the thesis's (λ, γ, α, ε); `robust`: ours,
    /// with the memory of its last step, see `rl::presets`; `PRESET:key=value,…` overrides) or
    /// a baseline (`random`, `sarsa_lambda`, `sarsa_lambda:memory=1`, `oracle_q` — the oracle
    /// reads ground truth and is an upper bound, not a learner from the camera).
    #[arg(long, default_value = "robust", value_parser = parse_config)]
    pub config: String,
    /// The run's seed (experiment e's start perturbation and walk errors come from it and e;
    /// the policy's draws from it).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Folder for the run's files (created if missing; refused if it holds another run and
    /// `--resume` is not given).
    #[arg(long, value_name = "DIR", default_value = "out/train")]
    pub out: PathBuf,
    /// Continue the run in DIR from its last checkpoint (a finished run: show it and change
    /// nothing; a folder without a checkpoint: start fresh).
    #[arg(long)]
    pub resume: bool,
    /// The most experiments of the run (the thesis's maxExperiments: 20).
    #[arg(long, value_name = "N", default_value_t = MAX_EXPERIMENTS)]
    pub max_experiments: u32,
    /// The visual dictionary (default: the world's, built on first use and cached).
    #[arg(long, value_name = "FILE")]
    pub dictionary: Option<PathBuf>,
    /// `closed`: the actions closed loop by vision (the learning); `open`: each action its
    /// nominal open-loop command (tests and smoke runs only; every output says so).
    #[arg(long, default_value = "closed", value_parser = ["closed", "open"])]
    pub actions: String,
    /// The robot: `sim` (the simulator) or `aibo` (a real ERS-7 over Tekkotsu, or `aibo-nav
    /// fake-aibo`; needs --addr and --zenith).
    #[command(flatten)]
    pub backend: BackendArgs,
    /// The overhead camera (`--backend aibo`): the lab's `v4l2:/dev/videoN`, a recording
    /// `dir:PATH`, or `fake:` (the view of `fake-aibo --lockstep` over the robot's link).
    #[arg(long, value_name = "SRC")]
    pub zenith: Option<ZenithSpec>,
    /// The time limit of an experiment in actions (the thesis's maxIterations, 100). For tests
    /// only: a run with another limit is not the thesis's.
    #[arg(long, hide = true, default_value_t = MAX_ITERATIONS)]
    pub max_iterations: u32,
    /// Print summary.json instead of the closing line.
    #[arg(long)]
    pub json: bool,
}

fn parse_config(s: &str) -> Result<String, String> {
    LearnerKind::parse(s).map(|k| k.name()).ok_or_else(|| {
        format!("unknown config {s:?}: expected 1, 2, 3, robust (PRESET:key=value overrides), random, sarsa_lambda, sarsa_lambda:memory=1 or oracle_q")
    })
}

/// Runs `train`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if args.max_experiments == 0 {
        bail!("--max-experiments must be at least 1");
    }
    if args.max_iterations == 0 {
        bail!("--max-iterations must be at least 1");
    }
    let resolved = world::resolve(&args.world)?;
    let mut world = resolved.world.clone();
    let (dictionary, dictionary_path) =
        crate::experiments::resolve_dictionary(&world, &args.world, args.dictionary.as_deref())?;
    let mode = if args.actions == "open" {
        LoopMode::Open
    } else {
        LoopMode::Closed
    };
    let identity = RunIdentity {
        config: args.config.clone(),
        seed: args.seed,
        world: world.name.clone(),
        world_hash: resolved.world_ref.sha256.clone(),
        actions: mode_name(mode).into(),
        max_experiments: args.max_experiments,
    };
    let job = TrainingJob {
        identity,
        resume: args.resume,
        dictionary_path,
        world_json: serde_json::to_value(&resolved.world_ref)?,
        greedy_gif: true,
        max_iterations: args.max_iterations,
    };
    let gamma = gamma_of(&args.config);
    match args.backend.backend {
        Backend::Sim => {
            if args.zenith.is_some() {
                bail!(
                    "--zenith is the overhead camera of --backend aibo (the simulator renders its own)"
                );
            }
            let gpu = crate::render::request_device()?;
            let mut env = sim_env(&world, &resolved.assets, dictionary, mode, gamma, &gpu)?;
            train_on(&mut env, &world, &args, &job, mode)
        }
        Backend::Aibo => {
            let backend =
                open_aibo_backend(&args.backend, args.zenith.as_ref(), &mut world, &args.world)?;
            let mut env = aibo_env(&world, dictionary, mode, gamma, backend)?;
            let result = train_on(&mut env, &world, &args, &job, mode);
            env.into_backend().shutdown();
            result
        }
    }
}

/// Trains on `env`, with the progress bar, and prints the closing line (or summary.json).
fn train_on<B: EnvBackend>(
    env: &mut Env<B>,
    world: &World,
    args: &Args,
    job: &TrainingJob,
    mode: LoopMode,
) -> anyhow::Result<ExitCode> {
    let per_experiment = u64::from(args.max_iterations);
    let bar = indicatif::ProgressBar::new(u64::from(args.max_experiments) * per_experiment);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("train [{bar:30}] {msg} ({elapsed}, eta {eta})")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    let mut progress = |p: crate::rl::Progress| {
        bar.set_position(u64::from(p.experiment) * per_experiment + u64::from(p.step));
        bar.set_message(format!(
            "experiment {}/{} action {} reward {:+.3} goals {}",
            p.experiment + 1,
            p.max_experiments,
            p.step,
            p.reward,
            p.goals
        ));
    };
    let (report, summary) = run_training(env, world, &args.out, job, &mut progress)
        .with_context(|| format!("training into {}", args.out.display()))?;
    bar.finish_and_clear();
    if let Some(why) = &report.fell_back {
        eprintln!("warning: the newest checkpoint was refused: {why}");
    }
    if args.json {
        super::print_stdout(&format!("{}\n", serde_json::to_string_pretty(&summary)?))?;
    } else {
        let state = &report.state;
        let goals = state.results.iter().filter(|r| r.goal_reached).count();
        let verb = if report.trained {
            ""
        } else {
            " (already finished; nothing changed)"
        };
        super::print_stdout(&format!(
            "{}{}: {} after {} experiments ({} actions, goal in {} of them){}; files in {}\n",
            state.identity.config,
            if mode == LoopMode::Open {
                " [OPEN-LOOP test mode]"
            } else {
                ""
            },
            state.outcome.map_or("unfinished", |o| o.as_str()),
            state.results.len(),
            state.total_actions,
            goals,
            verb,
            args.out.display()
        ))?;
    }
    Ok(ExitCode::SUCCESS)
}
