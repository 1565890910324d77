//! `aibo-nav track IMG [--world W] [--json] [--annotate OUT.png]` and
//! `aibo-nav track --zenith SRC [--frames N] [--json]`: the zenith tracker (thesis §3.4) on one
//! overhead image, or on a stream with the region of interest carried from frame to frame, so the
//! lab can check it on its own camera before training.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;

use crate::tracking::{Track, TrackStatus, Tracker, annotate};
use crate::world::{DEFAULT_WORLD, World};
use crate::zenith::{ZenithError, ZenithSpec};

/// Frames a stream from a camera or the simulator is tracked for without `--frames`.
const DEFAULT_STREAM_FRAMES: u32 = 300;

/// Arguments of `track`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// An overhead image (any format the `image` crate reads) of the zenith camera's size.
    #[arg(required_unless_present = "zenith", conflicts_with = "zenith")]
    pub image: Option<PathBuf>,
    /// Track a stream instead: `sim` (the simulator's renderer), `dir:PATH` (recorded frames in
    /// name order) or `v4l2:/dev/videoN` (a webcam; a build with `--features v4l2`); one JSON
    /// object per line with `--json`.
    #[arg(long, value_name = "SRC")]
    pub zenith: Option<ZenithSpec>,
    /// Frames of the stream (default: all of a recording, 300 from a camera or the simulator).
    #[arg(long, value_name = "N", requires = "zenith")]
    pub frames: Option<u32>,
    /// The world file: the zenith camera, the marker, the goal pattern, the workspace and the
    /// `tracker` section.
    #[arg(long, default_value = DEFAULT_WORLD)]
    pub world: PathBuf,
    /// The seed (`--zenith sim` only).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print JSON: `robot` ({x_px, y_px, x_m, y_m, heading_deg} or null), `goal`, `distance_m`,
    /// `phi_deg`, `in_workspace`, `status`.
    #[arg(long)]
    pub json: bool,
    /// Write the thesis's Figure 3.10 overlay (positions, the line between them, the ROI, the
    /// heading arrow) of the image (of a stream: its last frame) to this PNG.
    #[arg(long, value_name = "OUT.png")]
    pub annotate: Option<PathBuf>,
}

/// A short human summary of a track.
fn summary(track: &Track) -> String {
    let robot = match track.robot {
        Some(r) => format!(
            "robot at ({:.3}, {:.3}) m, pixel ({:.1}, {:.1}), heading {:.1}°",
            r.x_m,
            r.y_m,
            r.x_px,
            r.y_px,
            r.heading_rad.to_degrees()
        ),
        None => "robot not found".to_string(),
    };
    let goal = match track.goal {
        Some(g) => format!(
            "goal at ({:.3}, {:.3}) m, pixel ({:.1}, {:.1})",
            g.x_m, g.y_m, g.x_px, g.y_px
        ),
        None => "goal not found".to_string(),
    };
    let mut text = format!("{}: {robot}; {goal}", track.status);
    if let (Some(d), Some(phi)) = (track.distance_m, track.phi_rad) {
        text += &format!("; distance {d:.3} m, ϕ {:.1}°", phi.to_degrees());
    }
    if let Some(inside) = track.in_workspace {
        text += if inside {
            "; inside the workspace"
        } else {
            "; outside the workspace"
        };
    }
    text
}

/// Runs `track`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let world = World::load(&args.world)?;
    let mut tracker = Tracker::new(&world)?;
    match (&args.image, &args.zenith) {
        (Some(path), _) => {
            let frame = image::open(path)
                .with_context(|| format!("{}", path.display()))?
                .to_rgb8();
            let track = tracker
                .try_track(&frame)
                .with_context(|| format!("{}", path.display()))?;
            if track.status == TrackStatus::Lost {
                eprintln!("warning: {}: the robot is not in the image", path.display());
            }
            if let Some(out) = &args.annotate {
                annotate(&frame, &track, tracker.roi())
                    .save(out)
                    .with_context(|| format!("{}", out.display()))?;
            }
            let text = if args.json {
                format!("{}\n", serde_json::to_string_pretty(&track.to_json())?)
            } else {
                format!("{}\n", summary(&track))
            };
            super::print_stdout(&text)?;
        }
        (None, Some(spec)) => {
            let mut source = super::zenith_grab::open_source(spec, &args.world, args.seed)?;
            let frames = args.frames.unwrap_or(match spec {
                ZenithSpec::Dir(_) => u32::MAX,
                _ => DEFAULT_STREAM_FRAMES,
            });
            let mut last = None;
            for k in 0..frames {
                let frame = match source.next_frame() {
                    Ok(f) => f.image,
                    Err(ZenithError::Exhausted { .. }) if args.frames.is_none() => break,
                    Err(e) => return Err(e).with_context(|| format!("{spec}, frame {k}")),
                };
                let track = tracker
                    .try_track(&frame)
                    .with_context(|| format!("{spec}, frame {k}"))?;
                if track.status == TrackStatus::Lost {
                    eprintln!("warning: frame {k}: the robot is not in the image");
                }
                let line = if args.json {
                    let mut json = serde_json::json!({ "frame": k });
                    if let (Some(out), serde_json::Value::Object(fields)) =
                        (json.as_object_mut(), track.to_json())
                    {
                        out.extend(fields);
                    }
                    format!("{}\n", serde_json::to_string(&json)?)
                } else {
                    format!("frame {k}: {}\n", summary(&track))
                };
                super::print_stdout(&line)?;
                if args.annotate.is_some() {
                    last = Some((frame, track, tracker.roi()));
                }
            }
            if let (Some(out), Some((frame, track, roi))) = (&args.annotate, last) {
                annotate(&frame, &track, roi)
                    .save(out)
                    .with_context(|| format!("{}", out.display()))?;
            }
        }
        (None, None) => anyhow::bail!("give an image or --zenith SRC"),
    }
    Ok(ExitCode::SUCCESS)
}
