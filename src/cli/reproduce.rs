//! `aibo-nav reproduce [--smoke|--quick|--full] [--seed S] [--out DIR] [--world W]`: every
//! experiment of `experiments::EXPERIMENTS`, then `DIR/REPORT.md` with the thesis's chapter-4
//! tables beside ours (`experiments::chapter4::THESIS_TABLES` says which experiment answers
//! which table).
//!
//! ```text
//!   for each experiment of the registry, in order:
//!     DIR/NAME.json + DIR/NAME.md present, stamped with this size, seed and world, its files
//!     there ─▶ kept ("kept" on stderr); otherwise run ─▶ DIR/NAME.json (stamped), its files,
//!     DIR/NAME.md (its table; written last, so its presence means the run finished)
//!   DIR/figures/vanishing-point.png (Figure 3.4's overlay)
//!   DIR/REPORT.md: header (seed, commit, adapter, machine), one section per thesis table
//!     ("not available in this build" where its experiment is not in the registry), then any
//!     experiment no table names
//! ```

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use serde_json::{Value, json};

use super::experiment::run_and_write;
use crate::experiments::chapter4::{THESIS_TABLES, tables_of};
use crate::experiments::{
    EVALUATION_SEED, EXPERIMENTS, Experiment, ExperimentOptions, TUNING_SEEDS,
    disjoint_from_tuning, vanishing_point_overlay,
};
use crate::world::{self, DEFAULT_WORLD};

/// Arguments of `reproduce`.
#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("size").args(["smoke", "quick", "full"])))]
pub struct Args {
    /// Every experiment at the smallest size that still runs its code (a few pairs, one run
    /// per mode): a check of the pipeline, not results.
    #[arg(long)]
    pub smoke: bool,
    /// Every experiment's `--quick` (the default).
    #[arg(long)]
    pub quick: bool,
    /// The thesis's run counts (50 forward runs, 20 turns per angle, 80 and 125 pairs).
    #[arg(long)]
    pub full: bool,
    /// The first seed (run i of a control experiment uses seed + i). The default is disjoint
    /// from the seeds the controllers and estimators were tuned on (0–119).
    #[arg(long, default_value_t = EVALUATION_SEED)]
    pub seed: u64,
    /// Folder for REPORT.md and every experiment's files (created if missing; an interrupted
    /// run resumes there).
    #[arg(long, value_name = "DIR", default_value = "out/reproduce")]
    pub out: PathBuf,
    /// The world: a world file (RON), or a built-in world's name.
    #[arg(long, value_name = "FILE|NAME", default_value = DEFAULT_WORLD)]
    pub world: PathBuf,
}

/// The size of a reproduction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Size {
    Smoke,
    Quick,
    Full,
}

impl Size {
    fn name(self) -> &'static str {
        match self {
            Size::Smoke => "smoke",
            Size::Quick => "quick",
            Size::Full => "full",
        }
    }

    fn about(self) -> &'static str {
        match self {
            Size::Smoke => {
                "`--smoke`: every experiment at its smallest size (a few pairs, one run per mode \
                 and angle); the figures check the pipeline and are not results"
            }
            Size::Quick => {
                "`--quick`: every experiment's quick size (forward-control 10 runs per mode, \
                 turn-control 5 per angle and mode, 20–25 pairs, 25 and 50 words; learning: \
                 `robust` and `random`, 4 closed-loop runs each on the T-maze, 10 fresh \
                 episodes per run). The learning dominates: up to 8 × 2,000 actions"
            }
            Size::Full => {
                "`--full`: the thesis's run counts (forward-control 50 runs per mode, \
                 turn-control 20 per angle and mode, 80 and 125 pairs, 100 for Table 4.1, \
                 25–200 words; learning: presets 1, 2, 3, `robust` and the four baselines, 10 \
                 closed-loop runs each in both worlds, 20 fresh episodes per run: up to 160 × \
                 2,000 actions, about 32 hours of one core at 0.36 s an action)"
            }
        }
    }
}

/// What one experiment left in `DIR`.
struct Done {
    experiment: &'static Experiment,
    json: Value,
    markdown: String,
    files: Vec<String>,
    kept: bool,
    seconds: f64,
}

/// Runs `reproduce`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let size = if args.smoke {
        Size::Smoke
    } else if args.full {
        Size::Full
    } else {
        Size::Quick
    };
    let world_ref = world::resolve(&args.world)?.world_ref;
    let world_fields = world_ref.json_fields();
    let options = ExperimentOptions {
        world: args.world.clone(),
        seed: args.seed,
        quick: size != Size::Full,
        smoke: size == Size::Smoke,
        out: Some(args.out.clone()),
        ..ExperimentOptions::default()
    };
    let stamp = json!({
        "size": size.name(),
        "seed": args.seed,
        "world_sha256": world_fields.get("world_sha256").cloned().unwrap_or(Value::Null),
    });
    std::fs::create_dir_all(&args.out).with_context(|| format!("{}", args.out.display()))?;
    let gpu = crate::render::request_device()?;
    let adapter = format!(
        "{} ({:?}, driver {} {})",
        gpu.info.name, gpu.info.backend, gpu.info.driver, gpu.info.driver_info
    );
    drop(gpu);
    let started = Instant::now();
    let n = EXPERIMENTS.len();
    let mut done = Vec::with_capacity(n);
    for (i, experiment) in EXPERIMENTS.iter().enumerate() {
        let tables: Vec<String> = tables_of(experiment.name)
            .iter()
            .map(|t| format!("Table {}", t.number))
            .collect();
        let label = format!(
            "reproduce [{}/{n}] {}{}",
            i + 1,
            experiment.name,
            if tables.is_empty() {
                String::new()
            } else {
                format!(" ({})", tables.join(", "))
            }
        );
        if let Some(kept) = finished(&args.out, experiment, &stamp) {
            eprintln!("{label}: kept (finished earlier; its JSON checked)");
            done.push(kept);
            continue;
        }
        eprintln!("{label}: running ({})", size.name());
        let t0 = Instant::now();
        let mut extra = serde_json::Map::new();
        extra.insert("reproduce".into(), stamp.clone());
        let written = run_and_write(experiment, &options, &args.out, &extra)?;
        let files: Vec<String> = written
            .files
            .iter()
            .skip(1)
            .filter_map(|p| p.file_name()?.to_str().map(str::to_string))
            .collect();
        // Written last: its presence marks the experiment as finished.
        let md = format!("<!-- files: {} -->\n{}", files.join(" "), written.markdown);
        let md_path = args.out.join(format!("{}.md", experiment.name));
        std::fs::write(&md_path, md).with_context(|| format!("{}", md_path.display()))?;
        let seconds = t0.elapsed().as_secs_f64();
        eprintln!("{label}: done in {seconds:.1} s");
        done.push(Done {
            experiment,
            json: written.json,
            markdown: written.markdown,
            files,
            kept: false,
            seconds,
        });
    }
    let figures = args.out.join("figures");
    std::fs::create_dir_all(&figures)?;
    let overlay = figures.join("vanishing-point.png");
    if image::open(&overlay).is_err() {
        eprintln!("reproduce: drawing figures/vanishing-point.png");
        std::fs::write(&overlay, vanishing_point_overlay(&options)?)?;
    }
    let report = report_markdown(&ReportContext {
        size,
        options: &options,
        world: &world_fields,
        adapter: &adapter,
        done: &done,
        total_s: started.elapsed().as_secs_f64(),
    });
    let path = args.out.join("REPORT.md");
    std::fs::write(&path, report).with_context(|| format!("{}", path.display()))?;
    eprintln!(
        "reproduce: wrote {} ({} experiments, {:.1} s)",
        path.display(),
        done.len(),
        started.elapsed().as_secs_f64()
    );
    super::print_stdout(&format!("wrote {}\n", path.display()))?;
    Ok(ExitCode::SUCCESS)
}

/// The experiment's outputs in `dir` if an earlier run with the same stamp finished them: its
/// JSON parses, carries the stamp and a result, its table and every file it listed are there.
fn finished(dir: &Path, experiment: &'static Experiment, stamp: &Value) -> Option<Done> {
    let text = std::fs::read_to_string(dir.join(format!("{}.json", experiment.name))).ok()?;
    let json: Value = serde_json::from_str(&text).ok()?;
    if json.get("reproduce") != Some(stamp) {
        return None;
    }
    let has_result = [
        "ours",
        "closed_loop",
        "rows",
        "dictionaries",
        "roi",
        "configs",
    ]
    .iter()
    .any(|k| json.get(*k).is_some_and(|v| !v.is_null()));
    if !has_result {
        return None;
    }
    let md = std::fs::read_to_string(dir.join(format!("{}.md", experiment.name))).ok()?;
    let (first, markdown) = md.split_once('\n')?;
    let files: Vec<String> = first
        .strip_prefix("<!-- files:")?
        .strip_suffix("-->")?
        .split_whitespace()
        .map(str::to_string)
        .collect();
    if !files.iter().all(|f| dir.join(f).is_file()) {
        return None;
    }
    Some(Done {
        experiment,
        json,
        markdown: markdown.to_string(),
        files,
        kept: true,
        seconds: 0.0,
    })
}

struct ReportContext<'a> {
    size: Size,
    options: &'a ExperimentOptions,
    world: &'a serde_json::Map<String, Value>,
    adapter: &'a str,
    done: &'a [Done],
    total_s: f64,
}

fn report_markdown(c: &ReportContext<'_>) -> String {
    let mut s = String::from("# The thesis's chapter 4, reproduced in simulation\n\n");
    s += "Each table of the thesis's chapter 4 beside ours, measured in simulation against \
          ground truth (`aibo-nav reproduce`). The thesis measured a real Aibo ERS-7; ours is \
          the simulated one, so agreement means the method behaves as the thesis reports, not \
          that the robot does.\n\n";
    let seed = c.options.seed;
    s += &format!("- Size: {}.\n", c.size.about());
    s += &format!(
        "- Seed: {seed} (run i of a control experiment uses {seed} + i); the controllers and \
         estimators were tuned on seeds {}–{}: {}.\n",
        TUNING_SEEDS.start,
        TUNING_SEEDS.end - 1,
        if disjoint_from_tuning(seed, 120) {
            "disjoint"
        } else {
            "NOT disjoint — these figures include tuning seeds"
        }
    );
    let text = |k: &str| {
        c.world
            .get(k)
            .and_then(Value::as_str)
            .unwrap_or("–")
            .to_string()
    };
    s += &format!(
        "- World: {} (sha256 {}).\n",
        text("world"),
        text("world_sha256")
    );
    s += &format!("- Commit: {}.\n", git_commit());
    s += &format!("- Graphics adapter: {}.\n", c.adapter);
    s += &format!("- Machine: {}.\n", machine());
    s += &format!(
        "- Wall-clock: {:.1} s this run; per experiment: {}.\n\n",
        c.total_s,
        c.done
            .iter()
            .map(|d| if d.kept {
                format!("{} kept from an earlier run", d.experiment.name)
            } else {
                format!("{} {:.1} s", d.experiment.name, d.seconds)
            })
            .collect::<Vec<_>>()
            .join(", ")
    );
    s += "## Pictures\n\n";
    s += "- Figure 3.4's overlay on a robot frame walking down the stem: motion vectors \
          (green), this pair's vanishing point (red cross), the average over h (yellow cross), \
          the true heading (blue line):\n\n  ![vanishing point](figures/vanishing-point.png)\n";
    for d in c.done {
        for f in d.files.iter().filter(|f| f.ends_with(".png")) {
            let about = if f.as_str() == "forward-control.png" {
                "the ground-truth paths over the zenith view, closed loop white, open loop \
                 orange"
            } else {
                "a picture the experiment wrote"
            };
            s += &format!(
                "- `{f}` (`{}`: {about}):\n\n  ![{f}]({f})\n",
                d.experiment.name
            );
        }
    }
    s += "\n";
    for t in THESIS_TABLES {
        s += &format!("## Table {} — {}\n\n", t.number, t.title);
        s += &format!("**Thesis:** {}\n\n", t.thesis);
        let Some(d) = c.done.iter().find(|d| d.experiment.name == t.experiment) else {
            s += &format!(
                "**Ours:** not available in this build (the experiment `{}` is not in this \
                 build's registry, `experiments::EXPERIMENTS`).\n\n",
                t.experiment
            );
            continue;
        };
        let criterion = match d.json.get("criterion") {
            Some(Value::String(c)) => c.clone(),
            Some(Value::Object(fields)) => format!(
                "{} — {}",
                t.criterion,
                fields
                    .iter()
                    .map(|(k, v)| format!("`{k}` = {v}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            _ => t.criterion.to_string(),
        };
        s += &format!("**Criterion:** {criterion}\n\n");
        s += &format!(
            "**Ours** (`{}`, [{}.json]({}.json)):\n\n{}\n",
            d.experiment.name,
            d.experiment.name,
            d.experiment.name,
            d.markdown.trim_end()
        );
        s += "\n\n";
        if let Some(reading) = (t.reading)(&d.json) {
            s += &format!("**Reading:** {reading}\n\n");
        }
    }
    let others: Vec<&Done> = c
        .done
        .iter()
        .filter(|d| tables_of(d.experiment.name).is_empty())
        .collect();
    if !others.is_empty() {
        s += "## Other experiments\n\n";
        for d in others {
            s += &format!(
                "### `{}` — {}\n\n{}\n\n",
                d.experiment.name,
                d.experiment.about,
                d.markdown.trim_end()
            );
        }
    }
    s
}

/// The commit the binary was built from (recorded by `build.rs`, "+ uncommitted changes" where
/// the tracked files differed from it then), and the source tree's HEAD now where that differs
/// (a report written by an older build into a newer checkout says so); "unknown" without git.
fn git_commit() -> String {
    let built = env!("AIBO_NAV_BUILD_COMMIT");
    let dir = env!("CARGO_MANIFEST_DIR");
    let now = std::process::Command::new("git")
        .arg("-C")
        .arg(dir)
        .args(["rev-parse", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string());
    match (built.is_empty(), now) {
        (true, None) => "unknown (no git)".to_string(),
        (true, Some(now)) => format!("unknown at build time; the source tree is at {now}"),
        (false, Some(now)) if !built.starts_with(&now) => {
            format!("{built} (the build's; the source tree is now at {now})")
        }
        (false, _) => built.to_string(),
    }
}

/// The CPU, its cores, the memory and the OS, from /proc and /etc where they exist.
fn machine() -> String {
    let read = |p: &str| std::fs::read_to_string(p).unwrap_or_default();
    let cpuinfo = read("/proc/cpuinfo");
    let cpu = cpuinfo
        .lines()
        .find_map(|l| l.strip_prefix("model name")?.split_once(':').map(|x| x.1))
        .map_or("unknown CPU".to_string(), |s| s.trim().to_string());
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    let memory = read("/proc/meminfo")
        .lines()
        .find_map(|l| l.strip_prefix("MemTotal:"))
        .and_then(|v| v.split_whitespace().next()?.parse::<f64>().ok())
        .map_or("–".to_string(), |kb| {
            format!("{:.1} GiB", kb / 1_048_576.0)
        });
    let os = read("/etc/os-release")
        .lines()
        .find_map(|l| l.strip_prefix("PRETTY_NAME="))
        .map_or(std::env::consts::OS.to_string(), |s| {
            s.trim_matches('"').to_string()
        });
    format!(
        "{cpu}, {cores} cores available, {memory} memory, {os} ({})",
        std::env::consts::ARCH
    )
}
