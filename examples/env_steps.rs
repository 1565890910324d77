//! Steps per second of one learning environment in Rust: the loop `tools/bench_python_env.py`
//! runs from Python, for the binding's cost. `cargo run --release --example env_steps --
//! [open|closed] [STEPS]` (default: open, 200).
use std::time::Instant;

use aibo_nav::{
    control::{Action, LoopMode},
    experiments::{learning_env::sim_env, resolve_dictionary},
    rl::{MAX_ITERATIONS, TimeLimit},
    world,
};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mode = match args.first().map(String::as_str) {
        None | Some("open") => LoopMode::Open,
        Some("closed") => LoopMode::Closed,
        Some(other) => anyhow::bail!("{other}: expected open or closed"),
    };
    let steps: usize = args.get(1).map_or(Ok(200), |s| s.parse())?;
    let w = world::resolve("tmaze")?;
    let (dictionary, _) = resolve_dictionary(&w.world, "tmaze".as_ref(), None)?;
    let gpu = aibo_nav::render::request_device()?;
    let mut env = sim_env(&w.world, &w.assets, dictionary, mode, 0.95, &gpu)?;
    env.reset(0, 0)?;
    // Gymnasium's TimeLimit, as the Python registration applies it.
    let mut limit = TimeLimit::new(MAX_ITERATIONS);
    // LEFT, RIGHT, FORWARD, BACKWARD: the robot stays near the start, the episode goes on.
    let cycle = [2, 3, 0, 1];
    let (mut stepping_s, mut experiment) = (0.0, 0);
    for k in 0..steps {
        let started = Instant::now();
        let mut step = env.step(Action::from_index(cycle[k % 4]).expect("0..4"))?;
        limit.apply(&mut step);
        stepping_s += started.elapsed().as_secs_f64();
        if step.terminated || step.truncated {
            experiment += 1;
            env.reset(0, experiment)?;
            limit.reset();
        }
    }
    println!(
        "rust: {steps} {} steps in {stepping_s:.2} s: {:.1} steps/s ({} resets)",
        aibo_nav::rl::mode_name(mode),
        steps as f64 / stepping_s,
        experiment
    );
    Ok(())
}
