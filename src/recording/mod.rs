//! Episode logs: `trajectory.csv` and `summary.json` (CONVENTIONS.md, "Files and outputs"), the
//! command scripts of `aibo-nav drive`, and the drive loop that joins any [`Robot`] to any
//! [`CommandSource`] (a script now; a controller or a policy later).
//!
//! ```text
//!   Script ─player─▶ CommandSource ─▶ drive(robot, source, writer) ─▶ trajectory.csv
//!                                          │                          summary.json
//!                              Robot (SimRobot | AiboRobot | fake)
//! ```
//!
//! This module depends only on [`crate::robot`].
//!
//! [`Robot`]: crate::robot::Robot

mod drive;
mod script;
mod summary;
mod trajectory;

pub use drive::{
    CommandSource, Commands, DriveError, DriveLimits, DriveOutcome, KEEP_ALIVE_MS, RecordedFiles,
    TrajectorySink, drive, record_drive,
};
pub use script::{Script, ScriptCommand, ScriptError, ScriptPlayer};
pub use summary::{FinalPose, Summary, SummaryInputs};
pub use trajectory::{TRAJECTORY_HEADER, TrajectoryRow, TrajectoryWriter};
