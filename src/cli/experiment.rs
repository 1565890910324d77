//! `aibo-nav experiment NAME [--quick] [--runs N] [--seed S] [--out DIR] [--world W]
//! [--world-dictionary W2] [--dictionary-seed S]` (and, for `learning`, `--shard K/N` and
//! `--merge DIR`: `experiments::learning_shard`): one of the thesis's
//! chapter-4 experiments in simulation, with ground truth. Prints a markdown table beside the
//! thesis's figures (or, with `--json`, the JSON) and writes `DIR/NAME.json` with
//! `{"ours", "thesis", "criterion", "timing"}` (the control experiments: the layout their issue
//! fixes), with the keys of the world it ran in (`world`, `world_file`, `world_sha256`, as in
//! `summary.json`), and any further files the experiment makes (`DIR/NAME.csv`, `DIR/NAME.png`). The
//! experiments are the entries of `experiments::EXPERIMENTS`; adding one there adds it here.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, bail};
use clap::builder::PossibleValuesParser;

use crate::experiments::learning_shard::{self, Shard, run_shard};
use crate::experiments::{
    EVALUATION_SEED, EXPERIMENTS, Experiment, ExperimentOptions, TUNING_SEEDS,
    disjoint_from_tuning, find,
};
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
    /// The episode's seed (the control experiments: the first run's; run i uses seed + i).
    /// The default is disjoint from the seeds the controllers and estimators were tuned on
    /// (0–119).
    #[arg(long, default_value_t = EVALUATION_SEED)]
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
    /// learning: also play each final policy's fresh episodes (the same starts) sampled from
    /// the policy as it trained (NAC's exploration floor included; the baselines ε-greedy),
    /// reported as `fresh_sampled_success_rate` beside the greedy `fresh_success_rate`.
    #[arg(long)]
    pub fresh_sampled: bool,
    /// learning: experiments per run (default: the thesis's 20).
    #[arg(long, value_name = "N")]
    pub max_experiments: Option<u32>,
    /// learning: `closed` (the learning) or `open` (each action open loop: tests and smoke
    /// runs only, labelled so in the outputs).
    #[arg(long, default_value = "closed", value_parser = ["closed", "open"])]
    pub actions: String,
    /// learning: the learners, comma-separated, instead of the default set (NAC presets `1`,
    /// `2`, `3`, `robust`, with `PRESET:key=value` overrides, and the baselines `random`,
    /// `sarsa_lambda`, `sarsa_lambda:memory=1`, `oracle_q`), e.g. `--learners robust,sarsa_lambda`. A part with `=` and
    /// no `:` continues the learner before it, so `--learners robust:memory=1,damping=0.01,random`
    /// is two learners.
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    pub learners: Vec<String>,
    /// learning: run only slice K of N of the (learner, world, run) grid (K in 1..N; runs
    /// j with j mod N = K − 1) and write its results under DIR/shard-K-of-N/ (shard.json and
    /// the runs' folders; never a learning.json). `--merge DIR` then writes the report.
    #[arg(long, value_name = "K/N", conflicts_with = "merge")]
    pub shard: Option<Shard>,
    /// learning: merge the finished slices in DIR (DIR/shard-K-of-N/shard.json) into
    /// DIR/learning.json and DIR/learning.png, equal to the unsliced run's (timing aside);
    /// exits 1 naming the missing slices, if any. The grid comes from the slices: no other
    /// flag is taken.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["quick", "runs", "out", "world", "dictionary", "fresh_episodes", "fresh_sampled", "max_experiments", "seed", "actions", "learners"])]
    pub merge: Option<PathBuf>,
    /// Print the JSON instead of the markdown table.
    #[arg(long)]
    pub json: bool,
}

/// `--learners`' comma-separated parts as learners: a part `key=value` without a `:` is one
/// more override of the learner before it (`robust:memory=1`, `damping=0.01` →
/// `robust:memory=1,damping=0.01`).
pub fn join_overrides(parts: &[String]) -> Vec<String> {
    let mut learners: Vec<String> = Vec::new();
    for part in parts {
        match learners.last_mut() {
            Some(last) if part.contains('=') && !part.contains(':') && last.contains(':') => {
                last.push(',');
                last.push_str(part);
            }
            _ => learners.push(part.clone()),
        }
    }
    learners
}

/// Runs `experiment`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let experiment = find(&args.name).context("unknown experiment")?;
    if (args.shard.is_some() || args.merge.is_some()) && experiment.name != "learning" {
        bail!(
            "--shard and --merge slice the learning experiment only, not {}",
            experiment.name
        );
    }
    if let Some(dir) = &args.merge {
        return merge(experiment, dir, args.json);
    }
    // Resolved here too, to refuse a bad world before the run and to record which one it was.
    let first_world = args
        .world
        .first()
        .cloned()
        .unwrap_or_else(|| PathBuf::from(DEFAULT_WORLD));
    for w in &args.world {
        world::resolve(w)?;
    }
    let options = ExperimentOptions {
        world: first_world,
        seed: args.seed,
        quick: args.quick,
        smoke: false,
        runs: args.runs,
        world_dictionary: args.world_dictionary.clone(),
        dictionary_seed: args.dictionary_seed,
        worlds: args.world.clone(),
        out: Some(args.out.clone()),
        dictionary: args.dictionary.clone(),
        fresh_episodes: args.fresh_episodes,
        fresh_sampled: args.fresh_sampled,
        max_experiments: args.max_experiments,
        open_loop: args.actions == "open",
        learners: join_overrides(&args.learners),
    };
    if let Some(shard) = args.shard {
        let done = run_shard(&options, shard, &args.out)?;
        if args.json {
            super::print_stdout(&done.json_text)?;
        } else {
            super::print_stdout(&format!(
                "slice {shard}: {} of the grid's {} runs; wrote {}\n",
                done.runs,
                done.jobs_total,
                done.file.display()
            ))?;
        }
        return Ok(ExitCode::SUCCESS);
    }
    let written = run_and_write(experiment, &options, &args.out, &serde_json::Map::new())?;
    print_written(&written, args.json)
}

/// Prints what [`run_and_write`] or a merge wrote: the JSON, or the table and the files.
fn print_written(written: &Written, json: bool) -> anyhow::Result<ExitCode> {
    if json {
        super::print_stdout(&written.json_text)?;
    } else {
        let mut text = format!("{}\n", written.markdown);
        for path in &written.files {
            text += &format!("wrote {}\n", path.display());
        }
        super::print_stdout(&text)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// `--merge DIR`: the slices' report, written into DIR as an unsliced run writes it.
fn merge(experiment: &Experiment, dir: &Path, json: bool) -> anyhow::Result<ExitCode> {
    let started = Instant::now();
    let merged = learning_shard::merge(dir)?;
    let written = write_report(
        experiment,
        merged.report,
        &merged.world_fields,
        merged.seed,
        started,
        dir,
        &serde_json::Map::new(),
    )?;
    print_written(&written, json)
}

/// What [`run_and_write`] wrote.
#[derive(Debug)]
pub struct Written {
    /// The JSON (with the world's and the seed's keys, and `timing.total_s`).
    pub json: serde_json::Value,
    /// Its text as written to `DIR/NAME.json`.
    pub json_text: String,
    /// The markdown table.
    pub markdown: String,
    /// Every file written: `DIR/NAME.json` first, then the experiment's own files.
    pub files: Vec<PathBuf>,
}

/// Runs `experiment` with `options` and writes `out/NAME.json` (with the world's keys, the seed's
/// keys and `extra`) and the experiment's files into `out` (created if missing).
pub fn run_and_write(
    experiment: &Experiment,
    options: &ExperimentOptions,
    out: &Path,
    extra: &serde_json::Map<String, serde_json::Value>,
) -> anyhow::Result<Written> {
    // Resolved here too, to refuse a bad world before the run and to record which one it was.
    let world_ref = world::resolve(&options.world)?.world_ref;
    let started = Instant::now();
    let report =
        (experiment.run)(options).with_context(|| format!("experiment {}", experiment.name))?;
    write_report(
        experiment,
        report,
        &world_ref.json_fields(),
        options.seed,
        started,
        out,
        extra,
    )
}

/// Writes `report` as [`run_and_write`] does: `out/NAME.json` with the world's keys
/// (`world_fields`), the seed's keys, `extra` and `timing.total_s` since `started`, and the
/// experiment's files.
fn write_report(
    experiment: &Experiment,
    report: crate::experiments::ExperimentReport,
    world_fields: &serde_json::Map<String, serde_json::Value>,
    seed: u64,
    started: Instant,
    out: &Path,
    extra: &serde_json::Map<String, serde_json::Value>,
) -> anyhow::Result<Written> {
    let mut json = report.json;
    // The whole run, for every experiment (the experiments measure their parts).
    json["timing"]["total_s"] = serde_json::json!(started.elapsed().as_secs_f64());
    if let Some(object) = json.as_object_mut() {
        object.extend(world_fields.clone());
        object.extend(seed_fields(seed));
        object.extend(extra.clone());
    }
    std::fs::create_dir_all(out).with_context(|| format!("{}", out.display()))?;
    let mut files = Vec::new();
    // The experiment's own files first: a JSON on disk means the experiment finished.
    for (name, bytes) in &report.files {
        let path = out.join(name);
        std::fs::write(&path, bytes).with_context(|| format!("{}", path.display()))?;
        files.push(path);
    }
    let path = out.join(format!("{}.json", experiment.name));
    let json_text = format!("{}\n", serde_json::to_string_pretty(&json)?);
    std::fs::write(&path, &json_text).with_context(|| format!("{}", path.display()))?;
    files.insert(0, path);
    Ok(Written {
        json,
        json_text,
        markdown: report.markdown,
        files,
    })
}

/// The seed keys of every experiment's JSON: `seed`, `tuning_seeds` (`[first, end)`) and
/// `seeds_disjoint_from_tuning` (whether the run's seeds, up to the thesis's largest run count
/// of 120 after `seed`, avoid the tuning seeds).
pub fn seed_fields(seed: u64) -> serde_json::Map<String, serde_json::Value> {
    let mut m = serde_json::Map::new();
    m.insert("seed".into(), serde_json::json!(seed));
    m.insert(
        "tuning_seeds".into(),
        serde_json::json!([TUNING_SEEDS.start, TUNING_SEEDS.end]),
    );
    m.insert(
        "seeds_disjoint_from_tuning".into(),
        serde_json::json!(disjoint_from_tuning(seed, 120)),
    );
    m
}

#[cfg(test)]
mod tests {
    use super::join_overrides;

    #[test]
    fn a_learners_overrides_survive_the_comma_split() {
        let parts: Vec<String> = [
            "robust:memory=1",
            "damping=0.01",
            "random",
            "sarsa_lambda:memory=1",
            "1",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        assert_eq!(
            join_overrides(&parts),
            [
                "robust:memory=1,damping=0.01",
                "random",
                "sarsa_lambda:memory=1",
                "1"
            ]
        );
        // A stray override with no learner before it stays a (refused) learner of its own.
        assert_eq!(join_overrides(&["d=3".to_string()]), ["d=3"]);
    }
}
