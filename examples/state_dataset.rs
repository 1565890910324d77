//! Diagnostics: collect (state, ground truth, action, reward) rows from exploratory episodes
//! in open loop, as CSV on stdout, for offline analysis of the state's adequacy.
//! `cargo run --release --example state_dataset -- WORLD EPISODES SEED > rows.csv`
use aibo_nav::{
    control::{Action, LoopMode},
    experiments::{learning_env::sim_env, resolve_dictionary},
    world,
};
use rand::{Rng, SeedableRng};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("tmaze", String::as_str);
    let episodes: u32 = args.get(2).map_or(Ok(40), |s| s.parse())?;
    let seed: u64 = args.get(3).map_or(Ok(0), |s| s.parse())?;
    let w = world::resolve(name)?;
    let (dictionary, _) = resolve_dictionary(&w.world, name.as_ref(), None)?;
    let gpu = aibo_nav::render::request_device()?;
    let mut env = sim_env(&w.world, &w.assets, dictionary, LoopMode::Open, 0.95, &gpu)?;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    for e in 0..episodes {
        let (mut state, mut info) = env.reset(seed, e)?;
        let pf = [0.25, 0.45, 0.6][e as usize % 3];
        for t in 0..100 {
            let a = if rng.random::<f64>() < pf {
                0
            } else {
                rng.random_range(1..4)
            };
            let step = env.step(Action::from_index(a).expect("0..4"))?;
            let g0 = info.ground_truth.expect("sim");
            let g1 = step.info.ground_truth.expect("sim");
            let s: Vec<String> = state.iter().map(|v| format!("{v:.5}")).collect();
            println!(
                "{e},{t},{a},{:.5},{},{},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:?},{}",
                step.reward,
                u8::from(step.terminated),
                u8::from(step.info.goal_reached),
                g0.x_m,
                g0.y_m,
                g0.yaw_rad,
                g1.x_m,
                g1.y_m,
                g1.yaw_rad,
                step.info.outcome,
                s.join(",")
            );
            state = step.state.clone();
            info = step.info;
            if step.terminated || step.truncated {
                break;
            }
        }
        eprintln!("episode {e} done");
    }
    Ok(())
}
