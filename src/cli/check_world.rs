//! `aibo-nav check-world FILE|NAME`: load a world file (or a built-in world) and summarise it, or
//! report why it is refused.

use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `check-world`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The world: a world file (RON), or a built-in world's name (`aibo-nav worlds` lists them;
    /// a file of that name wins).
    #[arg(value_name = "FILE|NAME")]
    pub path: PathBuf,
    /// Print the parsed world as JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
}

/// Runs `check-world`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let world = crate::world::resolve(&args.path)?.world;
    if args.json {
        super::print_stdout(&format!("{}\n", serde_json::to_string_pretty(&world)?))?;
    } else {
        super::print_stdout(&format!(
            "{}: world \"{}\": a {:.2} m × {:.2} m plot{} with {} wall{}; goal at ({:.2}, {:.2}) m; \
             start at ({:.2}, {:.2}) m heading {:.1}° (± {:.3} m, ± {:.1}°); robot camera {}×{} \
             ({:.1}° × {:.1}°), zenith camera {}×{} at {:.2} m; physics step {:.6} s × {} per frame.\n",
            args.path.display(),
            world.name,
            world.plot.length_m,
            world.plot.width_m,
            if world.plot.plot_height_m > 0.0 {
                format!(" raised {:.3} m", world.plot.plot_height_m)
            } else {
                String::new()
            },
            world.walls.len(),
            if world.walls.len() == 1 { "" } else { "s" },
            world.goal.x_m,
            world.goal.y_m,
            world.start.x_m,
            world.start.y_m,
            world.start.yaw_rad.to_degrees(),
            world.start.perturb_xy_m,
            world.start.perturb_yaw_rad.to_degrees(),
            world.robot_camera.width,
            world.robot_camera.height,
            world.robot_camera.hfov_rad().to_degrees(),
            world.robot_camera.vfov_rad().to_degrees(),
            world.zenith_camera.width,
            world.zenith_camera.height,
            world.zenith_camera.height_m,
            world.physics.timestep_s,
            world.physics.steps_per_frame,
        ))?;
    }
    Ok(ExitCode::SUCCESS)
}
