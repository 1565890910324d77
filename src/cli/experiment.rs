//! `aibo-nav experiment NAME`: the thesis's chapter-4 experiments in simulation, with ground
//! truth. One subcommand per experiment (one file each in `src/experiments/`); each prints a
//! markdown table beside the thesis's figures (or, with `--json`, its JSON) and writes
//! `DIR/NAME.json` and `DIR/NAME.csv`. A progress bar goes to stderr.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Subcommand;
use indicatif::{ProgressBar, ProgressStyle};

use crate::experiments::{forward_control, turn_control};
use crate::world::DEFAULT_WORLD;

/// Arguments of `experiment`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The experiment.
    #[command(subcommand)]
    pub experiment: Experiment,
}

/// The experiments.
#[derive(Debug, Subcommand)]
pub enum Experiment {
    /// Table 4.3: FORWARD 1.5 m down the T-maze's stem from perturbed start poses, closed loop
    /// (vanishing point) and open loop; also DIR/forward-control.png, the paths over the
    /// zenith view (closed loop white, open loop orange).
    ForwardControl(RunArgs),
    /// Table 4.5: turns of −90, −45, −20, 20, 45, 90° at the start pose, closed loop (head
    /// leads, body follows) and open loop.
    TurnControl(RunArgs),
}

/// The arguments every control experiment takes.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Runs per mode (forward-control: default 50) or per angle and mode (turn-control:
    /// default 20).
    #[arg(long, value_name = "N")]
    pub runs: Option<usize>,
    /// Fewer runs: 10 forward, 5 per angle (unless --runs says otherwise).
    #[arg(long)]
    pub quick: bool,
    /// Seed of the first run; run i uses seed + i.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Folder for NAME.json, NAME.csv (and forward-control.png).
    #[arg(long, value_name = "DIR", default_value = "out/experiments")]
    pub out: PathBuf,
    /// Print the JSON instead of the markdown table.
    #[arg(long)]
    pub json: bool,
}

/// A progress bar on stderr (hidden when stderr is not a terminal).
fn progress_bar(name: &str) -> impl FnMut(usize, usize) {
    let bar = ProgressBar::new(0);
    if let Ok(style) =
        ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} runs, {elapsed} (eta {eta})")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix(name.to_string());
    move |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
        if done == total {
            bar.finish_and_clear();
        }
    }
}

/// Runs `experiment`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let gpu = crate::render::request_device()?;
    let text = match args.experiment {
        Experiment::ForwardControl(a) => {
            let config = forward_control::Config {
                world_file: PathBuf::from(DEFAULT_WORLD),
                runs: a.runs.unwrap_or(if a.quick { 10 } else { 50 }),
                seed: a.seed,
                params: None,
            };
            let result = forward_control::run(&config, &gpu, progress_bar(forward_control::NAME))?;
            let files = result.write(&a.out)?;
            if a.json {
                serde_json::to_string_pretty(&result.report)? + "\n"
            } else {
                format!(
                    "{}\nwrote {}\nwrote {}\nwrote {}\n",
                    result.markdown(),
                    files.json.display(),
                    files.csv.display(),
                    files.png.display()
                )
            }
        }
        Experiment::TurnControl(a) => {
            let config = turn_control::Config {
                world_file: PathBuf::from(DEFAULT_WORLD),
                runs: a.runs.unwrap_or(if a.quick { 5 } else { 20 }),
                seed: a.seed,
                params: None,
            };
            let result = turn_control::run(&config, &gpu, progress_bar(turn_control::NAME))?;
            let files = result.write(&a.out)?;
            if a.json {
                serde_json::to_string_pretty(&result.report)? + "\n"
            } else {
                format!(
                    "{}\nwrote {}\nwrote {}\n",
                    result.markdown(),
                    files.json.display(),
                    files.csv.display()
                )
            }
        }
    };
    super::print_stdout(&text)?;
    Ok(ExitCode::SUCCESS)
}
