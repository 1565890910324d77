//! The robot backend of the learning's environment: an [`AiboRobot`] (a real ERS-7 over
//! Tekkotsu, or `aibo-nav fake-aibo`) and the lab's overhead camera, behind [`EnvBackend`], so
//! that `train --backend aibo` runs the very same training as the simulator.
//!
//! ```text
//!   reset(seed, e)  lockstep (fake-aibo --lockstep): RSET, the fake robot's body restarts as
//!                   SimBackend::reset does (so the log equals the simulator's, byte for byte)
//!                   free running (a real robot): the walk stopped, the head to the walking pose,
//!                   the operator asked to put the robot at the start; they answer with Enter
//!                   (stdin a terminal) or a press of the head button (the world-state record),
//!                   whichever comes first; without a terminal only the button
//!   robot()         the AiboRobot
//!   zenith_frame()  --zenith fake: the lockstep fake robot's view of its live body (ZNTH)
//!                   --zenith dir:/v4l2: a ZenithSource (the lab's camera, or a recording)
//! ```

use std::io::{BufRead, IsTerminal, Write};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use image::RgbImage;

use super::ExperimentError;
use super::episode::action_params_for_world;
use crate::aibo_robot::AiboRobot;
use crate::bovw::{Dictionary, StateEncoder};
use crate::control::LoopMode;
use crate::rl::{Env, EnvBackend, EnvError};
use crate::robot::{HeadCommand, Robot, RobotError, WalkCommand};
use crate::tracking::Tracker;
use crate::world::World;
use crate::zenith::ZenithSource;

/// Where the robot backend's overhead frames come from.
pub enum AiboZenith {
    /// `--zenith fake:`: the lockstep fake robot's zenith view over the robot's own link.
    Lockstep,
    /// A zenith source (`dir:`, `v4l2:`): the lab's camera.
    Source(Box<dyn ZenithSource>),
}

impl std::fmt::Debug for AiboZenith {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            AiboZenith::Lockstep => write!(f, "fake:"),
            AiboZenith::Source(s) => write!(f, "{}", s.describe()),
        }
    }
}

/// How the operator says "the robot is at the start" on a free-running robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OperatorInput {
    /// Enter on the terminal or the head button, whichever comes first.
    TerminalOrButton,
    /// The head button only (no terminal).
    ButtonOnly,
}

impl OperatorInput {
    /// `TerminalOrButton` when stdin is a terminal, else `ButtonOnly`.
    pub fn detect() -> Self {
        if std::io::stdin().is_terminal() {
            OperatorInput::TerminalOrButton
        } else {
            OperatorInput::ButtonOnly
        }
    }
}

/// How often the head button is polled while the terminal is watched too.
const POLL: Duration = Duration::from_millis(100);
/// After the head button's press, how long to wait for its release (the operator's hand off the
/// robot) before the episode starts.
const RELEASE_WAIT: Duration = Duration::from_secs(5);

/// An Aibo and the lab's overhead camera behind the environment.
pub struct AiboBackend {
    robot: AiboRobot,
    zenith: AiboZenith,
    host: String,
    input: OperatorInput,
    /// Lines typed on the terminal (a reader thread, started at the first operator reset).
    enter: Option<mpsc::Receiver<()>>,
}

impl std::fmt::Debug for AiboBackend {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "AiboBackend({}, zenith {:?}, lockstep {})",
            self.host,
            self.zenith,
            self.robot.is_lockstep()
        )
    }
}

impl AiboBackend {
    /// The backend of `robot` at `host` (for outputs), its overhead frames from `zenith`;
    /// free-running resets ask the operator through `input`. `AiboZenith::Lockstep` needs a
    /// lockstep robot.
    pub fn new(
        robot: AiboRobot,
        zenith: AiboZenith,
        host: impl Into<String>,
        input: OperatorInput,
    ) -> Result<Self, EnvError> {
        if matches!(zenith, AiboZenith::Lockstep) && !robot.is_lockstep() {
            return Err(EnvError::Zenith(
                "--zenith fake: is the lockstep fake robot's view: this robot runs free (a real Aibo, or fake-aibo without --lockstep); give the lab's camera (dir:PATH, v4l2:/dev/videoN)".into(),
            ));
        }
        Ok(Self {
            robot,
            zenith,
            host: host.into(),
            input,
            enter: None,
        })
    }

    /// The robot.
    pub fn aibo(&mut self) -> &mut AiboRobot {
        &mut self.robot
    }

    /// Stops the robot and closes its link.
    pub fn shutdown(self) {
        self.robot.shutdown();
    }

    /// The free-running reset: stop, ask, wait for Enter or the head button.
    fn operator_reset(&mut self, what: &str) -> Result<(), EnvError> {
        self.robot.send_walk(WalkCommand::STOP)?;
        self.robot
            .send_head(HeadCommand::from_angles_rad(0.0, 0.0, 0.0))?;
        let terminal = self.input == OperatorInput::TerminalOrButton;
        eprintln!(
            "\n>>> {what}{}",
            if terminal {
                ""
            } else {
                " (no terminal: the head button only)"
            }
        );
        let _ = std::io::stderr().flush();
        if terminal && self.enter.is_none() {
            self.enter = Some(spawn_line_reader());
        }
        if let Some(rx) = &self.enter {
            // Lines typed before this reset do not count.
            while rx.try_recv().is_ok() {}
        }
        loop {
            if let Some(rx) = &self.enter {
                match rx.try_recv() {
                    Ok(()) => {
                        eprintln!(">>> Enter: the experiment starts");
                        return Ok(());
                    }
                    Err(mpsc::TryRecvError::Empty) => {}
                    // stdin closed: the button only from now on.
                    Err(mpsc::TryRecvError::Disconnected) => self.enter = None,
                }
            }
            if self.robot.wait_for_head_press(POLL)? {
                eprintln!(">>> head button: the experiment starts once it is released");
                let deadline = Instant::now() + RELEASE_WAIT;
                while self.robot.head_button_pressed() && Instant::now() < deadline {
                    std::thread::sleep(Duration::from_millis(32));
                }
                return Ok(());
            }
        }
    }
}

/// A thread that sends one message per line read from stdin (ends at EOF).
fn spawn_line_reader() -> mpsc::Receiver<()> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let stdin = std::io::stdin();
        for line in stdin.lock().lines() {
            if line.is_err() || tx.send(()).is_err() {
                break;
            }
        }
    });
    rx
}

impl EnvBackend for AiboBackend {
    fn reset(&mut self, seed: u64, experiment: u32) -> Result<(), EnvError> {
        match self.robot.reset_episode(seed, experiment) {
            Ok(()) => Ok(()),
            Err(RobotError::OperatorNeeded { what }) => self.operator_reset(&what),
            Err(e) => Err(e.into()),
        }
    }

    fn robot(&mut self) -> &mut dyn Robot {
        &mut self.robot
    }

    fn zenith_frame(&mut self) -> Result<RgbImage, EnvError> {
        match &mut self.zenith {
            AiboZenith::Lockstep => Ok(self.robot.zenith_frame()?),
            AiboZenith::Source(source) => source
                .next_frame()
                .map(|f| f.image)
                .map_err(|e| EnvError::Zenith(e.to_string())),
        }
    }

    fn describe(&self) -> String {
        format!("aibo {}", self.host)
    }
}

/// The learning's environment in `world` on an Aibo: as [`super::learning_env::sim_env`], the
/// robot and the overhead camera of `backend` instead of the simulator.
pub fn aibo_env(
    world: &World,
    dictionary: Dictionary,
    mode: LoopMode,
    gamma: f64,
    backend: AiboBackend,
) -> Result<Env<AiboBackend>, ExperimentError> {
    let params = action_params_for_world(world);
    let encoder = StateEncoder::new(dictionary, params.vision.surf.clone())
        .map_err(|e| ExperimentError::Learning(e.to_string()))?;
    let tracker = Tracker::new(world).map_err(|e| ExperimentError::Learning(e.to_string()))?;
    let config = super::learning_env::env_config(world, params, mode, gamma);
    Ok(Env::new(backend, encoder, tracker, config))
}

impl From<EnvError> for ExperimentError {
    fn from(e: EnvError) -> Self {
        ExperimentError::Learning(e.to_string())
    }
}
