//! `--backend sim|aibo --addr HOST [--port-offset N]`: which robot a command drives. Shared by
//! every command that drives a robot.
//!
//! With `aibo` the very same stack drives a real ERS-7 running stock Tekkotsu, or `aibo-nav
//! fake-aibo`, over TCP. Lockstep is used when the robot offers it: only `fake-aibo --lockstep`
//! does; a real Aibo runs free and its trajectory's pose columns stay empty. [`DrivenRobot`] opens
//! either and records a drive on it (`--frames` through a frame recorder, simulator only).

use std::path::Path;

use anyhow::Context;

use crate::aibo_robot::{AiboConfig, AiboRobot};
use crate::experiments::aibo_env::{AiboBackend, AiboZenith, OperatorInput};
use crate::recording::{CommandSource, DriveLimits, RecordedFiles, Summary, SummaryInputs};
use crate::sim::Simulator;
use crate::sim_robot::{FrameRecorder, FramesWritten, SimRobot};
use crate::world::{Assets, World};
use crate::zenith::ZenithSpec;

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
    config.mode = crate::aibo_robot::LinkMode::Auto;
    AiboRobot::connect(&config).map_err(|e| anyhow::anyhow!("aibo at {host}: {e}"))
}

/// What a driving command needs of the simulator's cameras.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cameras {
    /// Nothing rendered (an open-loop drive).
    Off,
    /// The robot camera rendered into every observation (closed-loop vision).
    Rendered,
    /// Rendered, and every frame written as `--frames` does (the simulator only).
    Recorded,
}

/// The robot a driving command (`drive`, `act`) runs.
pub enum DrivenRobot {
    /// The simulator, in process; `recorded`: `--frames`.
    Sim {
        /// The robot (with a renderer unless the cameras are off).
        robot: Box<SimRobot>,
        /// Every frame also written (`Cameras::Recorded`).
        recorded: bool,
    },
    /// An Aibo over Tekkotsu's servers.
    Aibo(Box<AiboRobot>),
}

impl DrivenRobot {
    /// Opens the robot `args` names. For the simulator: `world` (texture files read from
    /// `assets`, [`crate::world::ResolvedWorld::assets`]) seeded with `seed`, with the `cameras`
    /// the command needs; an Aibo has its own camera, and `Cameras::Recorded` (`--frames`) is
    /// refused for it.
    pub fn open(
        args: &BackendArgs,
        world: &World,
        assets: &Assets,
        seed: u64,
        cameras: Cameras,
    ) -> anyhow::Result<DrivenRobot> {
        match args.backend {
            Backend::Aibo if cameras == Cameras::Recorded => {
                anyhow::bail!("--frames renders the simulator's cameras: it needs --backend sim")
            }
            Backend::Aibo => Ok(DrivenRobot::Aibo(Box::new(open_aibo(args)?))),
            Backend::Sim => {
                let in_world = || format!("world \"{}\"", world.name);
                let robot = if cameras == Cameras::Off {
                    SimRobot::new(Simulator::new(world, seed).with_context(in_world)?)
                } else {
                    SimRobot::rendering(world, assets, seed).with_context(in_world)?
                };
                Ok(DrivenRobot::Sim {
                    robot: Box::new(robot),
                    recorded: cameras == Cameras::Recorded,
                })
            }
        }
    }

    /// Fits the world's robot camera (the intrinsics the vision uses) to the frames the robot
    /// sends: an Aibo's first frame is checked against `world.robot_camera`; of another size
    /// with the same aspect ratio (another of Tekkotsu's layers), fx, fy, cx, cy are scaled to it
    /// with one warning; of another aspect ratio (Tekkotsu's host simulator sends 160×120) it is
    /// an error naming both sizes. Every later frame must have that size. The simulator renders
    /// the world's camera: nothing to do.
    pub fn fit_camera(&mut self, world: &mut World) -> anyhow::Result<()> {
        let DrivenRobot::Aibo(aibo) = self else {
            return Ok(());
        };
        fit_aibo_camera(aibo, world)
    }

    /// Records a drive from `source` into `out` (`record_drive`), with `--frames` also every
    /// frame through a [`FrameRecorder`].
    pub fn record<S: CommandSource + ?Sized>(
        &mut self,
        source: &mut S,
        out: &Path,
        inputs: SummaryInputs,
    ) -> anyhow::Result<(Summary, RecordedFiles, Option<FramesWritten>)> {
        let limits = DriveLimits::default();
        Ok(match self {
            DrivenRobot::Sim {
                robot,
                recorded: true,
            } => {
                let mut recorder = FrameRecorder::new(robot.as_mut(), out)?;
                let (summary, files) =
                    crate::recording::record_drive(&mut recorder, source, out, inputs, limits)?;
                (summary, files, Some(recorder.finish()?))
            }
            DrivenRobot::Sim { robot, .. } => {
                let (summary, files) =
                    crate::recording::record_drive(robot.as_mut(), source, out, inputs, limits)?;
                (summary, files, None)
            }
            DrivenRobot::Aibo(robot) => {
                let (summary, files) =
                    crate::recording::record_drive(robot.as_mut(), source, out, inputs, limits)?;
                (summary, files, None)
            }
        })
    }

    /// Ends the run: an Aibo is stopped and its connections closed.
    pub fn shutdown(self) {
        if let DrivenRobot::Aibo(aibo) = self {
            aibo.shutdown();
        }
    }
}

/// [`DrivenRobot::fit_camera`] for an Aibo on its own (the learning's robot backend): the world's
/// robot camera fitted to the size of the frames `aibo` sends.
pub fn fit_aibo_camera(aibo: &mut AiboRobot, world: &mut World) -> anyhow::Result<()> {
    let Some((w, h)) = aibo.first_frame_size()? else {
        return Ok(());
    };
    let camera = &world.robot_camera;
    let fitted = camera.scaled_to(w, h)?;
    if fitted != *camera {
        eprintln!(
            "warning: the robot's camera sends {w}×{h} frames, the world's robot camera is \
             {}×{} (the same aspect ratio): its intrinsics are scaled by {} to fx {:.1}, \
             fy {:.1}, cx {:.1}, cy {:.1} px",
            camera.width,
            camera.height,
            f64::from(w) / f64::from(camera.width),
            fitted.fx,
            fitted.fy,
            fitted.cx,
            fitted.cy
        );
        world.robot_camera = fitted;
    }
    aibo.expect_frame_size(w, h);
    Ok(())
}

/// The learning's robot backend for `train` / `episode --backend aibo`: the Aibo at `--addr`
/// (lockstep if it offers it), the world's robot camera fitted to its frames, and the overhead
/// camera `zenith` (`fake:` the lockstep fake robot's view over its link; `dir:`, `v4l2:` the
/// lab's camera; `sim` is refused: it renders the start pose, not the live robot).
pub fn open_aibo_backend(
    args: &BackendArgs,
    zenith: Option<&ZenithSpec>,
    world: &mut World,
    world_path: &Path,
) -> anyhow::Result<AiboBackend> {
    let Some(zenith) = zenith else {
        anyhow::bail!(
            "--backend aibo needs --zenith SRC: the lab's overhead camera (v4l2:/dev/videoN, or a recording dir:PATH), or fake: against fake-aibo --lockstep"
        );
    };
    let feed = match zenith {
        ZenithSpec::Fake => AiboZenith::Lockstep,
        ZenithSpec::Sim => anyhow::bail!(
            "--zenith sim renders the robot at its start pose, not the live robot: with --backend aibo give the lab's camera (v4l2:/dev/videoN, dir:PATH), or fake: against fake-aibo --lockstep"
        ),
        spec => AiboZenith::Source(
            super::zenith_grab::open_source(spec, world_path, 0)
                .with_context(|| format!("--zenith {zenith}"))?,
        ),
    };
    let mut aibo = open_aibo(args)?;
    fit_aibo_camera(&mut aibo, world)?;
    let host = args.addr.clone().unwrap_or_default();
    Ok(AiboBackend::new(aibo, feed, host, OperatorInput::detect())?)
}
