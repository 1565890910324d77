//! Diagnostics: the words of every state's frame with their image positions, from exploratory
//! episodes in open loop (the episodes of `state_dataset`), as CSV on stdout, to study offline
//! which layouts of the Bag-of-Words state tell places apart (the perceptual aliasing of the
//! learning's state; README, "The learning").
//! `cargo run --release --example state_words -- WORLD EPISODES SEED > words.csv`
//!
//! Row: `episode,step,true_x_m,true_y_m,true_yaw_rad,ir_near,ir_far,ir_chest,words` with
//! `words` a `;`-list of `word:u:v` (pixels; unassigned features left out).
use aibo_nav::{
    bovw::{StateEncoder, assign_words},
    control::{Action, LoopMode},
    experiments::{action_params_for_world, learning_env::sim_env, resolve_dictionary},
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
    let surf = action_params_for_world(&w.world).vision.surf;
    let mut encoder = StateEncoder::new(dictionary.clone(), surf)?;
    let gpu = aibo_nav::render::request_device()?;
    let mut env = sim_env(&w.world, &w.assets, dictionary, LoopMode::Open, 0.95, &gpu)?;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    for e in 0..episodes {
        let (_, mut info) = env.reset(seed, e)?;
        let pf = [0.25, 0.45, 0.6][e as usize % 3];
        for t in 0..100 {
            let obs = env.last_observation().expect("observed").clone();
            let features = encoder.features(&obs);
            let words = assign_words(encoder.dictionary(), &features.descriptors);
            let list: Vec<String> = words
                .iter()
                .zip(&features.keypoints)
                .filter_map(|(w, k)| w.map(|w| format!("{w}:{:.1}:{:.1}", k.x, k.y)))
                .collect();
            let g = info.ground_truth.expect("sim");
            let ir = encoder.ir_ranges().unit(&obs.ir);
            println!(
                "{e},{t},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{}",
                g.x_m,
                g.y_m,
                g.yaw_rad,
                ir[0],
                ir[1],
                ir[2],
                list.join(";")
            );
            let a = if rng.random::<f64>() < pf {
                0
            } else {
                rng.random_range(1..4)
            };
            let step = env.step(Action::from_index(a).expect("0..4"))?;
            info = step.info;
            if step.terminated || step.truncated {
                break;
            }
        }
        eprintln!("episode {e} done");
    }
    Ok(())
}
