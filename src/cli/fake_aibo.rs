//! `aibo-nav fake-aibo`: serve the robot side of Tekkotsu's servers from the simulator, so that
//! `--backend aibo` runs against it as against a real ERS-7 (see `hw-bridge/PROTOCOL.md`).

use std::net::IpAddr;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use hw_bridge::Ports;
use hw_bridge::robot_side::TekkotsuVersion;

use crate::fake_aibo::{FakeAiboOptions, start_fake_aibo};
use crate::world::{self, DEFAULT_WORLD};

/// Which Tekkotsu menu the fake Controller shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MenuVersion {
    /// Tekkotsu 4.0 labels ("Walk Remote Control", …).
    Tekkotsu4,
    /// Tekkotsu 5.x labels ("WalkController", …).
    Tekkotsu5,
}

/// Arguments of `fake-aibo`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The world: a world file (RON), or a built-in world's name (`aibo-nav worlds` lists them;
    /// a file of that name wins).
    #[arg(long, value_name = "FILE|NAME", default_value = DEFAULT_WORLD)]
    pub world: PathBuf,
    /// The episode's seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Turn every random bias and noise source off (as `drive --no-noise`).
    #[arg(long)]
    pub no_noise: bool,
    /// Address to listen on (default: loopback only).
    #[arg(long, value_name = "ADDR", default_value = "127.0.0.1")]
    pub listen: IpAddr,
    /// Added to every port (10011, 10020, 10031, 10050, 10052, 10053 and lockstep 10090), so
    /// several fake robots can share a host.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub port_offset: u16,
    /// Step one camera frame per client request (the lockstep extension) instead of running in
    /// real time; frames are sent as linear luminance and the ground truth goes with each step.
    #[arg(long)]
    pub lockstep: bool,
    /// The Controller's menu names.
    #[arg(long, value_enum, default_value_t = MenuVersion::Tekkotsu5)]
    pub menu: MenuVersion,
    /// Do not render the robot camera (physics only: no camera frames in lockstep, black ones in
    /// real time). By default the camera is rendered (on a GPU, or on the CPU with lavapipe).
    #[arg(long)]
    pub no_render: bool,
}

/// Runs `fake-aibo` until it is killed or the simulation fails.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let resolved = world::resolve(&args.world)?;
    let world = if args.no_noise {
        resolved.world.clone().without_noise()
    } else {
        resolved.world.clone()
    };
    let options = FakeAiboOptions {
        listen: args.listen,
        port_offset: args.port_offset,
        lockstep: args.lockstep,
        version: match args.menu {
            MenuVersion::Tekkotsu4 => TekkotsuVersion::Tekkotsu4,
            MenuVersion::Tekkotsu5 => TekkotsuVersion::Tekkotsu5,
        },
        render: !args.no_render,
    };
    let fake = start_fake_aibo(&world, &resolved.assets, args.seed, &options)?;
    let ports = Ports::default().with_offset(args.port_offset)?;
    let list: Vec<String> = ports
        .named()
        .iter()
        .filter(|(name, _)| args.lockstep || *name != "lockstep")
        .map(|(name, port)| format!("{name} {port}"))
        .collect();
    super::print_stdout(&format!(
        "fake-aibo: {}, seed {}{}, {}{}; listening on {}: {}\n",
        resolved.world_ref,
        args.seed,
        if args.no_noise { " (no noise)" } else { "" },
        if args.lockstep {
            "lockstep"
        } else {
            "real time"
        },
        if args.no_render {
            ", no camera rendering"
        } else {
            ""
        },
        args.listen,
        list.join(", ")
    ))?;
    while fake.is_running() {
        for event in fake.take_events() {
            eprintln!("fake-aibo: {event}");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    for event in fake.take_events() {
        eprintln!("fake-aibo: {event}");
    }
    fake.wait()?;
    Ok(ExitCode::SUCCESS)
}
