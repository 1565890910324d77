//! `aibo-nav zenith-grab --zenith SRC --frames N --out DIR`: record frames from the overhead
//! camera (or the simulator's view of it, or a recording) as PNGs.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;

use crate::world::{self, DEFAULT_WORLD};
use crate::zenith::{DirSource, SimZenith, ZenithError, ZenithSource, ZenithSpec, grab_frames};

/// Arguments of `zenith-grab`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The source: `sim` (the simulator's renderer), `dir:PATH` (recorded frames, replayed in
    /// name order), or `v4l2:/dev/videoN` (a webcam; needs a build with `--features v4l2`).
    #[arg(long, value_name = "SRC")]
    pub zenith: ZenithSpec,
    /// Frames to record.
    #[arg(long)]
    pub frames: u32,
    /// Folder for zenith_000000.png, … (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The world: a world file (RON), or a built-in world's name (`aibo-nav worlds` lists them;
    /// a file of that name wins).
    #[arg(long, value_name = "FILE|NAME", default_value = DEFAULT_WORLD)]
    pub world: PathBuf,
    /// The seed (`sim` source only).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Opens the source a `--zenith` value names.
pub fn open_source(
    spec: &ZenithSpec,
    world: &std::path::Path,
    seed: u64,
) -> Result<Box<dyn ZenithSource>, ZenithError> {
    match spec {
        ZenithSpec::Dir(path) => Ok(Box::new(DirSource::open(path)?)),
        ZenithSpec::Sim => {
            let resolved = world::resolve(world)?;
            Ok(Box::new(SimZenith::open(
                &resolved.world,
                &resolved.assets,
                seed,
            )?))
        }
        ZenithSpec::Fake => Err(ZenithError::Unavailable(
            "--zenith fake: is the lockstep fake robot's view over the robot's own link: it works with --backend aibo against fake-aibo --lockstep, not as a source of its own"
                .into(),
        )),
        #[cfg(feature = "v4l2")]
        ZenithSpec::V4l2(device) => Ok(Box::new(crate::zenith::V4l2Source::open(device)?)),
        #[cfg(not(feature = "v4l2"))]
        ZenithSpec::V4l2(_) => Err(ZenithError::Unavailable(
            "this build has no V4L2 capture: rebuild with `cargo build --features v4l2` (its bindings need libclang)"
                .into(),
        )),
    }
}

/// Runs `zenith-grab`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut source = open_source(&args.zenith, &args.world, args.seed)?;
    let report = grab_frames(source.as_mut(), args.frames, &args.out)
        .with_context(|| format!("recording from {}", args.zenith))?;
    let text = if args.json {
        format!("{}\n", serde_json::to_string_pretty(&report)?)
    } else {
        format!(
            "wrote {} frame{} ({}×{}) from {} to {}\n",
            report.frames(),
            if report.frames() == 1 { "" } else { "s" },
            report.width,
            report.height,
            report.source,
            report.out_dir
        )
    };
    super::print_stdout(&text)?;
    Ok(ExitCode::SUCCESS)
}
