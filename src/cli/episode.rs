//! `aibo-nav episode (--policy FILE [--greedy] | --actions 0,0,2,…)`: one experiment of the
//! learning's environment, replaying a trained policy or a list of actions, from the reset of
//! `--seed` (experiment 0 of that run seed, as `train --seed S` starts). Writes `DIR/log.csv`
//! (the training log's columns), `DIR/summary.json` and `DIR/episode.gif`. `--backend aibo
//! --addr HOST --zenith SRC` runs it on an Aibo (as `train --backend aibo`).

use std::fmt::Write as _;
use std::fs;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, bail};
use serde_json::json;

use super::backend::{Backend, BackendArgs, open_aibo_backend};
use crate::control::{Action, LoopMode};
use crate::experiments::aibo_env::aibo_env;
use crate::experiments::learning::{PolicyFile, gamma_of, scored_goal, write_atomic};
use crate::experiments::learning_env::{DEFAULT_GAMMA, sim_env};
use crate::rl::{
    AgentObs, Env, EnvBackend, LOG_HEADER, MAX_ITERATIONS, Memory, TimeLimit, log_row, stream,
};
use crate::world::{self, DEFAULT_WORLD, ResolvedWorld, World};
use crate::zenith::ZenithSpec;

/// Arguments of `episode`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A trained policy (`train`'s DIR/policy.ron).
    #[arg(
        long,
        value_name = "FILE",
        conflicts_with = "actions",
        required_unless_present = "actions"
    )]
    pub policy: Option<PathBuf>,
    /// Take the policy's most probable action instead of sampling it.
    #[arg(long, requires = "policy")]
    pub greedy: bool,
    /// Actions to replay, comma-separated numbers (0 FORWARD, 1 BACKWARD, 2 LEFT, 3 RIGHT).
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    pub actions: Option<Vec<usize>>,
    /// The world: a world file (RON) or a built-in world's name.
    #[arg(long, value_name = "FILE|NAME", default_value = DEFAULT_WORLD)]
    pub world: PathBuf,
    /// The run seed whose experiment 0 this episode is.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// The visual dictionary (default: the world's, cached).
    #[arg(long, value_name = "FILE")]
    pub dictionary: Option<PathBuf>,
    /// Run the actions open loop (tests and smoke runs only).
    #[arg(long)]
    pub open_loop: bool,
    /// Folder for the files (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Print summary.json.
    #[arg(long)]
    pub json: bool,
    /// The robot: `sim` (the simulator) or `aibo` (a real ERS-7 over Tekkotsu, or `aibo-nav
    /// fake-aibo`; needs --addr and --zenith).
    #[command(flatten)]
    pub backend: BackendArgs,
    /// The overhead camera (`--backend aibo`): the lab's `v4l2:/dev/videoN`, a recording
    /// `dir:PATH`, or `fake:` (the view of `fake-aibo --lockstep` over the robot's link).
    #[arg(long, value_name = "SRC")]
    pub zenith: Option<ZenithSpec>,
}

/// Runs `episode`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let policy = args.policy.as_deref().map(PolicyFile::load).transpose()?;
    if let Some(list) = &args.actions {
        if let Some(bad) = list.iter().find(|&&a| a > 3) {
            bail!("--actions: {bad} is not an action (0 FORWARD, 1 BACKWARD, 2 LEFT, 3 RIGHT)");
        }
        if list.is_empty() {
            bail!("--actions: the list is empty");
        }
    }
    let resolved = world::resolve(&args.world)?;
    let world = resolved.world.clone();
    let (dictionary, _) =
        crate::experiments::resolve_dictionary(&world, &args.world, args.dictionary.as_deref())?;
    if let Some(p) = &policy
        && p.state_len != dictionary.words() + 3
    {
        bail!(
            "{}: the policy sees states of {} values, the dictionary gives {} (another --dictionary?)",
            args.policy
                .as_ref()
                .map_or(String::new(), |p| p.display().to_string()),
            p.state_len,
            dictionary.words() + 3
        );
    }
    let mode = if args.open_loop {
        LoopMode::Open
    } else {
        LoopMode::Closed
    };
    let gamma = policy
        .as_ref()
        .map_or(DEFAULT_GAMMA, |p| gamma_of(&p.identity.config));
    let mut world = world;
    match args.backend.backend {
        Backend::Sim => {
            if args.zenith.is_some() {
                bail!(
                    "--zenith is the overhead camera of --backend aibo (the simulator renders its own)"
                );
            }
            let gpu = crate::render::request_device()?;
            let mut env = sim_env(&world, &resolved.assets, dictionary, mode, gamma, &gpu)?;
            run_episode(&mut env, &args, policy.as_ref(), &world, &resolved)
        }
        Backend::Aibo => {
            let backend =
                open_aibo_backend(&args.backend, args.zenith.as_ref(), &mut world, &args.world)?;
            let mut env = aibo_env(&world, dictionary, mode, gamma, backend)?;
            let result = run_episode(&mut env, &args, policy.as_ref(), &world, &resolved);
            env.into_backend().shutdown();
            result
        }
    }
}

/// The columns after [`LOG_HEADER`] in an episode's `log.csv`: π(a | state) of each action.
pub const PROBABILITY_COLUMNS: [&str; 4] = ["p_forward", "p_backward", "p_left", "p_right"];

/// The episode on `env`, its files and its closing line.
fn run_episode<B: EnvBackend>(
    env: &mut Env<B>,
    args: &Args,
    policy: Option<&PolicyFile>,
    world: &World,
    resolved: &ResolvedWorld,
) -> anyhow::Result<ExitCode> {
    fs::create_dir_all(&args.out).with_context(|| args.out.display().to_string())?;
    let (mut state, mut info) = env.reset(args.seed, 0)?;
    let mut learner = policy.map(|p| p.learner.clone());
    let mut rng = stream(args.seed, "policy");
    let mut limit = TimeLimit::new(MAX_ITERATIONS);
    // Beside the training log's columns: the policy's probabilities in the state each action
    // was chosen in (empty for a list of actions), to see why a greedy policy did what it did.
    let mut log = format!("{LOG_HEADER},{}\n", PROBABILITY_COLUMNS.join(","));
    let mut ret = 0.0;
    let mut frames = vec![info.zenith.clone()];
    let mut path: Vec<(f64, f64)> = Vec::new();
    let (mut terminated, mut truncated, mut goal) = (false, false, false);
    let mut taken = Vec::new();
    let mut memory = Memory::new();
    for k in 0.. {
        let probabilities = learner
            .as_ref()
            .filter(|_| args.actions.is_none())
            .and_then(|l| l.probabilities(&state, memory.features()));
        let a = match (&args.actions, learner.as_mut()) {
            (Some(list), _) => match list.get(k) {
                Some(&a) => a,
                None => break,
            },
            (None, Some(l)) => {
                let obs = AgentObs {
                    state: &state,
                    memory: memory.features(),
                    truth: l.visible_truth(info.ground_truth),
                };
                if args.greedy {
                    l.greedy(obs)
                } else {
                    use rand::Rng;
                    let (u1, u2): (f64, f64) = (rng.random(), rng.random());
                    l.act(obs, u1, u2)
                }
            }
            (None, None) => unreachable!("clap requires --policy or --actions"),
        };
        let action = Action::from_index(a).expect("checked 0..4");
        let mut step = env.step(action)?;
        limit.apply(&mut step);
        memory.after(a, step.info.outcome, &state, &step.state);
        ret += step.reward;
        let row = log_row(0, k as u32, action, &step, ret);
        log.push_str(row.trim_end_matches('\n'));
        for i in 0..PROBABILITY_COLUMNS.len() {
            log.push(',');
            if let Some(p) = probabilities {
                // Writing to a String cannot fail.
                let _ = write!(log, "{:.4}", p[i]);
            }
        }
        log.push('\n');
        taken.push(a);
        frames.push(step.info.zenith.clone());
        let zc = &world.zenith_camera;
        path.extend(step.info.path.iter().map(|g| {
            let (u, v) = zc.project(g.x_m, g.y_m, 0.0);
            (u / 2.0, v / 2.0)
        }));
        terminated = step.terminated;
        truncated = step.truncated;
        goal = step.info.goal_reached;
        let ended = terminated || truncated;
        state = step.state;
        info = step.info;
        if ended {
            break;
        }
    }
    write_atomic(&args.out.join("log.csv"), log.as_bytes())?;
    let summary = json!({
        "seed": args.seed,
        "world": serde_json::to_value(&resolved.world_ref)?,
        "policy": args.policy.as_ref().map(|p| p.display().to_string()),
        "greedy": args.greedy,
        "actions": taken,
        "action_mode": if args.open_loop { "open" } else { "closed" },
        "return": crate::experiments::round_to(ret, 6),
        "terminated": terminated,
        "truncated": truncated,
        "goal_reached": goal,
        "goal_reached_by_ground_truth": scored_goal(world, info.ground_truth),
        "backend": env.backend_describe(),
        "final_track_status": info.track.status.as_str(),
    });
    write_atomic(
        &args.out.join("summary.json"),
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    let frames: Vec<image::RgbImage> = frames.into_iter().flatten().collect();
    write_atomic(
        &args.out.join("episode.gif"),
        &crate::experiments::learning::episode_gif(&frames, &path, "episode.gif")?,
    )?;
    if args.json {
        super::print_stdout(&format!("{}\n", serde_json::to_string_pretty(&summary)?))?;
    } else {
        super::print_stdout(&format!(
            "{} actions, return {:+.3}, {}; files in {}\n",
            taken.len(),
            ret,
            if goal {
                "goal reached"
            } else if terminated {
                "left the workspace"
            } else if truncated {
                "truncated"
            } else {
                "ended"
            },
            args.out.display()
        ))?;
    }
    Ok(ExitCode::SUCCESS)
}
