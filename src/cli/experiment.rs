//! `aibo-nav experiment NAME [--quick] [--runs N] [--seed S] [--out DIR] [--world W]
//! [--world-dictionary W2] [--dictionary-seed S]`: one of the thesis's
//! chapter-4 experiments in simulation, with ground truth. Prints a markdown table beside the
//! thesis's figures (or, with `--json`, the JSON) and writes `DIR/NAME.json` with
//! `{"ours", "thesis", "criterion", "timing"}` (the control experiments: the layout their issue
//! fixes), with the keys of the world it ran in (`world`, `world_file`, `world_sha256`, as in
//! `summary.json`), and any further files the experiment makes (`DIR/NAME.csv`, `DIR/NAME.png`). The
//! experiments are the entries of `experiments::EXPERIMENTS`; adding one there adds it here.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use clap::builder::PossibleValuesParser;

use crate::experiments::{EXPERIMENTS, ExperimentOptions, find};
use crate::world::{self, DEFAULT_WORLD};

fn names() -> PossibleValuesParser {
    PossibleValuesParser::new(
        EXPERIMENTS
            .iter()
            .map(|e| clap::builder::PossibleValue::new(e.name).help(e.about)),
    )
}

/// Arguments of `experiment`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The experiment.
    #[arg(value_parser = names())]
    pub name: String,
    /// A short run (fewer frame pairs; forward-control: 10 runs, turn-control: 5 per angle),
    /// for tests and CI.
    #[arg(long)]
    pub quick: bool,
    /// Runs of forward-control (per mode, default 50) or turn-control (per angle and mode,
    /// default 20).
    #[arg(long, value_name = "N")]
    pub runs: Option<usize>,
    /// The episode's seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Folder for NAME.json, and the files some experiments add (NAME.csv, NAME.png; created
    /// if missing).
    #[arg(long, value_name = "DIR", default_value = "out/experiments")]
    pub out: PathBuf,
    /// The world: a world file (RON), or a built-in world's name (`aibo-nav worlds` lists them;
    /// a file of that name wins; default: tmaze). Repeatable for `learning`, which learns each
    /// (its default: tmaze and tmaze-mirrored; --quick: tmaze).
    #[arg(long, value_name = "FILE|NAME", action = clap::ArgAction::Append)]
    pub world: Vec<PathBuf>,
    /// retrieval: build the dictionaries from this world's views instead (a dictionary carried
    /// over between mazes).
    #[arg(long, value_name = "W2")]
    pub world_dictionary: Option<PathBuf>,
    /// retrieval: the dictionaries' own seed (their views and k-means++ seeding).
    #[arg(long, default_value_t = 0, value_name = "S")]
    pub dictionary_seed: u64,
    /// learning: the visual dictionary (default: each world's, cached).
    #[arg(long, value_name = "FILE")]
    pub dictionary: Option<PathBuf>,
    /// learning: fresh greedy episodes per run on evaluation seeds (default 20, --quick 10).
    #[arg(long, value_name = "N")]
    pub fresh_episodes: Option<usize>,
    /// learning: experiments per run (default: the thesis's 20).
    #[arg(long, value_name = "N")]
    pub max_experiments: Option<u32>,
    /// learning: `closed` (the learning) or `open` (each action open loop: tests and smoke
    /// runs only, labelled so in the outputs).
    #[arg(long, default_value = "closed", value_parser = ["closed", "open"])]
    pub actions: String,
    /// Print the JSON instead of the markdown table.
    #[arg(long)]
    pub json: bool,
}

/// Runs `experiment`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let experiment = find(&args.name).context("unknown experiment")?;
    // Resolved here too, to refuse a bad world before the run and to record which one it was.
    let first_world = args
        .world
        .first()
        .cloned()
        .unwrap_or_else(|| PathBuf::from(DEFAULT_WORLD));
    for w in &args.world {
        world::resolve(w)?;
    }
    let world_ref = world::resolve(&first_world)?.world_ref;
    let options = ExperimentOptions {
        world: first_world,
        seed: args.seed,
        quick: args.quick,
        runs: args.runs,
        world_dictionary: args.world_dictionary.clone(),
        dictionary_seed: args.dictionary_seed,
        worlds: args.world.clone(),
        out: Some(args.out.clone()),
        dictionary: args.dictionary.clone(),
        fresh_episodes: args.fresh_episodes,
        max_experiments: args.max_experiments,
        open_loop: args.actions == "open",
    };
    let started = Instant::now();
    let report =
        (experiment.run)(&options).with_context(|| format!("experiment {}", experiment.name))?;
    let mut json = report.json;
    // The whole run, for every experiment (the experiments measure their parts).
    json["timing"]["total_s"] = serde_json::json!(started.elapsed().as_secs_f64());
    if let Some(object) = json.as_object_mut() {
        object.extend(world_ref.json_fields());
    }
    std::fs::create_dir_all(&args.out).with_context(|| format!("{}", args.out.display()))?;
    let path = args.out.join(format!("{}.json", experiment.name));
    let text = serde_json::to_string_pretty(&json)?;
    std::fs::write(&path, format!("{text}\n")).with_context(|| format!("{}", path.display()))?;
    let mut written = format!("wrote {}\n", path.display());
    for (name, bytes) in &report.files {
        let path = args.out.join(name);
        std::fs::write(&path, bytes).with_context(|| format!("{}", path.display()))?;
        written += &format!("wrote {}\n", path.display());
    }
    if args.json {
        super::print_stdout(&format!("{text}\n"))?;
    } else {
        super::print_stdout(&format!("{}\n{written}", report.markdown))?;
    }
    Ok(ExitCode::SUCCESS)
}
