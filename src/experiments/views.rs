//! Robot-camera views at poses spread over the maze's free space, for the dictionary and the
//! retrieval experiment.
//!
//! Free space: the body positions on a 2 cm grid over the plot (inside the workspace) at least
//! `CLEARANCE_M` from every wall's centre line plus half its thickness, flood-filled from the
//! start pose (so the plot outside a closed maze is left out). A pose is a free cell, a uniform
//! offset within it, and a uniform heading, kept only if the robot's footprint at that heading
//! clears every wall by 1 cm; the camera is the walking head pose (all joints 0) on the standing
//! body (the walk's body height and pitch, no gait motion).

use std::collections::VecDeque;

use nalgebra::Isometry3;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::render::{Gpu, Renderer, SceneState, request_device};
use crate::robot::GrayFrame;
use crate::sim::{HeadJoints, body_from_camera, world_from_body};
use crate::world::World;

use super::ExperimentError;
use super::ground_truth::optical_axis_yaw_rad;

/// Grid step of the free-space map (metres).
const CELL_M: f64 = 0.02;
/// Least distance from a body position to a wall's face for the flood fill (metres): half the
/// robot's width.
const CLEARANCE_M: f64 = 0.09;
/// Least gap between the footprint and a wall's face (metres).
const FOOTPRINT_GAP_M: f64 = 0.01;

/// A robot pose on the plot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarPose {
    /// Body x (metres).
    pub x_m: f64,
    /// Body y (metres).
    pub y_m: f64,
    /// Heading, counter-clockwise from +x (radians).
    pub yaw_rad: f64,
}

/// The free space reachable from the start, as grid cells.
#[derive(Debug, Clone)]
pub struct FreeSpace {
    cells: Vec<(f64, f64)>,
}

fn segment_point_distance(a: (f64, f64), b: (f64, f64), p: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (cx, cy) = (a.0 + t * dx, a.1 + t * dy);
    ((p.0 - cx).powi(2) + (p.1 - cy).powi(2)).sqrt()
}

/// Whether the segment a–b meets the box [x0, x1] × [y0, y1] (Liang–Barsky clipping).
fn segment_meets_box(a: (f64, f64), b: (f64, f64), x0: f64, x1: f64, y0: f64, y1: f64) -> bool {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - x0),
        (dx, x1 - a.0),
        (-dy, a.1 - y0),
        (dy, y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return false;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

impl FreeSpace {
    /// The free space of a world (module docs).
    pub fn new(world: &World) -> Self {
        let ws = &world.workspace;
        let (hx, hy) = (world.plot.length_m / 2.0, world.plot.width_m / 2.0);
        let (x0, x1) = (ws.min_x_m.max(-hx), ws.max_x_m.min(hx));
        let (y0, y1) = (ws.min_y_m.max(-hy), ws.max_y_m.min(hy));
        let nx = ((x1 - x0) / CELL_M).floor() as usize;
        let ny = ((y1 - y0) / CELL_M).floor() as usize;
        let centre = |i: usize, j: usize| {
            (
                x0 + (i as f64 + 0.5) * CELL_M,
                y0 + (j as f64 + 0.5) * CELL_M,
            )
        };
        let free: Vec<bool> = (0..nx * ny)
            .map(|k| {
                let p = centre(k % nx, k / nx);
                p.0 - x0 >= CLEARANCE_M
                    && x1 - p.0 >= CLEARANCE_M
                    && p.1 - y0 >= CLEARANCE_M
                    && y1 - p.1 >= CLEARANCE_M
                    && world.walls.iter().all(|w| {
                        segment_point_distance(w.start, w.end, p) - w.thickness_m / 2.0
                            >= CLEARANCE_M
                    })
            })
            .collect();
        // Flood fill from the free cell nearest the start.
        let s = (world.start.x_m, world.start.y_m);
        let start = (0..nx * ny).filter(|&k| free[k]).min_by(|&a, &b| {
            let (pa, pb) = (centre(a % nx, a / nx), centre(b % nx, b / nx));
            let da = (pa.0 - s.0).powi(2) + (pa.1 - s.1).powi(2);
            let db = (pb.0 - s.0).powi(2) + (pb.1 - s.1).powi(2);
            da.total_cmp(&db)
        });
        let mut seen = vec![false; nx * ny];
        let mut queue = VecDeque::new();
        if let Some(k) = start {
            seen[k] = true;
            queue.push_back(k);
        }
        while let Some(k) = queue.pop_front() {
            let (i, j) = (k % nx, k / nx);
            let mut next = Vec::with_capacity(4);
            if i > 0 {
                next.push(k - 1);
            }
            if i + 1 < nx {
                next.push(k + 1);
            }
            if j > 0 {
                next.push(k - nx);
            }
            if j + 1 < ny {
                next.push(k + nx);
            }
            for n in next {
                if free[n] && !seen[n] {
                    seen[n] = true;
                    queue.push_back(n);
                }
            }
        }
        let cells = (0..nx * ny)
            .filter(|&k| seen[k])
            .map(|k| centre(k % nx, k / nx))
            .collect();
        Self { cells }
    }

    /// Number of free cells.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Whether no cell is free (a start inside a wall).
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// A random pose in the free space whose footprint clears the walls (module docs), drawn
    /// until `accept` takes it too (at most 100,000 draws; `None` after that).
    pub fn sample(
        &self,
        world: &World,
        rng: &mut ChaCha8Rng,
        mut accept: impl FnMut(&PlanarPose) -> bool,
    ) -> Option<PlanarPose> {
        if self.cells.is_empty() {
            return None;
        }
        for _ in 0..100_000 {
            let (cx, cy) = self.cells[rng.random_range(0..self.cells.len())];
            let pose = PlanarPose {
                x_m: cx + rng.random_range(-0.5..0.5) * CELL_M,
                y_m: cy + rng.random_range(-0.5..0.5) * CELL_M,
                yaw_rad: rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
            };
            if footprint_clear(world, &pose) && accept(&pose) {
                return Some(pose);
            }
        }
        None
    }
}

/// Whether the robot's footprint at `pose` clears every wall by [`FOOTPRINT_GAP_M`].
pub fn footprint_clear(world: &World, pose: &PlanarPose) -> bool {
    let r = &world.robot;
    let (c, s) = (pose.yaw_rad.cos(), pose.yaw_rad.sin());
    let to_body = |p: (f64, f64)| {
        let (dx, dy) = (p.0 - pose.x_m, p.1 - pose.y_m);
        (c * dx + s * dy, -s * dx + c * dy)
    };
    world.walls.iter().all(|w| {
        let m = w.thickness_m / 2.0 + FOOTPRINT_GAP_M;
        let x0 = r.footprint_center_x_m - r.length_m / 2.0 - m;
        let x1 = r.footprint_center_x_m + r.length_m / 2.0 + m;
        let y = r.width_m / 2.0 + m;
        !segment_meets_box(to_body(w.start), to_body(w.end), x0, x1, -y, y)
    })
}

/// The robot camera's pose for a robot standing at `pose` with the walking head pose.
pub fn camera_at(world: &World, pose: &PlanarPose) -> Isometry3<f64> {
    world_from_body(
        pose.x_m,
        pose.y_m,
        world.robot.body_height_m,
        pose.yaw_rad,
        world.robot.body_pitch_rad,
        0.0,
    ) * body_from_camera(HeadJoints::default())
}

/// Distance between two cameras' centres (metres) and the difference of their optical axes'
/// yaw (radians, in [0, π]).
pub fn camera_offset(a: &Isometry3<f64>, b: &Isometry3<f64>) -> (f64, f64) {
    let d = (a.translation.vector - b.translation.vector).norm();
    let yaw = crate::sim::wrap_angle(optical_axis_yaw_rad(a) - optical_axis_yaw_rad(b)).abs();
    (d, yaw)
}

/// A renderer of robot-camera views on the process's graphics device.
pub struct ViewRenderer {
    gpu: Gpu,
    renderer: Renderer,
}

impl std::fmt::Debug for ViewRenderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "ViewRenderer({})", self.gpu.info.name)
    }
}

impl ViewRenderer {
    /// A renderer of `world` (texture files relative to `world_dir`).
    pub fn new(
        world: &World,
        world_dir: impl Into<crate::world::Assets>,
    ) -> Result<Self, ExperimentError> {
        let gpu = request_device()?;
        let renderer = Renderer::new(&gpu.device, &gpu.queue, world, world_dir)?;
        Ok(Self { gpu, renderer })
    }

    /// The graphics adapter's name.
    pub fn adapter(&self) -> &str {
        &self.gpu.info.name
    }

    /// The robot camera's image at a pose (time 0: the light schedule's start).
    pub fn render(
        &mut self,
        world: &World,
        pose: &PlanarPose,
    ) -> Result<GrayFrame, ExperimentError> {
        let camera = camera_at(world, pose);
        let state = SceneState {
            world_from_body: world_from_body(
                pose.x_m,
                pose.y_m,
                world.robot.body_height_m,
                pose.yaw_rad,
                world.robot.body_pitch_rad,
                0.0,
            ),
            time_s: 0.0,
        };
        Ok(self.renderer.render_robot_image(&camera, &state)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tmaze_free_space_is_the_maze_not_the_plot_around_it() {
        let world = World::load(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/tmaze.ron")).unwrap();
        let free = FreeSpace::new(&world);
        assert!(!free.is_empty());
        for &(x, y) in &free.cells {
            let in_stem = (-1.5..=0.9).contains(&x) && y.abs() <= 0.3;
            let in_bar = (0.9..=1.5).contains(&x) && y.abs() <= 1.15;
            assert!(in_stem || in_bar, "({x}, {y}) is outside the maze");
        }
        // Both arms are reached.
        assert!(free.cells.iter().any(|c| c.1 > 0.9));
        assert!(free.cells.iter().any(|c| c.1 < -0.9));
    }

    #[test]
    fn footprints_against_a_wall_are_refused() {
        let world = World::load(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/tmaze.ron")).unwrap();
        // Across the stem (0.6 m wide), the 0.32 m robot fits; 0.12 m from the wall, it does not.
        let ok = PlanarPose {
            x_m: 0.0,
            y_m: 0.0,
            yaw_rad: std::f64::consts::FRAC_PI_2,
        };
        assert!(footprint_clear(&world, &ok));
        let bad = PlanarPose { y_m: 0.12, ..ok };
        assert!(!footprint_clear(&world, &bad));
    }
}
