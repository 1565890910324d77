//! `rl::train` and `rl::evaluate_episode` in process, with open-loop actions and short
//! experiments, so that every value a run writes is checked (a few seconds; the CLI's SIGKILL
//! and resume end to end are `rl_train_resume`'s):
//!
//! - what a run writes adds up: `log.csv`'s experiments, steps, running returns and ends
//!   against the run's results, the checkpoint's byte count against the file, the progress
//!   reports against the rows, the outcome against the outcome rule;
//! - the goal's path: three goals in a row and the run is `learned`, the progress counting them;
//! - a crash anywhere (a panic after a row is written and before it is checkpointed: mid
//!   experiment, at an experiment's first action, a few actions on) resumes to the same run, and
//!   `--resume` on an empty folder starts one;
//! - a replay that does not reproduce the checkpoint's state (another dictionary here, another
//!   build or graphics adapter in life) is refused;
//! - evaluation: the time limit, greedy actions, sampled ones and `random`'s uniform draws, each
//!   from the episode's own `evaluation` stream of (seed ^ experiment).

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::sync::OnceLock;

use aibo_nav::bovw::Dictionary;
use aibo_nav::control::LoopMode;
use aibo_nav::experiments::dictionary::{DictionaryBuild, build_dictionary};
use aibo_nav::experiments::learning_env::{SimBackend, sim_env};
use aibo_nav::render::Gpu;
use aibo_nav::rl::{
    AgentObs, Env, LOG_HEADER, Learner, LearnerKind, Memory, Progress, RunIdentity, RunOutcome,
    RunReport, TrainError, TrainOptions, evaluate_episode, outcome_of, stream, train,
    uniform_action,
};
use aibo_nav::world::World;
use rand::Rng;

const MAX_ITERATIONS: u32 = 8;
/// NAC with its kernels placed after 8 actions (the preset waits 40), so that the short runs
/// here train a policy.
const NAC: &str = "robust:warmup=8";

/// A small dictionary of the T-maze from `images` views, built once per size for the tests of
/// this file (the crate is unoptimised under cargo-mutants, where this test runs for every
/// mutant).
fn dictionary(images: usize) -> Dictionary {
    static DICTIONARIES: OnceLock<std::sync::Mutex<Vec<(usize, Dictionary)>>> = OnceLock::new();
    let mut built = DICTIONARIES.get_or_init(Default::default).lock().unwrap();
    if let Some((_, d)) = built.iter().find(|(n, _)| *n == images) {
        return d.clone();
    }
    let world = aibo_nav::world::resolve("tmaze").unwrap().world;
    let build = DictionaryBuild {
        words: 25,
        images,
        ..DictionaryBuild::default()
    };
    let (d, _) = build_dictionary(&world, Path::new("tmaze"), &build, |_, _| {}).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("d.bovw");
    d.save(&path).unwrap();
    let d = Dictionary::load(&path).unwrap();
    built.push((images, d.clone()));
    d
}

fn open_env(world: &World, dictionary: Dictionary, gpu: &Gpu) -> Env<SimBackend> {
    let assets = aibo_nav::world::resolve(&world.name).unwrap().assets;
    sim_env(world, &assets, dictionary, LoopMode::Open, 0.95, gpu).unwrap()
}

fn options(config: &str, seed: u64, max_experiments: u32, resume: bool) -> TrainOptions {
    TrainOptions {
        identity: RunIdentity {
            config: config.into(),
            seed,
            world: "tmaze".into(),
            world_hash: "test".into(),
            actions: "open".into(),
            max_experiments,
        },
        resume,
        max_iterations: MAX_ITERATIONS,
    }
}

/// One `log.csv` row's columns that the run's bookkeeping writes.
#[derive(Debug)]
struct Row {
    experiment: u32,
    step: u32,
    reward: f64,
    ret: f64,
    terminated: bool,
    truncated: bool,
}

fn rows(dir: &Path) -> Vec<Row> {
    let text = std::fs::read_to_string(dir.join("log.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(LOG_HEADER), "log.csv's header");
    lines
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            assert_eq!(c.len(), LOG_HEADER.split(',').count(), "{l}");
            Row {
                experiment: c[0].parse().unwrap(),
                step: c[1].parse().unwrap(),
                reward: c[3].parse().unwrap(),
                ret: c[4].parse().unwrap(),
                terminated: c[12] == "1",
                truncated: c[13] == "1",
            }
        })
        .collect()
}

/// Trains with a progress callback that records every report and panics at the `crash_at`-th
/// (1-based) of this call: the row of that action is written, its checkpoint is not.
fn train_crashing(
    env: &mut Env<SimBackend>,
    dir: &Path,
    options: &TrainOptions,
    crash_at: Option<usize>,
    seen: &mut Vec<Progress>,
) -> Option<Result<RunReport, TrainError>> {
    catch_unwind(AssertUnwindSafe(|| {
        train(env, dir, options, &mut |p| {
            seen.push(p);
            assert!(
                crash_at != Some(seen.len()),
                "a crash after the row is written"
            );
        })
    }))
    .ok()
}

/// Everything a finished run's files and report say agrees with itself.
fn check_adds_up(dir: &Path, report: &RunReport, seen: &[Progress], max_experiments: u32) {
    let run = &report.state;
    let rows = rows(dir);
    assert_eq!(
        std::fs::metadata(dir.join("log.csv")).unwrap().len(),
        run.log_bytes,
        "the checkpoint covers the whole log"
    );
    assert_eq!(rows.len() as u64, run.total_actions);
    assert!(run.actions.is_empty() && run.current_return == 0.0);
    assert_eq!(run.experiment as usize, run.results.len());
    assert!(run.outcome.is_some());
    assert_eq!(run.outcome, outcome_of(&run.results, max_experiments));
    // It stopped at the first experiment that ended it.
    assert_eq!(
        outcome_of(&run.results[..run.results.len() - 1], max_experiments),
        None
    );
    let mut at = 0;
    for (e, result) in run.results.iter().enumerate() {
        let n = result.actions as usize;
        assert!(n >= 1);
        let ex = &rows[at..at + n];
        let mut sum = 0.0;
        for (i, r) in ex.iter().enumerate() {
            assert_eq!((r.experiment, r.step), (e as u32, i as u32), "{r:?}");
            sum += r.reward;
            // Rewards and returns are written with 6 decimals.
            assert!(
                (r.ret - sum).abs() <= 1e-6 * (i + 2) as f64,
                "experiment {e} step {i}: return {} against the rewards' sum {sum}",
                r.ret
            );
            let last = i + 1 == n;
            assert_eq!(
                r.terminated || r.truncated,
                last,
                "only the last row ends it: {r:?}"
            );
        }
        let last = ex.last().unwrap();
        assert!(
            (result.return_value - last.ret).abs() <= 1e-6,
            "{result:?} {last:?}"
        );
        assert_eq!(result.truncated, last.truncated);
        assert_eq!(
            result.goal_reached || result.left_workspace,
            last.terminated
        );
        if !last.terminated {
            assert_eq!(n as u32, MAX_ITERATIONS, "truncated by the time limit");
        }
        at += n;
    }
    assert_eq!(at, rows.len());
    // The progress of this call: one report per action it took, the last ones the log's last.
    let tail = &rows[rows.len() - seen.len()..];
    let mut goals_before = 0;
    for (p, r) in seen.iter().zip(tail) {
        assert_eq!((p.experiment, p.step), (r.experiment, r.step + 1));
        assert!((p.reward - r.reward).abs() <= 1e-6);
        let goals_now = run.results[..=r.experiment as usize]
            .iter()
            .enumerate()
            .filter(|(e, x)| x.goal_reached && (*e < r.experiment as usize || r.terminated))
            .count();
        assert_eq!(p.goals as usize, goals_now, "{p:?}");
        assert!(p.goals >= goals_before);
        goals_before = p.goals;
    }
    assert!(report.trained);
    assert!(report.learning_s > 0.0, "the learner's time is counted");
}

#[test]
fn a_runs_files_add_up_and_a_crash_anywhere_resumes_to_the_same_run() {
    let tmp = tempfile::tempdir().unwrap();
    let world = aibo_nav::world::resolve("tmaze").unwrap().world;
    let gpu = aibo_nav::render::request_device().unwrap();
    let mut env = open_env(&world, dictionary(8), &gpu);

    // The whole run, started by `--resume` in an empty folder.
    let whole = tmp.path().join("whole");
    let mut seen = Vec::new();
    let report = train_crashing(&mut env, &whole, &options(NAC, 3, 3, true), None, &mut seen)
        .expect("no crash")
        .expect("--resume in an empty folder starts a run");
    assert_eq!(report.state.outcome, Some(RunOutcome::SpentAllTime));
    assert_eq!(report.state.results.len(), 3);
    check_adds_up(&whole, &report, &seen, 3);
    let first = report.state.results[0].actions as usize;
    assert!(first >= 6, "experiment 0 ran {first} actions");
    // Never over a run without --resume.
    match train(&mut env, &whole, &options(NAC, 3, 3, false), &mut |_| {}) {
        Err(TrainError::Refused(m)) => assert!(m.contains("already holds"), "{m}"),
        other => panic!(
            "trained over a run: {:?}",
            other.map(|r| r.state.total_actions)
        ),
    }

    // The same run crashed mid experiment 0 (action 5), at experiment 1's first action (its
    // checkpoint at the experiments' boundary, no action to replay), and two actions later.
    let crashed = tmp.path().join("crashed");
    let crashes = [5, first + 1, first + 3];
    let mut done = 0; // actions checkpointed before this call
    for (k, &at) in crashes.iter().enumerate() {
        let mut seen = Vec::new();
        let out = train_crashing(
            &mut env,
            &crashed,
            &options(NAC, 3, 3, k > 0),
            Some(at - done),
            &mut seen,
        );
        assert!(out.is_none(), "crash {k} at action {at}");
        assert_eq!(
            rows(&crashed).len(),
            at,
            "the crashing action's row is written"
        );
        done = at - 1;
    }
    let mut seen = Vec::new();
    let resumed = train_crashing(
        &mut env,
        &crashed,
        &options(NAC, 3, 3, true),
        None,
        &mut seen,
    )
    .expect("no crash")
    .expect("the resume");
    assert_eq!(seen.len(), report.state.total_actions as usize - done);
    check_adds_up(&crashed, &resumed, &seen, 3);
    assert!(
        std::fs::read(whole.join("log.csv")).unwrap()
            == std::fs::read(crashed.join("log.csv")).unwrap(),
        "log.csv differs after the crashes"
    );
    assert_eq!(
        resumed.state, report.state,
        "the run's state differs after the crashes"
    );
    // A finished run: nothing to do.
    let again = train(&mut env, &crashed, &options(NAC, 3, 3, true), &mut |_| {}).unwrap();
    assert!(!again.trained);
    assert_eq!(again.state, report.state);

    // A crash, then a resume in an environment whose states differ (another dictionary): the
    // replay of the experiment's actions does not give the checkpoint's state, refused.
    let other = tmp.path().join("other");
    assert!(
        train_crashing(
            &mut env,
            &other,
            &options(NAC, 3, 3, false),
            Some(5),
            &mut Vec::new()
        )
        .is_none()
    );
    let mut env2 = open_env(&world, dictionary(6), &gpu);
    match train(&mut env2, &other, &options(NAC, 3, 3, true), &mut |_| {}) {
        Err(TrainError::Refused(m)) => assert!(m.contains("did not reproduce"), "{m}"),
        other => panic!(
            "resumed with other states: {:?}",
            other.map(|r| r.state.total_actions)
        ),
    }

    // The goal's path: with a goal radius of 10 m every action reaches it, and three goals in a
    // row make the run `learned` after three one-action experiments.
    let mut near = world.clone();
    near.reward.goal_radius_m = 10.0;
    let mut env3 = open_env(&near, dictionary(8), &gpu);
    let goals = tmp.path().join("goals");
    let mut seen = Vec::new();
    let report = train_crashing(
        &mut env3,
        &goals,
        &options("random", 1, 5, false),
        None,
        &mut seen,
    )
    .expect("no crash")
    .expect("a run");
    assert_eq!(report.state.outcome, Some(RunOutcome::Learned));
    assert_eq!(report.state.results.len(), 3);
    assert!(
        report
            .state
            .results
            .iter()
            .all(|r| r.goal_reached && r.actions == 1)
    );
    assert_eq!(seen.iter().map(|p| p.goals).collect::<Vec<_>>(), [1, 2, 3]);
    check_adds_up(&goals, &report, &seen, 5);
}

/// The actions `learner` should take in the episode (seed, experiment) whose steps are `steps`,
/// recomputed from the states: greedy, sampled from `stream(seed ^ experiment, "evaluation")`,
/// or (`random`) uniform from the same stream.
fn expected_actions(
    env: &mut Env<SimBackend>,
    learner: &Learner,
    seed: u64,
    experiment: u32,
    states: &[Vec<f32>],
    outcomes: &[Option<aibo_nav::control::Outcome>],
    sampled: bool,
) -> Vec<usize> {
    let (s0, _) = env.reset(seed, experiment).unwrap();
    env.end_episode();
    let mut rng = stream(seed ^ u64::from(experiment), "evaluation");
    let mut acting = learner.clone();
    let mut memory = Memory::new();
    let mut state = s0;
    let mut actions = Vec::new();
    for (next, outcome) in states.iter().zip(outcomes) {
        let obs = AgentObs {
            state: &state,
            memory: memory.features(),
            truth: None,
        };
        let a = if sampled {
            let (u1, u2): (f64, f64) = (rng.random(), rng.random());
            acting.act(obs, u1, u2)
        } else if learner.has_greedy() {
            learner.greedy(obs)
        } else {
            let (u1, _): (f64, f64) = (rng.random(), rng.random());
            uniform_action(u1)
        };
        memory.after(a, *outcome, &state, next);
        actions.push(a);
        state = next.clone();
    }
    actions
}

#[test]
fn evaluation_episodes_stop_at_the_limit_and_draw_from_their_own_stream() {
    let tmp = tempfile::tempdir().unwrap();
    let world = aibo_nav::world::resolve("tmaze").unwrap().world;
    let gpu = aibo_nav::render::request_device().unwrap();
    let mut env = open_env(&world, dictionary(8), &gpu);
    // A NAC learner past its warm-up, trained briefly.
    let dir = tmp.path().join("run");
    let report = train(&mut env, &dir, &options(NAC, 2, 3, false), &mut |_| {}).unwrap();
    let nac = report.state.learner;
    let random = LearnerKind::parse("random")
        .unwrap()
        .build(env.state_len(), 2);
    // Seed 5 and experiment 1 share a bit: 5 ^ 1 = 4, 5 | 1 = 5, 5 & 1 = 1 (three streams).
    let (seed, experiment, limit) = (5, 1, 6);
    for (label, learner, sampled) in [
        ("greedy", &nac, false),
        ("sampled", &nac, true),
        ("random", &random, false),
    ] {
        let mut taken = Vec::new();
        let (steps, goal, first) = evaluate_episode(
            &mut env,
            learner,
            seed,
            experiment,
            limit,
            sampled,
            &mut |_, a| taken.push(a.index()),
        )
        .unwrap();
        assert!(!steps.is_empty() && steps.len() <= limit as usize);
        let last = steps.last().unwrap();
        assert!(last.terminated || last.truncated);
        assert!(
            steps[..steps.len() - 1]
                .iter()
                .all(|s| !s.terminated && !s.truncated)
        );
        if !last.terminated {
            assert_eq!(steps.len(), limit as usize, "the time limit");
        }
        assert_eq!(goal, last.info.goal_reached);
        assert!(first.outcome.is_none(), "the reset's info: no action yet");
        assert_eq!(taken.len(), steps.len());
        let states: Vec<Vec<f32>> = steps.iter().map(|s| s.state.clone()).collect();
        let outcomes: Vec<_> = steps.iter().map(|s| s.info.outcome).collect();
        let expected = expected_actions(
            &mut env, learner, seed, experiment, &states, &outcomes, sampled,
        );
        assert_eq!(taken, expected, "{label}");
        if !sampled && !learner.has_greedy() {
            assert!(
                taken.iter().any(|a| *a != taken[0]),
                "uniform draws vary: {taken:?}"
            );
        }
    }
}
