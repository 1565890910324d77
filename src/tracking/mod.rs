//! The zenith tracker (thesis §2.5, §3.4, Figure 3.10): where the robot and the goal are in the
//! overhead camera's image, for the reward.
//!
//! It takes any RGB frame of the world's zenith camera size (480×360), rendered or from a
//! webcam, so the same code runs in the lab on the real overhead camera. The learning's reward
//! comes from it, never from the simulator's ground truth (which only scores it).
//!
//! ```text
//!   frame ─▶ search window: the 120×120 ROI around the last robot position, else the whole frame
//!         ─▶ segment: HSV, importance image, red/blue hue bands, connected components, regions
//!         ─▶ markers: area filter, distance filter ─▶ robot pair (red rear, blue head) | goal square
//!         ─▶ anti-error layer: pair ─▶ found | biggest red + blue near the last ─▶ recovered
//!                               | the last position while the uncertainty grows ─▶ held | lost
//!         ─▶ Track: body origin (each patch back-projected at its own height), heading, goal,
//!                   distance, ϕ ∈ [0, π], inside the workspace, status
//! ```
//!
//! Departures from the thesis: the outputs correct the perspective (§3.4 judged it "not enough
//! severe"; at the plot's edge a floor-plane projection is off by about 9 cm); the anti-error
//! layer's fallback must still find a red and a blue region at roughly the marker's spacing
//! (one colour alone gives no heading); a frame in which neither the ROI nor the whole image
//! shows a pair holds the last position for at most `max_uncertainty_m / uncertainty_growth_m`
//! frames. The goal is searched on whole frames until found, then kept for the episode.
//!
//! This module depends on `world` and images only.

mod annotate;
mod geometry;
mod markers;
mod segment;

pub use annotate::annotate;
pub use geometry::{PlotPoint, ZenithGeometry};
pub use markers::{GoalFix, MarkerPair, find_goal, find_marker, recover_marker};
pub use segment::{MarkerColour, Region, Segmenter, Window};

pub use crate::world::TrackerParams;

use crate::world::{Workspace, World};

/// What the tracker made of a frame (thesis §3.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum TrackStatus {
    /// The marker's red–blue pair was found (a detection).
    Found,
    /// The pair was not found, but the biggest red and blue regions near the last position were
    /// taken for it (the anti-error layer; a detection).
    Recovered,
    /// Nothing usable was seen: the last detection is repeated while its uncertainty grows (not
    /// a detection).
    Held,
    /// The robot is not in the image (or the frame was unusable): no position at all, never a
    /// guess.
    Lost,
}

impl TrackStatus {
    /// `"found"`, `"recovered"`, `"held"` or `"lost"` (the JSON's and the logs' spelling).
    pub fn as_str(&self) -> &'static str {
        match self {
            TrackStatus::Found => "found",
            TrackStatus::Recovered => "recovered",
            TrackStatus::Held => "held",
            TrackStatus::Lost => "lost",
        }
    }

    /// Whether the status is a detection (`found` or `recovered`).
    pub fn is_detection(&self) -> bool {
        matches!(self, TrackStatus::Found | TrackStatus::Recovered)
    }
}

impl std::fmt::Display for TrackStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The robot as tracked: its body origin (Tekkotsu's base frame, as `trajectory.csv`'s
/// `x_m, y_m`) in the image and on the plot, and its heading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotTrack {
    /// The body origin's image position u (pixels): the origin, at its height above the plot,
    /// projected through the zenith camera.
    pub x_px: f64,
    /// The body origin's image position v (pixels).
    pub y_px: f64,
    /// The body origin's world x (metres).
    pub x_m: f64,
    /// The body origin's world y (metres).
    pub y_m: f64,
    /// Heading, counter-clockwise from +x (radians, in (−π, π]).
    pub heading_rad: f64,
}

/// The goal landmark as tracked: its centre in the image and on the plot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalTrack {
    /// Centre u (pixels).
    pub x_px: f64,
    /// Centre v (pixels).
    pub y_px: f64,
    /// Centre world x (metres).
    pub x_m: f64,
    /// Centre world y (metres).
    pub y_m: f64,
}

/// The tracker's output for one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Track {
    /// What the tracker made of the frame.
    pub status: TrackStatus,
    /// The robot (`None` when lost).
    pub robot: Option<RobotTrack>,
    /// The goal (`None` until found in an episode).
    pub goal: Option<GoalTrack>,
    /// Distance from the body origin to the goal's centre (metres), with both known.
    pub distance_m: Option<f64>,
    /// The angle ϕ ∈ [0, π] between the heading and the line from the robot to the goal
    /// (thesis Figure 3.10), with both known.
    pub phi_rad: Option<f64>,
    /// Whether the body origin lies inside the world's workspace, with the robot known.
    pub in_workspace: Option<bool>,
}

impl Track {
    /// A track with the robot lost and the goal as given.
    pub fn lost(goal: Option<GoalTrack>) -> Track {
        Track {
            status: TrackStatus::Lost,
            robot: None,
            goal,
            distance_m: None,
            phi_rad: None,
            in_workspace: None,
        }
    }

    /// A track of `robot` (with `status`) and `goal`, its derived fields computed.
    pub fn of(
        status: TrackStatus,
        robot: RobotTrack,
        goal: Option<GoalTrack>,
        workspace: &Workspace,
    ) -> Track {
        let (distance_m, phi_rad) = match goal {
            Some(g) => {
                let (dx, dy) = (g.x_m - robot.x_m, g.y_m - robot.y_m);
                let bearing = libm::atan2(dy, dx);
                (
                    Some((dx * dx + dy * dy).sqrt()),
                    Some(wrap_angle(bearing - robot.heading_rad).abs()),
                )
            }
            None => (None, None),
        };
        Track {
            status,
            robot: Some(robot),
            goal,
            distance_m,
            phi_rad,
            in_workspace: Some(workspace.contains(robot.x_m, robot.y_m)),
        }
    }

    /// The JSON of `aibo-nav track`: `robot` (`{x_px, y_px, x_m, y_m, heading_deg}` or `null`),
    /// `goal` (`{x_px, y_px, x_m, y_m}` or `null`), `distance_m`, `phi_deg`, `in_workspace`,
    /// `status`. Pixels rounded to 0.01, metres to 0.1 mm, degrees to 0.01.
    pub fn to_json(&self) -> serde_json::Value {
        // Dividing by the power of ten (not multiplying by its inverse) keeps the shortest
        // decimal form: 1.1984, not 1.1984000000000001.
        let r = |v: f64, per_unit: f64| (v * per_unit).round() / per_unit;
        let px = |v: f64| r(v, 100.0);
        let m = |v: f64| r(v, 10_000.0);
        let deg = |v: f64| r(v.to_degrees(), 100.0);
        serde_json::json!({
            "robot": self.robot.map(|t| serde_json::json!({
                "x_px": px(t.x_px), "y_px": px(t.y_px), "x_m": m(t.x_m), "y_m": m(t.y_m),
                "heading_deg": deg(t.heading_rad),
            })),
            "goal": self.goal.map(|g| serde_json::json!({
                "x_px": px(g.x_px), "y_px": px(g.y_px), "x_m": m(g.x_m), "y_m": m(g.y_m),
            })),
            "distance_m": self.distance_m.map(m),
            "phi_deg": self.phi_rad.map(deg),
            "in_workspace": self.in_workspace,
            "status": self.status.as_str(),
        })
    }
}

/// An angle wrapped to (−π, π].
fn wrap_angle(a: f64) -> f64 {
    let w = a.rem_euclid(std::f64::consts::TAU);
    if w > std::f64::consts::PI {
        w - std::f64::consts::TAU
    } else {
        w
    }
}

/// Why the tracker cannot be built, or cannot use a frame.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrackerError {
    /// A parameter is unusable.
    #[error("tracker.{field}: {message}")]
    Invalid {
        /// The field of the world's `tracker` (or `zenith_camera`) section.
        field: &'static str,
        /// What is wrong.
        message: String,
    },
    /// The frame is not of the zenith camera's size.
    #[error("a {found_width}×{found_height} frame, but the zenith camera is {width}×{height}")]
    FrameSize {
        /// The camera's width.
        width: u32,
        /// The camera's height.
        height: u32,
        /// The frame's width.
        found_width: u32,
        /// The frame's height.
        found_height: u32,
    },
}

/// The zenith tracker of one world: its parameters, the camera model, and what it remembers
/// within an episode (the goal, the last detection, the uncertainty).
#[derive(Debug, Clone)]
pub struct Tracker {
    params: TrackerParams,
    geometry: ZenithGeometry,
    workspace: Workspace,
    segmenter: Segmenter,
    goal: Option<GoalTrack>,
    /// The last detection and where it was.
    last: Option<RobotTrack>,
    uncertainty_m: f64,
    /// The window searched first in the last frame (the ROI), if any.
    roi: Option<Window>,
}

impl Tracker {
    /// The tracker of `world` (its `tracker` section, zenith camera, robot marker, goal pattern
    /// and workspace).
    pub fn new(world: &World) -> Result<Tracker, TrackerError> {
        let p = &world.tracker;
        let invalid = |field, message: &str| TrackerError::Invalid {
            field,
            message: message.to_string(),
        };
        if world.zenith_camera.width == 0 || world.zenith_camera.height == 0 {
            return Err(invalid("zenith_camera", "the image has no pixels"));
        }
        if p.roi_width_px == 0 || p.roi_height_px == 0 {
            return Err(invalid(
                "roi_width_px",
                "the region of interest has no pixels",
            ));
        }
        if p.uncertainty_growth_m.is_nan() || p.uncertainty_growth_m <= 0.0 {
            return Err(invalid("uncertainty_growth_m", "must be positive"));
        }
        if !(p.area_ratio.0 > 0.0 && p.area_ratio.1 > p.area_ratio.0) {
            return Err(invalid(
                "area_ratio",
                "must be an increasing pair of positive fractions",
            ));
        }
        Ok(Tracker {
            params: p.clone(),
            geometry: ZenithGeometry::new(world),
            workspace: world.workspace.clone(),
            segmenter: Segmenter::new(p),
            goal: None,
            last: None,
            uncertainty_m: 0.0,
            roi: None,
        })
    }

    /// A new episode: forgets the ROI, the goal and the last detection.
    pub fn reset(&mut self) {
        self.goal = None;
        self.last = None;
        self.uncertainty_m = 0.0;
        self.roi = None;
    }

    /// Tracks one frame; a frame of the wrong size gives a `lost` track (and changes nothing).
    pub fn track(&mut self, frame: &image::RgbImage) -> Track {
        self.try_track(frame)
            .unwrap_or_else(|_| Track::lost(self.goal))
    }

    /// Tracks one frame, or says why it cannot be used.
    pub fn try_track(&mut self, frame: &image::RgbImage) -> Result<Track, TrackerError> {
        let g = &self.geometry;
        if frame.dimensions() != (g.width, g.height) {
            return Err(TrackerError::FrameSize {
                width: g.width,
                height: g.height,
                found_width: frame.width(),
                found_height: frame.height(),
            });
        }
        Ok(self.track_frame(frame))
    }

    fn track_frame(&mut self, frame: &image::RgbImage) -> Track {
        let (w, h) = (self.geometry.width, self.geometry.height);
        let p = &self.params;
        let last_origin = self.last.map(|t| PlotPoint {
            x_m: t.x_m,
            y_m: t.y_m,
        });
        let reach_m = (p.roi_width_px.min(p.roi_height_px) as f64 / 2.0)
            / self.geometry.pixels_per_m(self.geometry.body_height_m);
        // 1. The region of interest around the last detection (once the goal is known: until
        //    then every frame is searched whole for it).
        self.roi = match (p.use_roi, self.last, self.goal) {
            (true, Some(t), Some(_)) => Some(Window::centred(
                t.x_px,
                t.y_px,
                p.roi_width_px,
                p.roi_height_px,
                w,
                h,
            )),
            _ => None,
        };
        let mut result: Option<(TrackStatus, MarkerPair)> = None;
        if let Some(roi) = self.roi {
            let regions = self.segmenter.regions(frame, roi);
            result = find_marker(p, &self.geometry, &regions, last_origin)
                .map(|m| (TrackStatus::Found, m))
                .or_else(|| {
                    let last = last_origin?;
                    recover_marker(p, &self.geometry, &regions, last, reach_m)
                        .map(|m| (TrackStatus::Recovered, m))
                });
        }
        // 2. The whole frame: the first frames, the goal's search, and the fallback.
        if result.is_none() {
            let regions = self.segmenter.regions(frame, Window::full(w, h));
            if self.goal.is_none() {
                self.goal = find_goal(p, &self.geometry, &regions).map(|f| GoalTrack {
                    x_px: f.u,
                    y_px: f.v,
                    x_m: f.centre.x_m,
                    y_m: f.centre.y_m,
                });
            }
            result = find_marker(p, &self.geometry, &regions, last_origin)
                .map(|m| (TrackStatus::Found, m))
                .or_else(|| {
                    // The ROI already had its chance to recover.
                    if self.roi.is_some() {
                        return None;
                    }
                    let last = last_origin?;
                    recover_marker(p, &self.geometry, &regions, last, reach_m)
                        .map(|m| (TrackStatus::Recovered, m))
                });
        }
        // 3. The anti-error layer's last resort: hold, then lose.
        match result {
            Some((status, m)) => {
                let (x_px, y_px) =
                    self.geometry
                        .project(m.origin.x_m, m.origin.y_m, self.geometry.body_height_m);
                let robot = RobotTrack {
                    x_px,
                    y_px,
                    x_m: m.origin.x_m,
                    y_m: m.origin.y_m,
                    heading_rad: m.heading_rad,
                };
                self.last = Some(robot);
                self.uncertainty_m = 0.0;
                Track::of(status, robot, self.goal, &self.workspace)
            }
            None => match self.last {
                Some(robot)
                    if self.uncertainty_m + p.uncertainty_growth_m
                        <= p.max_uncertainty_m + 1e-12 =>
                {
                    self.uncertainty_m += p.uncertainty_growth_m;
                    Track::of(TrackStatus::Held, robot, self.goal, &self.workspace)
                }
                _ => {
                    self.last = None;
                    self.uncertainty_m = 0.0;
                    Track::lost(self.goal)
                }
            },
        }
    }

    /// The window searched first in the last frame (the ROI around the last detection), or
    /// `None` where the whole frame was searched first.
    pub fn roi(&self) -> Option<Window> {
        self.roi
    }

    /// The uncertainty of a held position (metres; 0 after a detection).
    pub fn uncertainty_m(&self) -> f64 {
        self.uncertainty_m
    }

    /// The camera model and marker geometry the tracker measures with.
    pub fn geometry(&self) -> &ZenithGeometry {
        &self.geometry
    }

    /// The tracker's parameters.
    pub fn params(&self) -> &TrackerParams {
        &self.params
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn world() -> World {
        World::load(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/empty.ron")).unwrap()
    }

    /// Paints a square of `side_px` turned by `yaw_rad` (on screen: counter-clockwise) centred on
    /// (u, v): the pixels whose centres lie inside.
    fn square(
        img: &mut image::RgbImage,
        (u, v): (f64, f64),
        side_px: f64,
        yaw_rad: f64,
        rgb: [u8; 3],
    ) {
        let (c, s) = (yaw_rad.cos(), yaw_rad.sin());
        let h = side_px / 2.0;
        for j in 0..img.height() {
            for i in 0..img.width() {
                let (du, dv) = (i as f64 + 0.5 - u, j as f64 + 0.5 - v);
                // Into the square's frame (v down, so the screen angle flips).
                let (a, b) = (c * du - s * dv, s * du + c * dv);
                if a.abs() <= h && b.abs() <= h {
                    img.put_pixel(i, j, image::Rgb(rgb));
                }
            }
        }
    }

    /// A grey frame with the marker of a robot at (x, y, yaw) painted where the geometry puts it.
    fn synthetic(g: &ZenithGeometry, x: f64, y: f64, yaw: f64) -> image::RgbImage {
        let mut img = image::RgbImage::from_pixel(g.width, g.height, image::Rgb([90, 110, 80]));
        let (red, blue) = g.patches_of_body(x, y, yaw);
        square(&mut img, red, g.red_area_px.sqrt(), yaw, [220, 20, 20]);
        square(&mut img, blue, g.blue_area_px.sqrt(), yaw, [20, 30, 220]);
        img
    }

    #[test]
    fn painted_markers_are_found_within_a_pixel_and_three_degrees() {
        let w = world();
        let mut tracker = Tracker::new(&w).unwrap();
        let g = tracker.geometry().clone();
        for (x, y, yaw) in [
            (0.0, 0.0, 0.3),
            (1.5, -1.1, -2.0),
            (-1.4, 1.0, 2.9),
            (0.4, 0.2, -0.7),
        ] {
            tracker.reset();
            let track = tracker.track(&synthetic(&g, x, y, yaw));
            assert_eq!(track.status, TrackStatus::Found);
            let r = track.robot.unwrap();
            let (u, v) = g.project(x, y, g.body_height_m);
            assert!(
                ((r.x_px - u).powi(2) + (r.y_px - v).powi(2)).sqrt() < 1.0,
                "{r:?}"
            );
            assert!(
                wrap_angle(r.heading_rad - yaw).abs() < 3f64.to_radians(),
                "{r:?}"
            );
            assert!(track.goal.is_none(), "no goal painted");
        }
    }

    #[test]
    fn the_roi_follows_the_robot_and_ignores_a_second_marker_elsewhere() {
        let w = world();
        let mut tracker = Tracker::new(&w).unwrap();
        let g = tracker.geometry().clone();
        // Paint the goal too, so the tracker moves on to its ROI after the first frame.
        let mut first = synthetic(&g, -1.0, 0.0, 0.0);
        let cell = (g.goal_cell_area_px).sqrt();
        let (gu, gv) = g.project(w.goal.x_m, w.goal.y_m, crate::world::GOAL_HEIGHT_M);
        for (ci, cj, rgb) in [
            (0, 0, [230, 10, 10]),
            (1, 1, [230, 10, 10]),
            (1, 0, [10, 10, 230]),
            (0, 1, [10, 10, 230]),
        ] {
            // Cell (i, j) at −x, −y first: image u grows with x, v shrinks with y.
            let centre = (gu + (ci as f64 - 0.5) * cell, gv - (cj as f64 - 0.5) * cell);
            square(&mut first, centre, cell - 0.01, 0.0, rgb);
        }
        let t0 = tracker.track(&first);
        assert!(t0.goal.is_some(), "{t0:?}");
        assert_eq!(tracker.roi(), None, "the first frame is searched whole");
        // Next frame: the robot moved 2 cm; a second marker far away does not pull it there.
        let mut next = synthetic(&g, -0.98, 0.0, 0.0);
        let (r2, b2) = g.patches_of_body(1.0, -0.8, 1.0);
        square(&mut next, r2, g.red_area_px.sqrt(), 1.0, [220, 20, 20]);
        square(&mut next, b2, g.blue_area_px.sqrt(), 1.0, [20, 30, 220]);
        let t1 = tracker.track(&next);
        let roi = tracker.roi().expect("an ROI after a detection");
        assert_eq!((roi.width, roi.height), (120, 120));
        assert_eq!(t1.status, TrackStatus::Found);
        assert!((t1.robot.unwrap().x_m + 0.98).abs() < 0.01, "{t1:?}");
        assert!(t1.goal.is_some(), "the goal is kept");
    }

    #[test]
    fn a_half_hidden_patch_is_recovered_and_nothing_at_all_is_held_then_lost() {
        let w = world();
        let mut tracker = Tracker::new(&w).unwrap();
        let g = tracker.geometry().clone();
        assert_eq!(
            tracker.track(&synthetic(&g, 0.0, 0.0, 0.0)).status,
            TrackStatus::Found
        );
        // Grey over the red patch's rear 70 %: too small for the area filter.
        let mut img = synthetic(&g, 0.0, 0.0, 0.0);
        let (red, _) = g.patches_of_body(0.0, 0.0, 0.0);
        let side = g.red_area_px.sqrt();
        square(
            &mut img,
            (red.0 - side / 4.0, red.1),
            side * 0.9,
            0.0,
            [90, 90, 90],
        );
        let t = tracker.track(&img);
        assert_eq!(t.status, TrackStatus::Recovered, "{t:?}");
        assert!(t.robot.unwrap().x_m.abs() < 0.03);
        let empty = image::RgbImage::from_pixel(g.width, g.height, image::Rgb([90, 110, 80]));
        let statuses: Vec<TrackStatus> = (0..12).map(|_| tracker.track(&empty).status).collect();
        assert!(
            statuses[..10].iter().all(|s| *s == TrackStatus::Held),
            "{statuses:?}"
        );
        assert_eq!(statuses[10], TrackStatus::Lost);
        assert!((tracker.uncertainty_m()).abs() < 1e-12);
    }

    #[test]
    fn the_same_frames_give_the_same_tracks_bit_for_bit() {
        let w = world();
        let g = ZenithGeometry::new(&w);
        let frames: Vec<image::RgbImage> = (0..5)
            .map(|k| synthetic(&g, -0.5 + 0.013 * k as f64, 0.1, 0.2 * k as f64))
            .collect();
        let run = || {
            let mut t = Tracker::new(&w).unwrap();
            frames
                .iter()
                .map(|f| t.track(f).to_json().to_string())
                .collect::<Vec<_>>()
        };
        assert_eq!(run(), run());
        let json = Tracker::new(&w).unwrap().track(&frames[0]).to_json();
        let keys: Vec<&str> = json
            .as_object()
            .unwrap()
            .keys()
            .map(|k| k.as_str())
            .collect();
        assert_eq!(
            keys,
            [
                "distance_m",
                "goal",
                "in_workspace",
                "phi_deg",
                "robot",
                "status"
            ]
        );
        assert_eq!(json["status"], "found");
        assert!(json["goal"].is_null() && json["distance_m"].is_null());
        for key in ["x_px", "y_px", "x_m", "y_m", "heading_deg"] {
            assert!(json["robot"][key].is_f64(), "{key}: {json}");
        }
    }
}
