//! `--backend sim|aibo --addr HOST [--port-offset N]`: which robot a command drives. Shared by
//! every command that drives a robot.
//!
//! With `aibo` the very same stack drives a real ERS-7 running stock Tekkotsu, or `aibo-nav
//! fake-aibo`, over TCP. Lockstep is used when the robot offers it: only `fake-aibo --lockstep`
//! does; a real Aibo runs free and its trajectory's pose columns stay empty. A command builds its
//! `SimRobot` itself (it may attach a renderer or a frame recorder) and calls [`open_aibo`] for
//! the other backend.

use crate::aibo_robot::{AiboConfig, AiboRobot};

/// The kinds of robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Backend {
    /// The simulator, in process.
    Sim,
    /// An Aibo over Tekkotsu's TCP servers: a real ERS-7 or `aibo-nav fake-aibo`.
    Aibo,
}

impl Backend {
    /// The name written to summaries.
    pub fn name(self) -> &'static str {
        match self {
            Backend::Sim => "sim",
            Backend::Aibo => "aibo",
        }
    }
}

/// The backend options of a command.
#[derive(Debug, Clone, clap::Args)]
pub struct BackendArgs {
    /// The robot to drive: `sim` (in process) or `aibo` (a real ERS-7 running stock Tekkotsu, or
    /// `aibo-nav fake-aibo`).
    #[arg(long, value_enum, default_value_t = Backend::Sim)]
    pub backend: Backend,
    /// The robot's host name or address (required with `--backend aibo`; there is no default).
    #[arg(long, value_name = "HOST", required_if_eq("backend", "aibo"))]
    pub addr: Option<String>,
    /// Added to every Tekkotsu port (with `--backend aibo`; to reach one of several fake robots).
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub port_offset: u16,
}

/// Connects to the Aibo at `--addr` (lockstep if it offers it).
pub fn open_aibo(args: &BackendArgs) -> anyhow::Result<AiboRobot> {
    let host = args
        .addr
        .clone()
        .ok_or_else(|| anyhow::anyhow!("--backend aibo needs --addr HOST"))?;
    let mut config = AiboConfig::new(host.clone());
    config.port_offset = args.port_offset;
    config.lockstep = None;
    AiboRobot::connect(&config).map_err(|e| anyhow::anyhow!("aibo at {host}: {e}"))
}
