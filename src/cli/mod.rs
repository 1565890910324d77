//! The `aibo-nav` command line. One file per command; each has its `Args` and a `run`.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod act;
mod backend;
mod check_world;
mod dictionary;
mod drive;
mod episode;
mod experiment;
mod fake_aibo;
mod features;
mod gray_image;
pub mod render;
mod reproduce;
mod retrieve;
mod track;
mod train;
mod vision;
mod worlds;
mod zenith_grab;

/// aibo-nav: a deterministic simulation-first testbed for vision-based navigation and RL path
/// finding on a Sony Aibo ERS-7.
#[derive(Debug, Parser)]
#[command(name = "aibo-nav", version, about, long_about = None)]
pub struct Cli {
    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Check a world (a file or a built-in name): print a one-paragraph summary, or the error
    /// (exit 1).
    CheckWorld(check_world::Args),
    /// List the built-in worlds, or write one out (`--export NAME > my-world.ron`).
    Worlds(worlds::Args),
    /// Drive the simulated Aibo with a command script; write trajectory.csv and summary.json.
    Drive(drive::Args),
    /// The vision step on a pair of images: keypoints, matches, correspondences, and the
    /// vanishing point (forward/backward) or steering angle (turn).
    Vision(vision::Args),
    /// The SURF keypoints of an image.
    Features(features::Args),
    /// One action of the learning (FORWARD, BACKWARD, LEFT, RIGHT), closed loop by vision or
    /// open loop, from the world's start pose; writes the files of drive (with a phase column)
    /// and the outcome.
    Act(act::Args),
    /// One of the thesis's chapter-4 experiments in simulation, beside the thesis's figures.
    Experiment(experiment::Args),
    /// Every chapter-4 experiment, then DIR/REPORT.md: the thesis's tables beside ours, the
    /// pictures, the seed, commit, adapter and machine (resumes an interrupted run).
    Reproduce(reproduce::Args),
    /// Serve Tekkotsu's servers from the simulator: a fake Aibo for `--backend aibo`.
    FakeAibo(fake_aibo::Args),
    /// Record frames from the overhead camera (sim, a recording, or a V4L2 webcam) as PNGs.
    ZenithGrab(zenith_grab::Args),
    /// Render one frame of the robot camera or the zenith camera at a given pose.
    Render(render::Args),
    /// Build a Bag-of-Visual-Words dictionary from rendered views of a world (thesis §3.3).
    Dictionary(dictionary::Args),
    /// The images of a folder most similar to a query image (Bag-of-Visual-Words histograms,
    /// cosine similarity; thesis Table 4.7).
    Retrieve(retrieve::Args),
    /// Train the learner in the simulated T-maze (or on the real robot): NAC or a baseline, up
    /// to 20 experiments of up to 100 actions, a checkpoint after every action (`--resume`).
    Train(train::Args),
    /// One experiment of the learning's environment: replay a trained policy or a list of
    /// actions.
    Episode(episode::Args),
    /// Track the robot and the goal in an overhead image, or in a stream of them (the zenith
    /// tracker of the reward).
    Track(track::Args),
}

/// Parses the command line, runs the command, reports an error once.
pub fn main() -> ExitCode {
    ExitCode::from(main_from(std::env::args_os()))
}

/// [`main`] on the arguments `args` (the program's name first), returning the exit status (0
/// success, 1 an error reported on stderr, 2 a usage error; `--help` and `--version` print and
/// return 0) instead of exiting: the `aibo-nav` command of the Python package runs it in the
/// interpreter's process.
pub fn main_from<I, T>(args: I) -> u8
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            // Help and version go to stdout with status 0, usage errors to stderr with 2.
            let _ = e.print();
            return u8::try_from(e.exit_code()).unwrap_or(2);
        }
    };
    let result = match cli.command {
        Command::CheckWorld(args) => check_world::run(args),
        Command::Worlds(args) => worlds::run(args),
        Command::Drive(args) => drive::run(args),
        Command::Vision(args) => vision::run(args),
        Command::Features(args) => features::run(args),
        Command::Act(args) => act::run(args),
        Command::Experiment(args) => experiment::run(args),
        Command::Reproduce(args) => reproduce::run(args),
        Command::FakeAibo(args) => fake_aibo::run(args),
        Command::ZenithGrab(args) => zenith_grab::run(args),
        Command::Render(args) => render::run(args),
        Command::Dictionary(args) => dictionary::run(args),
        Command::Retrieve(args) => retrieve::run(args),
        Command::Track(args) => track::run(args),
        Command::Train(args) => train::run(args),
        Command::Episode(args) => episode::run(args),
    };
    match result {
        Ok(code) if code == ExitCode::SUCCESS => 0,
        Ok(_) => 1,
        Err(err) => {
            eprintln!("error: {err:#}");
            1
        }
    }
}

/// Writes a command's output to stdout; a closed pipe (`aibo-nav … | head`) is not an error.
fn print_stdout(text: &str) -> std::io::Result<()> {
    use std::io::Write;
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => other,
    }
}

/// The lines `drive --frames` and `act --frames` print about the frames they wrote (nothing
/// without `--frames`).
fn frames_written_text(frames: Option<&crate::sim_robot::FramesWritten>) -> String {
    frames
        .map(|f| {
            format!(
                "wrote {} robot and {} zenith frames to {}\nwrote {} ({} frames at 10 fps)\n",
                f.frames,
                f.frames,
                f.frames_dir.display(),
                f.gif.display(),
                f.gif_frames
            )
        })
        .unwrap_or_default()
}
