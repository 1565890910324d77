//! The drive loop: any [`Robot`], any source of commands, one `trajectory.csv` row per frame.
//!
//! ```text
//!   obs₀ = robot.next_observation()                       frame 0, before any command
//!   loop: row(obsₖ, ground truth, walk command in force during frame k−1 → k)
//!         commands = source.next_commands(obsₖ)   (None: the episode ends)
//!         no walk (head) among them for KEEP_ALIVE_MS? the last walk (head) again
//!         robot.send_walk / send_head
//!         obsₖ₊₁ = robot.next_observation()
//! ```
//!
//! Sources say what changes; the loop keeps the walk and the head alive: when no walk command
//! has gone out for [`KEEP_ALIVE_MS`] of the observations' timestamps, it sends the last one
//! again (the walk server stops after 3 s without a record), and likewise the head (Tekkotsu
//! 5.x's head motion stops driving the joints at its target, so whatever moved the head away —
//! the e-stop's fade, a hand — is corrected within a second), whatever the source and backend.
//! This is the one keep-alive: the bridge sends each command once, so a PC whose control loop
//! stalls lets the walk server's dead-man stop the robot.
//!
//! A row's `cmd_*` columns hold the last walk command sent before the frame interval that ends
//! at the row's frame, i.e. the command the robot was executing while it moved to the row's pose
//! (row 0: zeros, nothing sent yet). The same loop serves the simulator, the real Aibo and the
//! fake one: pose columns come from [`Robot::ground_truth`] and stay empty without it.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::summary::{Summary, SummaryInputs};
use super::trajectory::{TrajectoryRow, TrajectoryWriter};
use crate::robot::{GroundTruth, HeadCommand, Observation, Robot, RobotError, WalkCommand};

/// An unchanged walk or head command is sent again after this long (by the observations'
/// timestamps, 30 frames at 30 fps): the walk server stops after 3 s without a record, and 5.x's
/// head server lets go of the joints at its target. Time is the robot's, so the simulator in
/// process and the one behind `fake-aibo --lockstep` take the same commands on the same frames.
pub const KEEP_ALIVE_MS: u64 = 1000;

/// Commands to send after an observation, before the next frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Commands {
    /// A walk command to send, if any (the walk keeps the last one otherwise, and [`drive`]
    /// re-sends it every [`KEEP_ALIVE_MS`]).
    pub walk: Option<WalkCommand>,
    /// A head command to send, if any (likewise kept alive).
    pub head: Option<HeadCommand>,
}

/// Decides, frame by frame, what to send: a script, a controller, a policy.
pub trait CommandSource {
    /// The commands to send after `observation` (what changes: [`drive`] keeps the walk
    /// alive); `None` ends the episode.
    fn next_commands(&mut self, observation: &Observation) -> Option<Commands>;

    /// Extra `trajectory.csv` columns this source fills, after the standard ones (default:
    /// none; the closed-loop actions name `phase`).
    fn extra_columns(&self) -> &[&'static str] {
        &[]
    }

    /// The values of [`extra_columns`](Self::extra_columns) for the row being written: the
    /// source's state while the command in force was carried out, i.e. before
    /// [`next_commands`](Self::next_commands) sees that row's observation (default: none).
    fn extra_values(&self) -> Vec<&str> {
        Vec::new()
    }

    /// How the episode ended, in words, for `summary.json`'s `outcome` (default: `None`, and
    /// the summary leaves the field out).
    fn outcome(&self) -> Option<String> {
        None
    }

    /// Whether the source may look at the camera image of the next observation (default:
    /// `true`). [`drive`] passes it to the robot as [`Robot::hint_image_needed`], so that a
    /// simulator need not render a frame nobody reads. A source that answers `false` must not
    /// depend on that observation's image: it may come without one.
    fn needs_image(&self) -> bool {
        true
    }
}

/// Where [`drive`] puts its rows: a [`TrajectoryWriter`] (the CSV bytes), or a consumer that
/// wants the rows' contents only (an experiment keeping the ground-truth path, without
/// formatting and hashing every frame).
pub trait TrajectorySink {
    /// Takes one row with the values of the source's extra columns.
    fn write_row_with(&mut self, row: &TrajectoryRow<'_>, extra: &[&str]) -> std::io::Result<()>;
}

impl<W: Write> TrajectorySink for TrajectoryWriter<W> {
    fn write_row_with(&mut self, row: &TrajectoryRow<'_>, extra: &[&str]) -> std::io::Result<()> {
        TrajectoryWriter::write_row_with(self, row, extra)
    }
}

/// Limits on an episode.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DriveLimits {
    /// Stop after this many frames after frame 0 even if the source goes on (`None`: no limit).
    pub max_frames: Option<u32>,
}

/// What a drive did.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveOutcome {
    /// Rows written (frames observed, frame 0 included).
    pub rows: u32,
    /// Time of the last row (seconds since the first).
    pub sim_time_s: f64,
    /// Ground truth at the last row, where the backend knows it.
    pub final_ground_truth: Option<GroundTruth>,
    /// Length of the ground-truth path (metres; 0 without ground truth).
    pub path_length_m: f64,
    /// Frames (rows) in which the robot touched a wall.
    pub contact_frames: u32,
}

/// Why a drive stopped early.
#[derive(Debug, thiserror::Error)]
pub enum DriveError {
    /// The robot failed.
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// Writing a row failed (in [`drive`], which does not know the file).
    #[error("writing the trajectory: {0}")]
    Write(std::io::Error),
    /// Writing an output file failed.
    #[error("{}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error (its text is this error's; not a separate cause).
        error: std::io::Error,
    },
}

/// Drives `robot` with `source`, writing one row per frame to `writer`.
pub fn drive<R, S, T>(
    robot: &mut R,
    source: &mut S,
    writer: &mut T,
    limits: DriveLimits,
) -> Result<DriveOutcome, DriveError>
where
    R: Robot + ?Sized,
    S: CommandSource + ?Sized,
    T: TrajectorySink + ?Sized,
{
    let mut observation = robot.next_observation()?;
    let first_frame = observation.frame;
    let mut in_force = WalkCommand::STOP;
    let mut sent = WalkCommand::STOP;
    // The timestamp of the observation after which `sent` went out (`None`: nothing sent yet).
    let mut walk_sent_at_ms: Option<u32> = None;
    // The last head command and when it went out, likewise.
    let mut head_sent: Option<(HeadCommand, u32)> = None;
    let mut outcome = DriveOutcome {
        rows: 0,
        sim_time_s: 0.0,
        final_ground_truth: None,
        path_length_m: 0.0,
        contact_frames: 0,
    };
    let mut last_xy: Option<(f64, f64)> = None;
    loop {
        let truth = robot.ground_truth();
        writer
            .write_row_with(
                &TrajectoryRow {
                    observation: &observation,
                    ground_truth: truth,
                    command: in_force,
                },
                &source.extra_values(),
            )
            .map_err(DriveError::Write)?;
        outcome.rows += 1;
        outcome.sim_time_s =
            observation.frame.wrapping_sub(first_frame) as f64 / crate::robot::CAMERA_FPS as f64;
        outcome.final_ground_truth = truth;
        if let Some(t) = truth {
            if let Some((x, y)) = last_xy {
                let (dx, dy) = (t.x_m - x, t.y_m - y);
                outcome.path_length_m += (dx * dx + dy * dy).sqrt();
            }
            last_xy = Some((t.x_m, t.y_m));
            outcome.contact_frames += t.in_contact as u32;
        }
        if limits.max_frames.is_some_and(|max| outcome.rows > max) {
            break;
        }
        let Some(mut commands) = source.next_commands(&observation) else {
            break;
        };
        let now_ms = observation.timestamp_ms;
        let due = |t: u32| u64::from(now_ms.wrapping_sub(t)) >= KEEP_ALIVE_MS;
        if commands.walk.is_none() && walk_sent_at_ms.is_some_and(due) {
            commands.walk = Some(sent);
        }
        if commands.head.is_none()
            && let Some((head, at)) = head_sent
            && due(at)
        {
            commands.head = Some(head);
        }
        if let Some(walk) = commands.walk {
            robot.send_walk(walk)?;
            sent = walk;
            walk_sent_at_ms = Some(now_ms);
        }
        if let Some(head) = commands.head {
            robot.send_head(head)?;
            head_sent = Some((head, now_ms));
        }
        robot.hint_image_needed(source.needs_image());
        observation = robot.next_observation()?;
        in_force = sent;
    }
    Ok(outcome)
}

/// The two files of a recorded drive.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecordedFiles {
    /// `DIR/trajectory.csv`.
    pub trajectory: PathBuf,
    /// `DIR/summary.json`.
    pub summary: PathBuf,
}

/// Drives `robot` with `source` and writes `out_dir/trajectory.csv` and `out_dir/summary.json`
/// (the folder is created; a `summary.json` already there is removed first, so that a failed
/// drive leaves no summary beside its partial trajectory). Returns the summary and the files' paths. The source's extra
/// columns follow the standard ones in the CSV, and its outcome goes into the summary.
pub fn record_drive<R, S>(
    robot: &mut R,
    source: &mut S,
    out_dir: &Path,
    inputs: SummaryInputs,
    limits: DriveLimits,
) -> Result<(Summary, RecordedFiles), DriveError>
where
    R: Robot + ?Sized,
    S: CommandSource + ?Sized,
{
    let files = RecordedFiles {
        trajectory: out_dir.join("trajectory.csv"),
        summary: out_dir.join("summary.json"),
    };
    let at = |path: &Path| {
        let path = path.to_path_buf();
        move |error| DriveError::Io { path, error }
    };
    std::fs::create_dir_all(out_dir).map_err(at(out_dir))?;
    // A summary from an earlier drive must not outlive its trajectory: should this drive fail,
    // the folder holds the partial CSV alone.
    match std::fs::remove_file(&files.summary) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(at(&files.summary)(e)),
        _ => {}
    }
    let file = File::create(&files.trajectory).map_err(at(&files.trajectory))?;
    let mut writer =
        TrajectoryWriter::with_extra_columns(BufWriter::new(file), source.extra_columns())
            .map_err(at(&files.trajectory))?;
    let outcome = drive(robot, source, &mut writer, limits).map_err(|e| match e {
        DriveError::Write(error) => DriveError::Io {
            path: files.trajectory.clone(),
            error,
        },
        other => other,
    })?;
    let (out, sha256) = writer.finish().map_err(at(&files.trajectory))?;
    out.into_inner()
        .map_err(|e| e.into_error())
        .and_then(|f| f.sync_all())
        .map_err(at(&files.trajectory))?;
    let mut summary = Summary::new(inputs, &outcome, sha256);
    summary.outcome = source.outcome();
    std::fs::write(&files.summary, summary.to_json()).map_err(at(&files.summary))?;
    Ok((summary, files))
}
