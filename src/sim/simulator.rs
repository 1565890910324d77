//! The simulated ERS-7 in its world: physics, walk, head and sensors advanced together on a
//! fixed step, every random source seeded from the episode's seed.
//!
//! One physics step (1/240 s by default):
//!
//! ```text
//!   walk.update ─▶ body-frame velocity ─▶ rotate by yaw ─▶ rapier step (walls slide it) ─▶
//!   head.update ─▶ accelerometer's finite difference ─▶ IR channels that are due (ray casts)
//! ```
//!
//! A camera frame is `physics.steps_per_frame` steps (8 by default, 30 Hz); the accelerometer is
//! read once per frame, from the body's mean acceleration over the frame. The reported body frame ([`Simulator::world_from_body`]) is the rigid
//! body's planar pose with the walk's pitch (positive nose down, 12° by default, walk.prm
//! `body_angle`), raised to the walk's body height, plus the gait's bob, sway and roll.

use nalgebra::{Isometry3, Point3, Vector3};

use super::head::Head;
use super::kinematics::{
    CHEST_IR_DOWN_RAD, CHEST_IR_IN_BODY_M, FAR_IR_IN_NOD_M, HeadJoints, NEAR_IR_IN_NOD_M,
    body_from_camera, body_from_head, world_from_body,
};
use super::noise::NoiseStream;
use super::physics::Physics;
use super::sensors::{Accelerometer, GRAVITY_M_PER_S2, IrChannel};
use super::walk::WalkEngine;
use crate::robot::{GroundTruth, HeadAngles, HeadCommand, IrReadings, Observation, WalkCommand};
use crate::world::{InvalidField, World};

/// Why a simulator could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The world fails the loader's semantic checks (a world built or changed in code).
    #[error("invalid world: {0}")]
    InvalidWorld(InvalidField),
}

// By hand, not `#[from]`: that would also make the field the error's source, and a report of the
// chain would print it twice.
impl From<InvalidField> for SimError {
    fn from(e: InvalidField) -> Self {
        SimError::InvalidWorld(e)
    }
}

/// The simulated robot in its world. See the module documentation.
#[derive(Debug)]
pub struct Simulator {
    world: World,
    seed: u64,
    physics: Physics,
    walk: WalkEngine,
    head: Head,
    near: IrChannel,
    far: IrChannel,
    chest: IrChannel,
    accel: Accelerometer,
    accel_reading: [f32; 3],
    /// Physics steps taken since the start.
    steps: u64,
    /// The body's world-frame planar acceleration averaged over the last frame (m/s²).
    accel_world: (f64, f64),
    start_pose: (f64, f64, f64),
}

impl Simulator {
    /// A robot standing at the world's start pose, perturbed (uniformly within
    /// `start.perturb_*`) from `seed`; every bias and noise source of the episode is drawn from
    /// `seed` too. Frame 0, t = 0, sensors already read.
    pub fn new(world: &World, seed: u64) -> Result<Simulator, SimError> {
        world.validate()?;
        let s = &world.start;
        let mut start_rng = NoiseStream::new(seed, "start_pose");
        let x = s.x_m + start_rng.uniform_symmetric(s.perturb_xy_m);
        let y = s.y_m + start_rng.uniform_symmetric(s.perturb_xy_m);
        let yaw = wrap_angle(s.yaw_rad + start_rng.uniform_symmetric(s.perturb_yaw_rad));
        let sensors = &world.sensors;
        let mut sim = Simulator {
            physics: Physics::new(world, x, y, yaw),
            walk: WalkEngine::new(&world.walk, &world.walk_noise, seed),
            head: Head::new(&world.head),
            near: IrChannel::new(&sensors.near, seed, "ir_near", sensors.near.period_s),
            // The head's one unit alternates between its channels: far half a period later.
            far: IrChannel::new(&sensors.far, seed, "ir_far", sensors.far.period_s / 2.0),
            chest: IrChannel::new(&sensors.chest, seed, "ir_chest", sensors.chest.period_s),
            accel: Accelerometer::new(sensors.accel_sigma_m_per_s2, seed),
            accel_reading: [0.0; 3],
            steps: 0,
            accel_world: (0.0, 0.0),
            start_pose: (x, y, yaw),
            world: world.clone(),
            seed,
        };
        sim.measure_ir([true; 3]);
        sim.read_accelerometer();
        Ok(sim)
    }

    /// The world being simulated.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The episode's seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The perturbed start pose (x, y, yaw) the episode began at.
    pub fn start_pose(&self) -> (f64, f64, f64) {
        self.start_pose
    }

    /// The walk engine (its last command, its velocity, the episode's walk errors).
    pub fn walk(&self) -> &WalkEngine {
        &self.walk
    }

    /// Takes a walk command as Tekkotsu's walk server does: clamps each value to [−1, 1], scales
    /// it by the walk's maxima and restarts the 3 s dead-man timer.
    pub fn apply_walk(&mut self, cmd: WalkCommand) {
        let now = self.time_s();
        self.walk.command(cmd, now);
    }

    /// Takes a head command as the head server does: decodes the wire values and clamps the
    /// targets to the joint limits; the joints then move at the head pointer's speeds.
    pub fn apply_head(&mut self, cmd: HeadCommand) {
        self.head.command(cmd);
    }

    /// Advances one camera frame (`physics.steps_per_frame` physics steps).
    pub fn step_frame(&mut self) {
        let (vx0, vy0) = self.physics.velocity();
        let steps = self.world.physics.steps_per_frame;
        for _ in 0..steps {
            self.step_physics();
        }
        let (vx1, vy1) = self.physics.velocity();
        let frame_s = steps as f64 * self.world.physics.timestep_s;
        self.accel_world = ((vx1 - vx0) / frame_s, (vy1 - vy0) / frame_s);
        self.read_accelerometer();
    }

    /// Camera frames completed since the start.
    pub fn frame(&self) -> u32 {
        (self.steps / self.world.physics.steps_per_frame as u64) as u32
    }

    /// Simulated time since the start (seconds).
    pub fn time_s(&self) -> f64 {
        self.steps as f64 * self.world.physics.timestep_s
    }

    /// What the robot's link carries now (no camera image: the renderer adds it).
    pub fn observation(&self) -> Observation {
        let j = self.head.joints();
        Observation {
            frame: self.frame(),
            timestamp_ms: (self.time_s() * 1000.0).round() as u32,
            head: HeadAngles {
                tilt_rad: j.tilt_rad as f32,
                pan_rad: j.pan_rad as f32,
                nod_rad: j.nod_rad as f32,
            },
            ir: IrReadings {
                near_mm: self.near.reading_mm(),
                far_mm: self.far.reading_mm(),
                chest_mm: self.chest.reading_mm(),
            },
            accel_m_per_s2: self.accel_reading,
            image: None,
        }
    }

    /// The robot's true pose and contacts.
    pub fn ground_truth(&self) -> GroundTruth {
        let (x, y, yaw) = self.physics.pose();
        GroundTruth {
            x_m: x,
            y_m: y,
            yaw_rad: yaw,
            in_contact: self.physics.touching(),
            contact_onsets: self.physics.touch_onsets(),
        }
    }

    /// The body frame (x forward, y left, z up) in the world: the planar pose at the walk's body
    /// height, pitched nose down by the walk's body angle, with the gait's bob, sway and roll.
    pub fn world_from_body(&self) -> Isometry3<f64> {
        let (x, y, yaw) = self.physics.pose();
        let o = self.walk.gait().offset(self.walk.params());
        let (c, s) = (libm::cos(yaw), libm::sin(yaw));
        let r = &self.world.robot;
        world_from_body(
            x - s * o.sway_m,
            y + c * o.sway_m,
            r.body_height_m + o.bob_m,
            yaw,
            r.body_pitch_rad,
            o.roll_rad,
        )
    }

    /// The robot camera in the world, as a computer-vision frame (+z optical axis, +x image
    /// right, +y image down), with the head joints and the gait's motion.
    pub fn world_from_camera(&self) -> Isometry3<f64> {
        self.world_from_body() * body_from_camera(self.head.joints())
    }

    /// The head joints' encoder angles.
    pub fn head_joints(&self) -> HeadJoints {
        self.head.joints()
    }

    /// Teleports the robot (for tests and experiments): its body stops, the walk keeps its
    /// command, the IR sensors read the new surroundings at once.
    pub fn set_pose(&mut self, x_m: f64, y_m: f64, yaw_rad: f64) {
        self.physics.set_pose(x_m, y_m, yaw_rad);
        self.accel_world = (0.0, 0.0);
        self.measure_ir([true; 3]);
    }

    /// Signed distance between the robot's collider and the nearest wall (metres; negative
    /// when they overlap, which the contact solver must never let happen).
    pub fn wall_clearance_m(&self) -> f64 {
        self.physics.wall_clearance_m()
    }

    /// One physics step (`physics.timestep_s`). [`step_frame`](Self::step_frame) is
    /// `steps_per_frame` of these plus the frame's accelerometer reading; this one is for tests
    /// that look between frames. [`frame`](Self::frame) counts whole frames of steps.
    pub fn step_physics(&mut self) {
        let dt = self.world.physics.timestep_s;
        let now = (self.steps + 1) as f64 * dt;
        let v = self.walk.update(dt, now);
        let (_, _, yaw) = self.physics.pose();
        let (c, s) = (libm::cos(yaw), libm::sin(yaw));
        self.physics.step(
            c * v.forward_m_per_s - s * v.strafe_m_per_s,
            s * v.forward_m_per_s + c * v.strafe_m_per_s,
            v.turn_rad_per_s,
        );
        self.steps += 1;
        self.head.update(dt);
        let now = self.time_s();
        let due = [
            self.near.take_due(now),
            self.far.take_due(now),
            self.chest.take_due(now),
        ];
        self.measure_ir(due);
    }

    /// Origins and beam directions (world frame) of the near, far and chest IR sensors.
    fn ir_rays(&self) -> [(Point3<f64>, Vector3<f64>); 3] {
        let body = self.world_from_body();
        let head = body * body_from_head(self.head.joints());
        let head_axis = head.rotation * Vector3::x();
        let chest_dir = body.rotation
            * Vector3::new(
                libm::cos(CHEST_IR_DOWN_RAD),
                0.0,
                -libm::sin(CHEST_IR_DOWN_RAD),
            );
        [
            (head * Point3::from(NEAR_IR_IN_NOD_M), head_axis),
            (head * Point3::from(FAR_IR_IN_NOD_M), head_axis),
            (body * Point3::from(CHEST_IR_IN_BODY_M), chest_dir),
        ]
    }

    /// Measures the near, far and chest IR sensors whose `due` flag (in that order) is set.
    fn measure_ir(&mut self, due: [bool; 3]) {
        if !due.contains(&true) {
            return;
        }
        let rays = self.ir_rays();
        let sensors = [&mut self.near, &mut self.far, &mut self.chest];
        for ((sensor, ray), due) in sensors.into_iter().zip(&rays).zip(due) {
            if due {
                let d = self.physics.cast_ray(ray.0, ray.1, sensor.cast_range_m());
                sensor.measure(d);
            }
        }
    }

    /// Reads the accelerometer: specific force (acceleration minus gravity) in the body frame,
    /// from the body's acceleration averaged over the frame (a low-pass: the contact solver's
    /// step-to-step jitter is no signal) plus the gait's bob and sway accelerations now.
    fn read_accelerometer(&mut self) {
        let body = self.world_from_body();
        let (_, _, yaw) = self.physics.pose();
        let o = self.walk.gait().offset(self.walk.params());
        let (c, s) = (libm::cos(yaw), libm::sin(yaw));
        let accel_world = Vector3::new(
            self.accel_world.0 - s * o.sway_accel_m_per_s2,
            self.accel_world.1 + c * o.sway_accel_m_per_s2,
            o.bob_accel_m_per_s2,
        );
        let specific_force = accel_world + Vector3::new(0.0, 0.0, GRAVITY_M_PER_S2);
        self.accel_reading = self.accel.measure(body.rotation.inverse() * specific_force);
    }
}

/// Wraps an angle to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let mut r = libm::fmod(a, TAU);
    if r <= -PI {
        r += TAU;
    } else if r > PI {
        r -= TAU;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    fn empty_world() -> World {
        World::from_ron_str(
            &std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/empty.ron"))
                .unwrap(),
            std::path::Path::new("worlds/empty.ron"),
        )
        .unwrap()
    }

    #[test]
    fn wrap_angle_lands_in_the_half_open_interval() {
        use std::f64::consts::PI;
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
        assert!((wrap_angle(-5.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
    }

    #[test]
    fn a_standing_robot_feels_gravity_tilted_by_the_walk_pitch() {
        let world = empty_world().without_noise();
        let mut sim = Simulator::new(&world, 0).unwrap();
        sim.step_frame();
        let [b, l, d] = sim.observation().accel_m_per_s2;
        let pitch = world.robot.body_pitch_rad;
        assert!(
            (b as f64 - GRAVITY_M_PER_S2 * pitch.sin()).abs() < 1e-3,
            "{b}"
        );
        assert!(l.abs() < 1e-4);
        assert!(
            (d as f64 + GRAVITY_M_PER_S2 * pitch.cos()).abs() < 1e-3,
            "{d}"
        );
        let (roll, pitch_est) = sim.observation().gravity_roll_pitch_rad();
        assert!(roll.abs() < 1e-4);
        assert!((pitch_est as f64 - pitch).abs() < 1e-4);
    }

    #[test]
    fn frames_advance_time_by_the_camera_period() {
        let mut sim = Simulator::new(&empty_world(), 1).unwrap();
        assert_eq!((sim.frame(), sim.observation().timestamp_ms), (0, 0));
        for _ in 0..30 {
            sim.step_frame();
        }
        assert_eq!(sim.frame(), 30);
        assert!((sim.time_s() - 1.0).abs() < 1e-9);
        assert_eq!(sim.observation().timestamp_ms, 1000);
    }

    #[test]
    fn the_camera_follows_the_body_pitch_and_the_head() {
        let world = empty_world().without_noise();
        let mut sim = Simulator::new(&world, 0).unwrap();
        let axis = sim.world_from_camera().rotation * Vector3::z();
        // Level head on a nose-down body: the camera looks 12° down.
        assert!((axis.z + world.robot.body_pitch_rad.sin()).abs() < 1e-9);
        sim.apply_head(HeadCommand::from_angles_rad(0.0, 0.5, 0.0));
        for _ in 0..30 {
            sim.step_frame();
        }
        let axis = sim.world_from_camera().rotation * Vector3::z();
        assert!(axis.y > 0.4, "pan > 0 looks left: {axis:?}");
    }
}
