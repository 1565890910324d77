//! `aibo-nav act FORWARD|BACKWARD|LEFT|RIGHT`: one action of the learning (thesis §2.6), closed
//! loop (vision) or open loop, from the world's start pose; writes the files of `drive`
//! (`trajectory.csv` with a `phase` column after the standard ones, `summary.json` with
//! `outcome`).
//!
//! Built like `drive`: the world, the robot, then `record_drive` with the action as the command
//! source. With `--backend sim` the robot is a `SimRobot` (with a renderer for the closed loop
//! and for `--frames`); with `--backend aibo --addr HOST [--port-offset N]` it is an `AiboRobot`
//! (a real ERS-7 or `aibo-nav fake-aibo`), whose camera the closed loop sees over the link. The
//! action only sees the `Robot` interface. With `aibo` the world file still describes the robot
//! to the controllers (camera intrinsics, the walk's maxima for the odometry), and the seed
//! drives nothing here (the fake robot has its own `--seed`); both go into `summary.json`.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use super::backend::{BackendArgs, Cameras, DrivenRobot};
use crate::control::{Action, ActionRunner, LoopMode};
use crate::experiments::action_params_for_world;
use crate::recording::SummaryInputs;
use crate::world::{self, DEFAULT_WORLD};

/// Longest walk `--extent` accepts (metres).
const MAX_WALK_M: f64 = 10.0;
/// Largest turn `--extent` accepts (degrees).
const MAX_TURN_DEG: f64 = 360.0;

/// Arguments of `act`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The action: FORWARD (0), BACKWARD (1), LEFT (2) or RIGHT (3).
    #[arg(value_name = "ACTION", value_parser = parse_action)]
    pub action: Action,
    /// How far: metres for FORWARD and BACKWARD (default 0.3), degrees for LEFT and RIGHT
    /// (default 90).
    #[arg(long, value_name = "METRES_OR_DEG")]
    pub extent: Option<f64>,
    /// The world: a world file (RON), or a built-in world's name (`aibo-nav worlds` lists them;
    /// a file of that name wins).
    #[arg(long, value_name = "FILE|NAME", default_value = DEFAULT_WORLD)]
    pub world: PathBuf,
    /// The episode's seed: start-pose perturbation, walk errors and sensor noise.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// The open-loop variant: the nominal command for the nominal time, no vision.
    #[arg(long)]
    pub open_loop: bool,
    /// Folder for trajectory.csv and summary.json (created if missing).
    #[arg(long, value_name = "DIR", default_value = "out/act")]
    pub out: PathBuf,
    /// Turn every random bias and noise source off (the gait's head motion stays).
    #[arg(long)]
    pub no_noise: bool,
    /// Also write every frame as in `drive --frames` (DIR/frames/…, DIR/zenith.gif; needs
    /// `--backend sim`).
    #[arg(long)]
    pub frames: bool,
    /// Print summary.json instead of a short human summary.
    #[arg(long)]
    pub json: bool,
    /// Which robot to drive (`--backend sim|aibo --addr HOST [--port-offset N]`).
    #[command(flatten)]
    pub backend: BackendArgs,
}

/// An action by name (any case) or number.
fn parse_action(text: &str) -> Result<Action, String> {
    let t = text.trim();
    if let Ok(i) = t.parse::<usize>() {
        return Action::from_index(i).ok_or_else(|| format!("no action {i}: 0 to 3"));
    }
    Action::ALL
        .into_iter()
        .find(|a| a.name().eq_ignore_ascii_case(t))
        .ok_or_else(|| format!("unknown action {t:?}: FORWARD, BACKWARD, LEFT or RIGHT (or 0-3)"))
}

/// The extent in the action's units inside (metres or radians), checked.
fn extent(action: Action, given: Option<f64>) -> anyhow::Result<f64> {
    let Some(v) = given else {
        return Ok(action.default_extent());
    };
    let (max, unit) = if action.is_turn() {
        (MAX_TURN_DEG, "°")
    } else {
        (MAX_WALK_M, " m")
    };
    if !(v.is_finite() && v > 0.0 && v <= max) {
        anyhow::bail!("--extent {v}: must be above 0 and at most {max}{unit} for {action}");
    }
    Ok(if action.is_turn() { v.to_radians() } else { v })
}

/// The extent as the user gave it (metres or degrees), or the default in those units: the
/// radians inside would come back as `59.99999999999999` for 60°.
fn extent_text(action: Action, given: Option<f64>) -> String {
    match given {
        Some(v) => format!("{v}"),
        None if action.is_turn() => format!("{}", action.default_extent().to_degrees()),
        None => format!("{}", action.default_extent()),
    }
}

/// Runs `act`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let extent = extent(args.action, args.extent)?;
    let resolved = world::resolve(&args.world)?;
    let mut world = if args.no_noise {
        resolved.world.clone().without_noise()
    } else {
        resolved.world.clone()
    };
    let mode = if args.open_loop {
        LoopMode::Open
    } else {
        LoopMode::Closed
    };
    let mut robot = DrivenRobot::open(
        &args.backend,
        &world,
        &resolved.assets,
        args.seed,
        if args.frames {
            Cameras::Recorded
        } else if mode == LoopMode::Closed {
            Cameras::Rendered
        } else {
            Cameras::Off
        },
    )?;
    if mode == LoopMode::Closed {
        // The vision's intrinsics must fit the frames it sees.
        robot.fit_camera(&mut world)?;
    }
    let mut runner = ActionRunner::new(args.action, extent, mode, action_params_for_world(&world))?;
    let extent_text = extent_text(args.action, args.extent);
    let inputs = SummaryInputs {
        seed: args.seed,
        world: resolved.world_ref.clone(),
        noise: !args.no_noise,
        backend: args.backend.backend.name().to_string(),
        script: format!(
            "act {} --extent {extent_text}{}",
            args.action,
            if args.open_loop { " --open-loop" } else { "" }
        ),
    };
    let started = Instant::now();
    let (summary, files, frames) = robot.record(&mut runner, &args.out, inputs)?;
    robot.shutdown();
    let text = if args.json {
        summary.to_json()
    } else {
        let pose = summary
            .final_pose
            .map(|p| p.to_string())
            .unwrap_or_else(|| "unknown".to_string());
        let report = runner.report();
        format!(
            "{} {extent_text}{} ({}) in \"{}\" with seed {}{}: {} after {} frames ({:.2} s \
             simulated, {:.2} s wall clock); final pose {pose}, {} collision{}, odometry {:.3} m{}.\n\
             wrote {}\nwrote {}\n",
            args.action,
            if args.action.is_turn() { "°" } else { " m" },
            if args.open_loop {
                "open loop"
            } else {
                "closed loop"
            },
            summary.world.name,
            summary.seed,
            if summary.noise { "" } else { " (no noise)" },
            summary.outcome.as_deref().unwrap_or("unfinished"),
            summary.frames,
            summary.sim_time_s,
            started.elapsed().as_secs_f64(),
            summary.collisions,
            if summary.collisions == 1 { "" } else { "s" },
            report.odometry_m,
            if args.action.is_turn() && !args.open_loop {
                format!(
                    ", estimated turn {:.1}°",
                    report.estimated_rotation_rad.to_degrees()
                )
            } else {
                String::new()
            },
            files.trajectory.display(),
            files.summary.display(),
        ) + &super::frames_written_text(frames.as_ref())
    };
    super::print_stdout(&text)?;
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn actions_parse_by_name_or_number() {
        assert_eq!(parse_action("FORWARD"), Ok(Action::Forward));
        assert_eq!(parse_action("right"), Ok(Action::Right));
        assert_eq!(parse_action("2"), Ok(Action::Left));
        assert!(parse_action("4").is_err());
        assert!(parse_action("JUMP").is_err());
    }

    #[test]
    fn extents_are_checked_in_the_actions_units() {
        assert_eq!(extent(Action::Forward, None).unwrap(), 0.3);
        assert!((extent(Action::Left, Some(45.0)).unwrap() - 45f64.to_radians()).abs() < 1e-12);
        assert!(extent(Action::Forward, Some(-1.0)).is_err());
        assert!(extent(Action::Right, Some(f64::NAN)).is_err());
        assert!(extent(Action::Backward, Some(11.0)).is_err());
    }

    #[test]
    fn the_extent_is_written_as_given_or_as_the_default_in_the_users_units() {
        assert_eq!(extent_text(Action::Right, Some(60.0)), "60");
        assert_eq!(extent_text(Action::Left, Some(22.5)), "22.5");
        assert_eq!(extent_text(Action::Forward, Some(1.5)), "1.5");
        assert_eq!(extent_text(Action::Left, None), "90");
        assert_eq!(extent_text(Action::Backward, None), "0.3");
    }
}
