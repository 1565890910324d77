//! Every frame of a drive as images (`aibo-nav drive --frames`):
//!
//! ```text
//!   DIR/frames/robot_00000.png    robot camera, 8-bit linear grey   ┐ frame k = row k of
//!   DIR/frames/zenith_00000.png   zenith camera, 8-bit sRGB         ┘ DIR/trajectory.csv
//!   DIR/zenith.gif                the zenith view at 10 fps (every third frame), with the
//!                                 ground-truth path so far drawn in yellow, at half resolution
//!                                 (480×360 → 240×180 by default) to keep it small
//! ```
//!
//! [`FrameRecorder`] is itself a [`Robot`]: it wraps a rendering [`SimRobot`], passes commands
//! through, and writes the images of each observation as the drive loop asks for it, so that
//! the images and the trajectory rows cannot drift apart.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use super::SimRobot;
use crate::render::RenderError;
use crate::robot::{GroundTruth, HeadCommand, Observation, Robot, RobotError, WalkCommand};

/// Colour of the path on the GIF (sRGB).
const PATH_COLOUR: [u8; 3] = [255, 230, 0];
/// Camera frames per GIF frame: 30 Hz / 3 = 10 fps.
const FRAMES_PER_GIF_FRAME: u32 = 3;

/// Why frames could not be written.
#[derive(Debug, thiserror::Error)]
pub enum FramesError {
    /// The robot has no renderer.
    #[error("recording frames needs a SimRobot with a renderer")]
    NoRenderer,
    /// Rendering failed.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// A file could not be written.
    #[error("{}: {message}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// What failed.
        message: String,
    },
}

/// What a [`FrameRecorder`] wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FramesWritten {
    /// Frames written (robot and zenith PNG each), one per trajectory row.
    pub frames: u32,
    /// `DIR/frames`.
    pub frames_dir: PathBuf,
    /// `DIR/zenith.gif`.
    pub gif: PathBuf,
    /// Frames of the GIF.
    pub gif_frames: u32,
}

/// A [`Robot`] that writes the images of every observation of the [`SimRobot`] it wraps.
pub struct FrameRecorder<'a> {
    robot: &'a mut SimRobot,
    frames_dir: PathBuf,
    gif_path: PathBuf,
    gif: gif::Encoder<BufWriter<File>>,
    rows: u32,
    gif_frames: u32,
    /// The ground-truth path so far, in pixels of the half-size GIF frames.
    path_half_px: Vec<(f64, f64)>,
}

impl std::fmt::Debug for FrameRecorder<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FrameRecorder")
            .field("frames_dir", &self.frames_dir)
            .field("rows", &self.rows)
            .finish_non_exhaustive()
    }
}

fn write_error(path: &Path, e: impl std::fmt::Display) -> FramesError {
    FramesError::Write {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

impl<'a> FrameRecorder<'a> {
    /// Prepares `out_dir/frames/` and `out_dir/zenith.gif` for `robot` (which needs a
    /// renderer).
    pub fn new(robot: &'a mut SimRobot, out_dir: &Path) -> Result<Self, FramesError> {
        let pinhole = robot
            .renderer()
            .ok_or(FramesError::NoRenderer)?
            .zenith_pinhole();
        let frames_dir = out_dir.join("frames");
        std::fs::create_dir_all(&frames_dir).map_err(|e| write_error(&frames_dir, e))?;
        let gif_path = out_dir.join("zenith.gif");
        let file = File::create(&gif_path).map_err(|e| write_error(&gif_path, e))?;
        let (w, h) = (
            u16::try_from((pinhole.width / 2).max(1)).map_err(|e| write_error(&gif_path, e))?,
            u16::try_from((pinhole.height / 2).max(1)).map_err(|e| write_error(&gif_path, e))?,
        );
        let mut gif = gif::Encoder::new(BufWriter::new(file), w, h, &[])
            .map_err(|e| write_error(&gif_path, e))?;
        gif.set_repeat(gif::Repeat::Infinite)
            .map_err(|e| write_error(&gif_path, e))?;
        Ok(Self {
            robot,
            frames_dir,
            gif_path,
            gif,
            rows: 0,
            gif_frames: 0,
            path_half_px: Vec::new(),
        })
    }

    /// Finishes the GIF and says what was written.
    pub fn finish(self) -> Result<FramesWritten, FramesError> {
        let file = self
            .gif
            .into_inner()
            .map_err(|e| write_error(&self.gif_path, e))?;
        file.into_inner()
            .map_err(|e| write_error(&self.gif_path, e.into_error()))?
            .sync_all()
            .map_err(|e| write_error(&self.gif_path, e))?;
        Ok(FramesWritten {
            frames: self.rows,
            frames_dir: self.frames_dir,
            gif: self.gif_path,
            gif_frames: self.gif_frames,
        })
    }

    /// Writes the images of the observation just taken (row `self.rows`).
    fn record(&mut self, observation: &Observation) -> Result<(), FramesError> {
        let k = self.rows;
        let grey = observation.image.as_ref().ok_or(FramesError::NoRenderer)?;
        let robot_path = self.frames_dir.join(format!("robot_{k:05}.png"));
        image::save_buffer(
            &robot_path,
            grey.pixels(),
            grey.width(),
            grey.height(),
            image::ExtendedColorType::L8,
        )
        .map_err(|e| write_error(&robot_path, e))?;
        let top = self.robot.render_zenith()?.ok_or(FramesError::NoRenderer)?;
        let zenith_path = self.frames_dir.join(format!("zenith_{k:05}.png"));
        top.save(&zenith_path)
            .map_err(|e| write_error(&zenith_path, e))?;
        let sim = self.robot.simulator();
        let truth = sim.ground_truth();
        let (u, v) = sim.world().zenith_camera.project(truth.x_m, truth.y_m, 0.0);
        self.path_half_px.push((u / 2.0, v / 2.0));
        if k.is_multiple_of(FRAMES_PER_GIF_FRAME) {
            let mut small = half_size(&top);
            draw_path(&mut small, &self.path_half_px, PATH_COLOUR);
            let (w, h) = (small.width() as u16, small.height() as u16);
            let mut frame = gif::Frame::from_rgb_speed(w, h, small.as_raw(), 10);
            frame.delay = (FRAMES_PER_GIF_FRAME * 100 / crate::robot::CAMERA_FPS) as u16;
            self.gif
                .write_frame(&frame)
                .map_err(|e| write_error(&self.gif_path, e))?;
            self.gif_frames += 1;
        }
        self.rows += 1;
        Ok(())
    }
}

/// The image at half its size, each pixel the mean of a 2 × 2 block (in sRGB values: the GIF
/// is for looking at, not for measuring).
fn half_size(image: &image::RgbImage) -> image::RgbImage {
    let (w, h) = ((image.width() / 2).max(1), (image.height() / 2).max(1));
    image::RgbImage::from_fn(w, h, |x, y| {
        let mut acc = [0u32; 3];
        for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            let p = image.get_pixel(
                (2 * x + dx).min(image.width() - 1),
                (2 * y + dy).min(image.height() - 1),
            );
            for (a, c) in acc.iter_mut().zip(p.0) {
                *a += c as u32;
            }
        }
        image::Rgb(acc.map(|a| ((a + 2) / 4) as u8))
    })
}

/// Draws a polyline through `points` (pixels), two pixels wide, clipped to the image.
pub fn draw_path(image: &mut image::RgbImage, points: &[(f64, f64)], colour: [u8; 3]) {
    let (w, h) = (image.width() as i64, image.height() as i64);
    let mut dot = |x: f64, y: f64| {
        let (i, j) = ((x - 1.0).floor() as i64, (y - 1.0).floor() as i64);
        for (di, dj) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            let (u, v) = (i + di, j + dj);
            if (0..w).contains(&u) && (0..h).contains(&v) {
                image.put_pixel(u as u32, v as u32, image::Rgb(colour));
            }
        }
    };
    for pair in points.windows(2) {
        let ((x0, y0), (x1, y1)) = (pair[0], pair[1]);
        let steps = ((x1 - x0).abs().max((y1 - y0).abs()) * 2.0).ceil().max(1.0) as usize;
        for s in 0..=steps {
            let t = s as f64 / steps as f64;
            dot(x0 + t * (x1 - x0), y0 + t * (y1 - y0));
        }
    }
    if let [(x, y)] = points {
        dot(*x, *y);
    }
}

impl Robot for FrameRecorder<'_> {
    fn send_walk(&mut self, command: WalkCommand) -> Result<(), RobotError> {
        self.robot.send_walk(command)
    }

    fn send_head(&mut self, command: HeadCommand) -> Result<(), RobotError> {
        self.robot.send_head(command)
    }

    fn next_observation(&mut self) -> Result<Observation, RobotError> {
        let observation = self.robot.next_observation()?;
        self.record(&observation).map_err(|e| RobotError::Backend {
            component: "frames",
            reason: e.to_string(),
        })?;
        Ok(observation)
    }

    fn ground_truth(&self) -> Option<GroundTruth> {
        self.robot.ground_truth()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_path_is_drawn_along_its_segments_and_clipped() {
        let mut img = image::RgbImage::new(20, 10);
        draw_path(
            &mut img,
            &[(2.0, 2.0), (12.0, 2.0), (30.0, 8.0)],
            [255, 0, 0],
        );
        assert_eq!(img.get_pixel(7, 1).0, [255, 0, 0]);
        assert_eq!(img.get_pixel(7, 5).0, [0, 0, 0]);
        assert!(
            (0..10).any(|j| img.get_pixel(19, j).0 == [255, 0, 0]),
            "the part inside the image is drawn"
        );
    }
}
