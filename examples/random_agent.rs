//! A random agent on the learning's environment: the API that NAC, the baselines and any user's
//! agent share. `cargo run --release --example random_agent`
use aibo_nav::{
    control::{Action, LoopMode},
    experiments::{learning_env::sim_env, resolve_dictionary},
    world,
};
use rand::{Rng, SeedableRng};

fn main() -> anyhow::Result<()> {
    let w = world::resolve("tmaze")?;
    let (dictionary, _) = resolve_dictionary(&w.world, "tmaze".as_ref(), None)?;
    let mut env = sim_env(
        &w.world,
        &w.assets,
        dictionary,
        LoopMode::Closed,
        0.95,
        &aibo_nav::render::request_device()?,
    )?;
    let (mut rng, (_state, _info)) = (rand_chacha::ChaCha8Rng::seed_from_u64(0), env.reset(0, 0)?);
    for t in 0..100 {
        let step = env.step(Action::from_index(rng.random_range(0..4)).expect("0..4"))?;
        println!(
            "{t}: reward {:+.3} {} {:?}",
            step.reward,
            step.info.track.status.as_str(),
            step.info.outcome
        );
        if step.terminated || step.truncated {
            break;
        }
    }
    Ok(())
}
