//! Table 4.9 in simulation: the zenith tracker with and without its region of interest, along
//! drives through the maze, clear and with occluders crossing the view and the light changing,
//! scored against the simulator's ground truth.
//!
//! ```text
//!   drive (scripted walk, noise off) ─▶ Simulator ─▶ Renderer::render_zenith (clear | occluded world)
//!        each frame ─▶ Tracker (ROI) ─┐
//!                   ─▶ Tracker (full) ┴─▶ detection, position and heading error against the truth
//! ```
//!
//! The drives: down the stem, a quarter turn and up the left arm past the goal (`to_goal`), and
//! the same into the right arm (`right_arm`; not in `--quick`). The occluded world adds to the
//! shipped world two occluders that cross the robot's path (a person 1.6 m above the plot who
//! hides it whole for about half a second, a hand 1.2 m up that drifts over it) and a light
//! schedule that dims to 0.35 and brightens to 1.25. Both trackers see the same frames.
//!
//! A detection is `found` or `recovered`; a false detection is one more than 10 cm from the
//! truth. `ms_per_frame` (both modes) and `timing` are wall-clock figures, not results: they are
//! left out of every determinism check.

use std::time::Instant;

use serde_json::{Value, json};

use super::{
    ExperimentError, ExperimentOptions, ExperimentReport, load_world, median, quantile, table,
};
use crate::render::{Renderer, SceneState, request_device};
use crate::robot::{GroundTruth, WalkCommand};
use crate::sim::{Simulator, wrap_angle};
use crate::tracking::{Track, Tracker, annotate};
use crate::world::{LightChange, Occluder, World};

/// A detection this far from the truth is false (metres).
const FALSE_DETECTION_M: f64 = 0.10;

/// The drive kinds of the JSON, in order.
const KINDS: [&str; 2] = ["clear", "occluded"];

/// A scripted drive: walk commands, each held for a duration.
struct Drive {
    name: &'static str,
    legs: Vec<(f64, WalkCommand)>,
}

fn walk(forward: f32, turn: f32) -> WalkCommand {
    WalkCommand {
        forward,
        strafe: 0.0,
        turn,
    }
}

/// The drives: down the stem (13.5 s at full speed), a quarter turn (0.5 of the full turn rate
/// for 1.6 s), 5 s up an arm.
fn drives(quick: bool) -> Vec<Drive> {
    let arm = |name, turn: f32| Drive {
        name,
        legs: vec![
            (13.5, walk(1.0, 0.0)),
            (1.6, walk(0.0, turn)),
            (5.0, walk(1.0, 0.0)),
            (0.5, walk(0.0, 0.0)),
        ],
    };
    let mut d = vec![arm("to_goal", 0.5)];
    if !quick {
        d.push(arm("right_arm", -0.5));
    }
    d
}

/// Where an occluder at `height_m` must be to hide the plot point (x, y) at `z_m` from the
/// zenith camera.
fn over(world: &World, x_m: f64, y_m: f64, z_m: f64, height_m: f64) -> (f64, f64) {
    let k = (world.zenith_camera.height_m - height_m) / (world.zenith_camera.height_m - z_m);
    (x_m * k, y_m * k)
}

/// The shipped world with occluders over the drives' paths and a changing light.
fn occluded_world(world: &World) -> World {
    let mut w = world.clone();
    let trunk = 0.15;
    // A person crossing the stem at x ≈ −0.4 m (where the robot is at about 5 s), along y.
    let (px, _) = over(world, -0.4, 0.0, trunk, 1.6);
    // A hand drifting along x over the arm's corridor (the robot there at 16–19 s).
    let (hx0, hy) = over(world, 0.85, 0.45, trunk, 1.2);
    let (hx1, _) = over(world, 1.05, 0.45, trunk, 1.2);
    let (_, hy_right) = over(world, 0.85, -0.45, trunk, 1.2);
    w.occluders.extend([
        Occluder {
            size_m: (0.45, 0.3),
            height_m: 1.6,
            grey: 0.25,
            path: vec![(4.0, px, -1.6), (10.0, px, 1.6)],
        },
        Occluder {
            size_m: (0.08, 0.08),
            height_m: 1.2,
            grey: 0.3,
            path: vec![(16.0, hx0, hy), (19.0, hx1, hy)],
        },
        Occluder {
            size_m: (0.08, 0.08),
            height_m: 1.2,
            grey: 0.3,
            path: vec![(16.0, hx0, hy_right), (19.0, hx1, hy_right)],
        },
    ]);
    w.lighting.schedule = [
        (3.0, 0.6),
        (8.0, 0.35),
        (11.0, 1.25),
        (15.0, 0.5),
        (19.0, 1.0),
    ]
    .into_iter()
    .map(|(t_s, scale)| LightChange { t_s, scale })
    .collect();
    w
}

/// One tracker's account of one kind of drive.
#[derive(Debug, Default)]
struct Score {
    frames: usize,
    detections: usize,
    false_detections: usize,
    statuses: [usize; 4],
    position_errors_m: Vec<f64>,
    heading_errors_rad: Vec<f64>,
    track_s: f64,
}

impl Score {
    fn add(&mut self, track: &Track, truth: &GroundTruth, seconds: f64) {
        self.frames += 1;
        self.track_s += seconds;
        self.statuses[track.status as usize] += 1;
        if let (true, Some(r)) = (track.status.is_detection(), track.robot) {
            self.detections += 1;
            let e = ((r.x_m - truth.x_m).powi(2) + (r.y_m - truth.y_m).powi(2)).sqrt();
            if e > FALSE_DETECTION_M {
                self.false_detections += 1;
            }
            self.position_errors_m.push(e);
            self.heading_errors_rad
                .push(wrap_angle(r.heading_rad - truth.yaw_rad).abs());
        }
    }

    fn rate(&self) -> f64 {
        if self.frames == 0 {
            0.0
        } else {
            self.detections as f64 / self.frames as f64
        }
    }

    fn ms_per_frame(&self) -> f64 {
        if self.frames == 0 {
            0.0
        } else {
            self.track_s * 1000.0 / self.frames as f64
        }
    }

    fn position_cm(&self, q: f64) -> Option<f64> {
        let v: Vec<f64> = self.position_errors_m.iter().map(|e| e * 100.0).collect();
        quantile(&v, q).map(|e| round(e, 100.0))
    }

    fn heading_deg_median(&self) -> Option<f64> {
        let v: Vec<f64> = self
            .heading_errors_rad
            .iter()
            .map(|e| e.to_degrees())
            .collect();
        median(&v).map(|e| round(e, 100.0))
    }
}

fn round(v: f64, per_unit: f64) -> f64 {
    (v * per_unit).round() / per_unit
}

/// What one drive of one kind gives: both trackers' scores, the goal's error, a picture.
struct DriveResult {
    scores: [Score; 2],
    goal_errors_m: [Option<f64>; 2],
    picture: Option<image::RgbImage>,
}

/// Runs `drive` in `world`, rendering every `stride`-th frame and tracking it with both trackers
/// (reset first); keeps the frame at `picture_at` (a fraction of the drive) annotated by the ROI
/// tracker.
fn run_drive(
    world: &World,
    renderer: &mut Renderer,
    trackers: &mut [Tracker; 2],
    drive: &Drive,
    seed: u64,
    stride: usize,
    picture_at: Option<f64>,
) -> Result<DriveResult, ExperimentError> {
    let mut sim = Simulator::new(world, seed)?;
    let mut commands = Vec::new();
    for (seconds, cmd) in &drive.legs {
        commands.extend(std::iter::repeat_n(*cmd, (seconds * 30.0).round() as usize));
    }
    let picture_frame =
        picture_at.map(|f| ((commands.len() as f64 * f) as usize / stride) * stride);
    for t in trackers.iter_mut() {
        t.reset();
    }
    let mut result = DriveResult {
        scores: [Score::default(), Score::default()],
        goal_errors_m: [None, None],
        picture: None,
    };
    for (k, cmd) in commands.iter().enumerate() {
        if k % stride == 0 {
            let image = renderer.render_zenith(&SceneState {
                world_from_body: sim.world_from_body(),
                time_s: sim.time_s(),
            })?;
            let truth = sim.ground_truth();
            for (i, tracker) in trackers.iter_mut().enumerate() {
                let started = Instant::now();
                let track = tracker.track(&image);
                let seconds = started.elapsed().as_secs_f64();
                result.scores[i].add(&track, &truth, seconds);
                if let (None, Some(g)) = (result.goal_errors_m[i], track.goal) {
                    result.goal_errors_m[i] = Some(
                        ((g.x_m - world.goal.x_m).powi(2) + (g.y_m - world.goal.y_m).powi(2))
                            .sqrt(),
                    );
                }
                if i == 0 && picture_frame == Some(k) {
                    result.picture = Some(annotate(&image, &track, tracker.roi()));
                }
            }
        }
        sim.apply_walk(*cmd);
        sim.step_frame();
    }
    Ok(result)
}

fn mode_json(scores: &[Score; 2], f: impl Fn(&Score) -> Value) -> Value {
    json!({ KINDS[0]: f(&scores[0]), KINDS[1]: f(&scores[1]) })
}

/// Runs the experiment (`aibo-nav experiment tracking`).
pub fn run(options: &ExperimentOptions) -> Result<ExperimentReport, ExperimentError> {
    let started = Instant::now();
    let (world, world_dir) = load_world(options)?;
    // Noise off: the drives follow their script, so that both kinds see the same path.
    let clear = world.clone().without_noise();
    let occluded = occluded_world(&clear);
    let gpu = request_device()?;
    let stride = if options.quick { 2 } else { 1 };
    let drives = drives(options.quick);
    // scores[mode][kind], mode 0 = ROI, 1 = full frame.
    let mut scores: [[Score; 2]; 2] = Default::default();
    let mut goal_errors_m: Vec<f64> = Vec::new();
    let mut picture = None;
    let mut render_s = 0.0;
    for (kind, w) in [&clear, &occluded].into_iter().enumerate() {
        let mut renderer = Renderer::new(&gpu.device, &gpu.queue, w, &world_dir)?;
        let mut full = w.clone();
        full.tracker.use_roi = false;
        let mut roi = w.clone();
        roi.tracker.use_roi = true;
        let mut trackers = [Tracker::new(&roi)?, Tracker::new(&full)?];
        for (d, drive) in drives.iter().enumerate() {
            let t0 = Instant::now();
            let want_picture = (kind == 0 && d == 0).then_some(0.8);
            let r = run_drive(
                w,
                &mut renderer,
                &mut trackers,
                drive,
                options.seed,
                stride,
                want_picture,
            )?;
            render_s += t0.elapsed().as_secs_f64();
            for (mode, (mode_scores, add)) in scores.iter_mut().zip(&r.scores).enumerate() {
                let s = &mut mode_scores[kind];
                s.frames += add.frames;
                s.detections += add.detections;
                s.false_detections += add.false_detections;
                for (a, b) in s.statuses.iter_mut().zip(add.statuses) {
                    *a += b;
                }
                s.position_errors_m.extend(&add.position_errors_m);
                s.heading_errors_rad.extend(&add.heading_errors_rad);
                s.track_s += add.track_s;
                goal_errors_m.extend(r.goal_errors_m[mode]);
            }
            picture = picture.or(r.picture);
        }
    }
    let mode = |m: usize| {
        let s = &scores[m];
        json!({
            "ms_per_frame": mode_json(s, |x| json!(round(x.ms_per_frame(), 1000.0))),
            "detection_rate": mode_json(s, |x| json!(round(x.rate(), 10_000.0))),
            "false_detections": mode_json(s, |x| json!(x.false_detections)),
            "position_error_cm_median": mode_json(s, |x| json!(x.position_cm(0.5))),
            "position_error_cm_p95": mode_json(s, |x| json!(x.position_cm(0.95))),
            "heading_error_deg_median": mode_json(s, |x| json!(x.heading_deg_median())),
            "frames": mode_json(s, |x| json!(x.frames)),
            "statuses": mode_json(s, |x| json!({
                "found": x.statuses[0], "recovered": x.statuses[1],
                "held": x.statuses[2], "lost": x.statuses[3],
            })),
        })
    };
    let speedup = |kind: usize| {
        let (r, f) = (
            scores[0][kind].ms_per_frame(),
            scores[1][kind].ms_per_frame(),
        );
        if r > 0.0 { round(f / r, 100.0) } else { 0.0 }
    };
    let goal_error_cm = goal_errors_m
        .iter()
        .cloned()
        .fold(None::<f64>, |m, e| Some(m.map_or(e, |m| m.max(e))))
        .map(|e| round(e * 100.0, 100.0));
    let claim = "using ROI better results are achieved and with huge time reduction";
    let json = json!({
        "roi": mode(0),
        "full": mode(1),
        "drives": drives.iter().map(|d| d.name).collect::<Vec<_>>(),
        "frame_stride": stride,
        "goal_error_cm_max": goal_error_cm,
        "thesis": Value::Null,
        "thesis_claim": claim,
        "criterion": "≥ 99 % detection on clear drives, no false detection (> 10 cm from the truth) anywhere, the ROI ≥ 5× faster than the full frame on clear drives, median position error < 2 cm, median heading error < 3°",
        "timing": {
            "roi_ms_per_frame": mode_json(&scores[0], |x| json!(x.ms_per_frame())),
            "full_ms_per_frame": mode_json(&scores[1], |x| json!(x.ms_per_frame())),
            "roi_speedup": { "clear": speedup(0), "occluded": speedup(1) },
            "drives_s": render_s,
            "experiment_s": started.elapsed().as_secs_f64(),
        },
    });
    let cell = |v: Option<f64>| v.map_or("–".to_string(), |v| format!("{v:.2}"));
    let mut rows = Vec::new();
    for (m, name) in [(0, "ROI 120×120"), (1, "full frame")] {
        for (k, kind) in KINDS.iter().enumerate() {
            let s = &scores[m][k];
            rows.push(vec![
                name.to_string(),
                kind.to_string(),
                s.frames.to_string(),
                format!("{:.3}", s.ms_per_frame()),
                format!("{:.2} %", s.rate() * 100.0),
                s.false_detections.to_string(),
                cell(s.position_cm(0.5)),
                cell(s.position_cm(0.95)),
                cell(s.heading_deg_median()),
                format!(
                    "{} / {} / {} / {}",
                    s.statuses[0], s.statuses[1], s.statuses[2], s.statuses[3]
                ),
            ]);
        }
    }
    let markdown = format!(
        "Table 4.9 (robot tracking), {} drive(s), every {} frame(s); the thesis prints no figures, only its claim: \"{claim}\".\n\n{}\nROI speed-up: {:.1}× clear, {:.1}× occluded (wall clock). Goal found within {} cm of its centre.\n",
        drives.len(),
        stride,
        table(
            &[
                "tracker",
                "drives",
                "frames",
                "ms/frame",
                "detected",
                "false",
                "median error cm",
                "p95 error cm",
                "median heading error °",
                "found / recovered / held / lost",
            ],
            &rows
        ),
        speedup(0),
        speedup(1),
        cell(goal_error_cm),
    );
    let mut files = Vec::new();
    if let Some(p) = picture {
        let mut png = Vec::new();
        p.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)?;
        files.push(("tracking.png".to_string(), png));
    }
    Ok(ExperimentReport {
        markdown,
        json,
        files,
    })
}
