//! `aibo-nav drive`: drive the simulated Aibo with a command script, headless, and record
//! `trajectory.csv` and `summary.json`.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;

use super::backend::{BackendArgs, Cameras, DrivenRobot};
use crate::recording::{Script, SummaryInputs};
use crate::world::{self, DEFAULT_WORLD};

/// Arguments of `drive`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The world: a world file (RON), or a built-in world's name (`aibo-nav worlds` lists them;
    /// a file of that name wins).
    #[arg(long, value_name = "FILE|NAME", default_value = DEFAULT_WORLD)]
    pub world: PathBuf,
    /// The episode's seed: start-pose perturbation, walk errors and sensor noise.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Turn every random bias and noise source off (the gait's head motion stays).
    #[arg(long)]
    pub no_noise: bool,
    /// The command script, e.g. "walk 1,0,0 for 6s; walk 0,0,0.5 for 1.5s; head pan=30; wait 1s".
    /// Commands: `walk F,S,R [for D]` (normalised [-1, 1]), `head [pan=P] [tilt=T] [nod=N]`
    /// (degrees), `wait D`; D is a number with `s` or `ms`; commands separated by `;`.
    #[arg(long = "cmd", value_name = "SCRIPT")]
    pub script: String,
    /// Folder for trajectory.csv and summary.json (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Also render every frame: DIR/frames/robot_00000.png (robot camera, linear grey),
    /// DIR/frames/zenith_00000.png (zenith camera, sRGB), … (frame k = row k of
    /// trajectory.csv), and DIR/zenith.gif (the zenith view at 10 fps with the path drawn).
    #[arg(long)]
    pub frames: bool,
    /// Print summary.json instead of a short human summary.
    #[arg(long)]
    pub json: bool,
    /// Which robot to drive (`--backend sim|aibo --addr HOST [--port-offset N]`).
    #[command(flatten)]
    pub backend: BackendArgs,
}

/// Runs `drive`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let script = Script::parse(&args.script).context("--cmd")?;
    let resolved = world::resolve(&args.world)?;
    let world = if args.no_noise {
        resolved.world.clone().without_noise()
    } else {
        resolved.world.clone()
    };
    let mut robot = DrivenRobot::open(
        &args.backend,
        &world,
        &resolved.assets,
        args.seed,
        if args.frames {
            Cameras::Recorded
        } else {
            Cameras::Off
        },
    )?;
    let inputs = SummaryInputs {
        seed: args.seed,
        world: resolved.world_ref.clone(),
        noise: !args.no_noise,
        backend: args.backend.backend.name().to_string(),
        script: args.script.clone(),
    };
    let started = Instant::now();
    let (summary, files, frames) = robot.record(&mut script.player(), &args.out, inputs)?;
    robot.shutdown();
    let text = if args.json {
        summary.to_json()
    } else {
        let pose = summary
            .final_pose
            .map(|p| p.to_string())
            .unwrap_or_else(|| "unknown".to_string());
        format!(
            "drove {} frames ({:.2} s simulated, {:.2} s wall clock) in \"{}\" with seed {}{}: \
             final pose {pose}, {} collision{}, path {:.2} m.\nwrote {}\nwrote {}\n",
            summary.frames,
            summary.sim_time_s,
            started.elapsed().as_secs_f64(),
            summary.world.name,
            summary.seed,
            if summary.noise { "" } else { " (no noise)" },
            summary.collisions,
            if summary.collisions == 1 { "" } else { "s" },
            summary.path_length_m,
            files.trajectory.display(),
            files.summary.display(),
        ) + &super::frames_written_text(frames.as_ref())
    };
    super::print_stdout(&text)?;
    Ok(ExitCode::SUCCESS)
}
