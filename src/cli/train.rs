//! `aibo-nav train`: a training run of the learning (thesis §2.6, Table 4.10) in a simulated
//! T-maze (or on the real robot): NAC (`--config 1|2|3|robust`) or a baseline, up to 20
//! experiments of up to 100 closed-loop actions, a checkpoint after every action, `--resume`
//! to continue a killed run byte-identically. Writes `DIR/log.csv`, `DIR/summary.json`,
//! `DIR/learning_curve.png`, `DIR/policy.ron` and `DIR/learned.gif` (one greedy episode of the
//! final policy).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, bail};

use crate::control::LoopMode;
use crate::experiments::learning::{TrainingJob, gamma_of, run_training};
use crate::experiments::learning_env::sim_env;
use crate::rl::{LearnerKind, MAX_EXPERIMENTS, RunIdentity, mode_name};
use crate::world::{self, DEFAULT_WORLD};

/// Arguments of `train`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The world: a world file (RON) or a built-in world's name (`aibo-nav worlds`).
    #[arg(long, value_name = "FILE|NAME", default_value = DEFAULT_WORLD)]
    pub world: PathBuf,
    /// The learner: a NAC preset (`1`, `2`, `3`: the thesis's (λ, γ, α, ε); `robust`: ours,
    /// see `rl::presets`) or a baseline (`random`, `sarsa_lambda`, `oracle_q` — the oracle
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
    /// `sim` (the simulator) or `aibo` (a real ERS-7 over Tekkotsu; needs --addr and --zenith).
    #[arg(long, default_value = "sim", value_parser = ["sim", "aibo"])]
    pub backend: String,
    /// The robot's address (`--backend aibo`).
    #[arg(long)]
    pub addr: Option<String>,
    /// Shift every Tekkotsu port by N (`--backend aibo`).
    #[arg(long, default_value_t = 0)]
    pub port_offset: u16,
    /// The overhead camera (`--backend aibo`): `dir:PATH`, `v4l2:/dev/videoN`.
    #[arg(long)]
    pub zenith: Option<String>,
    /// Print summary.json instead of the closing line.
    #[arg(long)]
    pub json: bool,
}

fn parse_config(s: &str) -> Result<String, String> {
    LearnerKind::parse(s).map(|k| k.name()).ok_or_else(|| {
        format!("unknown config {s:?}: expected 1, 2, 3, robust, random, sarsa_lambda or oracle_q")
    })
}

/// Runs `train`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if args.backend == "aibo" {
        if args.addr.is_none() || args.zenith.is_none() {
            bail!("--backend aibo needs --addr HOST and --zenith SRC (the lab's overhead camera)");
        }
        bail!(
            "--backend aibo: training on the real robot is not available in this build yet (the simulator is: --backend sim)"
        );
    }
    if args.max_experiments == 0 {
        bail!("--max-experiments must be at least 1");
    }
    let resolved = world::resolve(&args.world)?;
    let world = resolved.world.clone();
    let (dictionary, dictionary_path) =
        crate::experiments::resolve_dictionary(&world, &args.world, args.dictionary.as_deref())?;
    let mode = if args.actions == "open" {
        LoopMode::Open
    } else {
        LoopMode::Closed
    };
    let gpu = crate::render::request_device()?;
    let mut env = sim_env(
        &world,
        &resolved.assets,
        dictionary,
        mode,
        gamma_of(&args.config),
        &gpu,
    )?;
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
    };
    let bar = indicatif::ProgressBar::new(u64::from(args.max_experiments) * 100);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("train [{bar:30}] {msg} ({elapsed}, eta {eta})")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    let mut progress = |p: crate::rl::Progress| {
        bar.set_position(u64::from(p.experiment) * 100 + u64::from(p.step));
        bar.set_message(format!(
            "experiment {}/{} action {} reward {:+.3} goals {}",
            p.experiment + 1,
            p.max_experiments,
            p.step,
            p.reward,
            p.goals
        ));
    };
    let (report, summary) = run_training(&mut env, &world, &args.out, &job, &mut progress)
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
