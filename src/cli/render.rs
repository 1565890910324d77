//! `aibo-nav render`: one frame of the robot camera or the zenith camera at a given pose.
//!
//! The robot stands at `--pose X,Y,YAW_DEG` with the walk's body height and pitch (no gait
//! motion) and the head at `--head PAN,TILT,NOD` degrees; the camera pose is
//! `sim::world_from_body ∘ sim::body_from_camera`.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, bail};
use nalgebra::Isometry3;

use crate::render::{Renderer, SceneState, depth_to_mm_image, request_device};
use crate::sim::{HeadJoints, body_from_camera, world_from_body};
use crate::world::{self, DEFAULT_WORLD, World};

/// Which camera to render.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CameraKind {
    /// The robot's head camera: 8-bit linear greyscale.
    Robot,
    /// The zenith camera above the plot: 8-bit sRGB colour.
    Zenith,
}

/// Three comma-separated numbers, e.g. `-1.2,0,0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Triple(pub f64, pub f64, pub f64);

impl std::str::FromStr for Triple {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        if parts.len() != 3 {
            return Err(format!("expected three comma-separated numbers, got {s:?}"));
        }
        let mut v = [0.0; 3];
        for (slot, p) in v.iter_mut().zip(&parts) {
            *slot = p
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("{p:?} is not a finite number (in {s:?})"))?;
        }
        Ok(Triple(v[0], v[1], v[2]))
    }
}

/// Arguments of `render`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The world: a world file (RON), or a built-in world's name (`aibo-nav worlds` lists them;
    /// a file of that name wins).
    #[arg(long, value_name = "FILE|NAME", default_value = DEFAULT_WORLD)]
    pub world: PathBuf,
    /// The robot's pose: x and y in metres, heading in degrees (counter-clockwise from +x).
    #[arg(long, allow_hyphen_values = true, value_name = "X,Y,YAW_DEG")]
    pub pose: Triple,
    /// Head joint angles in degrees: pan (> 0 left), tilt (≤ 0 down), nod (> 0 up).
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "PAN,TILT,NOD",
        default_value = "0,0,0"
    )]
    pub head: Triple,
    /// Which camera.
    #[arg(long, value_enum)]
    pub camera: CameraKind,
    /// Also write the robot camera's depth as a 16-bit PNG in millimetres (0 = nothing).
    #[arg(long, value_name = "DEPTH.png")]
    pub depth: Option<PathBuf>,
    /// Simulated time in seconds, for the light schedule and the occluders.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub time: f64,
    /// The image to write (PNG).
    #[arg(long, value_name = "FILE.png")]
    pub out: PathBuf,
    /// Print what was written as JSON.
    #[arg(long)]
    pub json: bool,
}

/// The robot's body frame at a pose on the plot, standing as the walk holds it.
pub fn standing_body(world: &World, x_m: f64, y_m: f64, yaw_rad: f64) -> Isometry3<f64> {
    world_from_body(
        x_m,
        y_m,
        world.robot.body_height_m,
        yaw_rad,
        world.robot.body_pitch_rad,
        0.0,
    )
}

/// Head joints from degrees, refused outside the world's joint limits.
pub fn head_joints(world: &World, head_deg: Triple) -> anyhow::Result<HeadJoints> {
    let Triple(pan, tilt, nod) = head_deg;
    let joints = HeadJoints {
        pan_rad: pan.to_radians(),
        tilt_rad: tilt.to_radians(),
        nod_rad: nod.to_radians(),
    };
    let h = &world.head;
    for (name, v, (lo, hi)) in [
        ("pan", joints.pan_rad, h.pan_range_rad),
        ("tilt", joints.tilt_rad, h.tilt_range_rad),
        ("nod", joints.nod_rad, h.nod_range_rad),
    ] {
        if v < lo - 1e-9 || v > hi + 1e-9 {
            bail!(
                "--head: {name} {:.1}° is outside the joint's range {:.1}° … {:.1}°",
                v.to_degrees(),
                lo.to_degrees(),
                hi.to_degrees()
            );
        }
    }
    Ok(joints)
}

/// Runs `render`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let resolved = world::resolve(&args.world)?;
    let world = &resolved.world;
    if args.depth.is_some() && args.camera != CameraKind::Robot {
        bail!("--depth needs --camera robot");
    }
    let Triple(x, y, yaw_deg) = args.pose;
    let joints = head_joints(world, args.head)?;
    let body = standing_body(world, x, y, yaw_deg.to_radians());
    let state = SceneState {
        world_from_body: body,
        time_s: args.time,
    };
    let gpu = request_device()?;
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue, world, &resolved.assets)?;
    let (width, height) = match args.camera {
        CameraKind::Robot => {
            let view = renderer.render_robot(&(body * body_from_camera(joints)), &state)?;
            let (w, h) = (view.image.width(), view.image.height());
            let img = image::GrayImage::from_raw(w, h, view.image.into_pixels())
                .context("robot frame has the wrong size")?;
            img.save(&args.out)
                .with_context(|| format!("{}: cannot write the image", args.out.display()))?;
            if let Some(path) = &args.depth {
                depth_to_mm_image(&view.depth_m, w, h)
                    .context("depth has the wrong size")?
                    .save(path)
                    .with_context(|| format!("{}: cannot write the depth", path.display()))?;
            }
            (w, h)
        }
        CameraKind::Zenith => {
            let img = renderer.render_zenith(&state)?;
            img.save(&args.out)
                .with_context(|| format!("{}: cannot write the image", args.out.display()))?;
            img.dimensions()
        }
    };
    let camera = match args.camera {
        CameraKind::Robot => "robot",
        CameraKind::Zenith => "zenith",
    };
    if args.json {
        let json = serde_json::json!({
            "camera": camera,
            "out": args.out,
            "depth": args.depth,
            "width": width,
            "height": height,
            "pose": { "x_m": x, "y_m": y, "yaw_deg": yaw_deg },
            "head_deg": { "pan": args.head.0, "tilt": args.head.1, "nod": args.head.2 },
            "time_s": args.time,
            "adapter": gpu.info.name,
        });
        super::print_stdout(&format!("{}\n", serde_json::to_string_pretty(&json)?))?;
    } else {
        super::print_stdout(&format!(
            "wrote {} ({width}×{height}, {camera} camera, robot at ({x:.3}, {y:.3}) m heading \
             {yaw_deg:.1}°){}; adapter: {}\n",
            args.out.display(),
            args.depth
                .as_ref()
                .map(|d| format!(", depth in mm to {}", d.display()))
                .unwrap_or_default(),
            gpu.info.name,
        ))?;
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triples_accept_negative_numbers_and_refuse_garbage() {
        assert_eq!("-1.2,0,0".parse::<Triple>(), Ok(Triple(-1.2, 0.0, 0.0)));
        assert_eq!(" 1, -2 ,3e-1".parse::<Triple>(), Ok(Triple(1.0, -2.0, 0.3)));
        assert!("1,2".parse::<Triple>().is_err());
        assert!("1,x,3".parse::<Triple>().is_err());
        assert!("1,nan,3".parse::<Triple>().is_err());
    }

    #[test]
    fn negative_pose_parses_on_the_command_line() {
        use clap::Parser;
        let cli = crate::cli::Cli::try_parse_from([
            "aibo-nav",
            "render",
            "--pose",
            "-1.2,0,-90",
            "--head",
            "-30,-10,5",
            "--camera",
            "robot",
            "--out",
            "x.png",
        ])
        .unwrap();
        let crate::cli::Command::Render(args) = cli.command else {
            panic!("not render");
        };
        assert_eq!(args.pose, Triple(-1.2, 0.0, -90.0));
        assert_eq!(args.head, Triple(-30.0, -10.0, 5.0));
    }
}
