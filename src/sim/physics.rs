//! The rigid-body world: rapier3d with `enhanced-determinism`, fixed step, fixed insertion order.
//!
//! ```text
//!   static:  lab floor (z = −plot_height) · plot (top at z = 0) · walls[0..n] in file order
//!   dynamic: the robot, last: one box (length × width × trunk height) at body height
//! ```
//!
//! The robot is a dynamic body kept upright: rotations about x and y and translation along z are
//! locked and gravity does not act on it, so it moves in the plane at the walk's body height
//! (legs are not simulated; the footprint box stands in for them). Each step the walk engine's
//! velocity becomes the body's velocity target and rapier's contact solver removes what a wall
//! forbids, so the robot slides along walls. The robot's collider carries a contact skin: the
//! solver keeps the two shapes that far apart, so the geometric shapes never overlap (small steps
//! make tunnelling impossible at walking speed: 0.7 mm per step against 20 mm walls).
//!
//! The walk pitch and the gait's roll, bob and sway are not applied to the collider: they are
//! part of the body frame the simulator reports (`Simulator::world_from_body`).
//!
//! Floors do not collide with anything; they are there for the IR sensors' ray casts, which test
//! every static collider in insertion order (a handful of boxes: cheaper than a broad phase, and
//! usable before the first step).

use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;

use crate::world::World;

/// Collision group of the robot.
const ROBOT_GROUP: Group = Group::GROUP_1;
/// Collision group of the walls.
const WALL_GROUP: Group = Group::GROUP_2;
/// Collision group of the floors (they collide with nothing).
const FLOOR_GROUP: Group = Group::GROUP_3;
/// Index of the first wall in `Physics::statics` (after the lab floor and the plot).
const FIRST_WALL: usize = 2;

/// Gap the contact solver keeps between the robot's box and a wall (metres).
pub const CONTACT_SKIN_M: f64 = 0.004;
/// The robot touches a wall when its box is within this distance of it (metres): the skin plus
/// a little for the solver's allowed error.
const TOUCH_ENTER_M: f32 = (CONTACT_SKIN_M + 0.0005) as f32;
/// It stops touching once it is farther than this (hysteresis against chatter while sliding).
const TOUCH_LEAVE_M: f32 = (CONTACT_SKIN_M + 0.0015) as f32;
/// Friction coefficient of robot and walls: a robot pushed along a wall slides, a little slowed.
const FRICTION: f32 = 0.2;

/// The rapier world with the robot and the static scene.
pub struct Physics {
    pipeline: PhysicsPipeline,
    params: IntegrationParameters,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    ccd: CCDSolver,
    /// Static colliders in insertion order (floors, then walls): the ray-cast targets.
    statics: Vec<ColliderHandle>,
    robot: RigidBodyHandle,
    robot_collider: ColliderHandle,
    body_height_m: f64,
    touching: bool,
    touch_onsets: u32,
}

impl std::fmt::Debug for Physics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Physics")
            .field("statics", &self.statics.len())
            .field("touching", &self.touching)
            .field("touch_onsets", &self.touch_onsets)
            .finish_non_exhaustive()
    }
}

impl Physics {
    /// Builds the scene of `world` with the robot at (x, y, yaw).
    pub fn new(world: &World, x_m: f64, y_m: f64, yaw_rad: f64) -> Self {
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let mut statics = Vec::new();

        let floor_groups = InteractionGroups::new(FLOOR_GROUP, Group::NONE);
        let plot = &world.plot;
        let lab_half = world.surroundings.room_half_size_m as f32;
        let lab_top = -plot.plot_height_m as f32;
        statics.push(
            colliders.insert(
                ColliderBuilder::cuboid(lab_half, lab_half, 0.05)
                    .translation(vector![0.0, 0.0, lab_top - 0.05])
                    .collision_groups(floor_groups),
            ),
        );
        let plot_thickness = (plot.plot_height_m as f32).max(0.05);
        statics.push(
            colliders.insert(
                ColliderBuilder::cuboid(
                    plot.length_m as f32 / 2.0,
                    plot.width_m as f32 / 2.0,
                    plot_thickness / 2.0,
                )
                .translation(vector![0.0, 0.0, -plot_thickness / 2.0])
                .collision_groups(floor_groups),
            ),
        );
        let wall_groups = InteractionGroups::new(WALL_GROUP, ROBOT_GROUP);
        for wall in &world.walls {
            let (sx, sy) = wall.start;
            let (ex, ey) = wall.end;
            let len = wall.length_m();
            let yaw = libm::atan2(ey - sy, ex - sx);
            let pose = Isometry3::from_parts(
                nalgebra::Translation3::new((sx + ex) / 2.0, (sy + ey) / 2.0, wall.height_m / 2.0),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
            );
            statics.push(
                colliders.insert(
                    ColliderBuilder::cuboid(
                        len as f32 / 2.0,
                        wall.thickness_m as f32 / 2.0,
                        wall.height_m as f32 / 2.0,
                    )
                    .position(pose.cast::<f32>())
                    .friction(FRICTION)
                    .restitution(0.0)
                    .collision_groups(wall_groups),
                ),
            );
        }

        let r = &world.robot;
        let body = RigidBodyBuilder::dynamic()
            .pose(planar_pose(x_m, y_m, r.body_height_m, yaw_rad))
            .enabled_rotations(false, false, true)
            .enabled_translations(true, true, false)
            .gravity_scale(0.0)
            .can_sleep(false)
            .build();
        let robot = bodies.insert(body);
        let robot_collider = colliders.insert_with_parent(
            ColliderBuilder::cuboid(
                r.length_m as f32 / 2.0,
                r.width_m as f32 / 2.0,
                r.trunk_height_m as f32 / 2.0,
            )
            .translation(vector![r.footprint_center_x_m as f32, 0.0, 0.0])
            .mass(r.mass_kg as f32)
            .friction(FRICTION)
            .restitution(0.0)
            .contact_skin(CONTACT_SKIN_M as f32)
            .collision_groups(InteractionGroups::new(ROBOT_GROUP, WALL_GROUP)),
            robot,
            &mut bodies,
        );

        let params = IntegrationParameters {
            dt: world.physics.timestep_s as f32,
            ..IntegrationParameters::default()
        };
        Self {
            pipeline: PhysicsPipeline::new(),
            params,
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            bodies,
            colliders,
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            ccd: CCDSolver::new(),
            statics,
            robot,
            robot_collider,
            body_height_m: r.body_height_m,
            touching: false,
            touch_onsets: 0,
        }
    }

    /// One physics step with the robot's body origin tracking the given world-frame planar
    /// velocity and turn rate (the walk turns about the body origin, between the legs; rapier's
    /// linear velocity is the centre of mass's, which sits at the footprint's centre).
    pub fn step(&mut self, vx_m_per_s: f64, vy_m_per_s: f64, turn_rad_per_s: f64) {
        let rb = &mut self.bodies[self.robot];
        let com = rb.center_of_mass() - Point::from(*rb.translation());
        // v_com = v_origin + ω × (com − origin), with ω along +z.
        let w = turn_rad_per_s as f32;
        let vx = vx_m_per_s as f32 - w * com.y;
        let vy = vy_m_per_s as f32 + w * com.x;
        rb.set_linvel(vector![vx, vy, 0.0], true);
        rb.set_angvel(vector![0.0, 0.0, turn_rad_per_s as f32], true);
        self.pipeline.step(
            &vector![0.0, 0.0, -9.81],
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.ccd,
            &(),
            &(),
        );
        self.update_touch();
    }

    /// The robot's planar pose (x, y, yaw), yaw in (−π, π].
    pub fn pose(&self) -> (f64, f64, f64) {
        let p = self.bodies[self.robot].position();
        let x_axis = p.rotation * Vector3::x();
        (
            p.translation.x as f64,
            p.translation.y as f64,
            libm::atan2(x_axis.y as f64, x_axis.x as f64),
        )
    }

    /// The world-frame planar velocity of the robot's body origin after the last step
    /// (vx, vy in m/s).
    pub fn velocity(&self) -> (f64, f64) {
        let rb = &self.bodies[self.robot];
        let v = rb.velocity_at_point(&Point::from(*rb.translation()));
        (v.x as f64, v.y as f64)
    }

    /// Teleports the robot (velocity zeroed). Contacts are re-evaluated at the next step.
    pub fn set_pose(&mut self, x_m: f64, y_m: f64, yaw_rad: f64) {
        let pose = planar_pose(x_m, y_m, self.body_height_m, yaw_rad);
        let rb = &mut self.bodies[self.robot];
        rb.set_position(pose, true);
        rb.set_linvel(Vector::zeros(), true);
        rb.set_angvel(Vector::zeros(), true);
    }

    /// Whether the robot's box touches a wall now.
    pub fn touching(&self) -> bool {
        self.touching
    }

    /// Number of times the robot started touching a wall.
    pub fn touch_onsets(&self) -> u32 {
        self.touch_onsets
    }

    /// Distance from `origin` along the unit vector `dir` to the nearest static surface (floor,
    /// plot or wall), if one lies within `max_m`.
    pub fn cast_ray(&self, origin: Point3<f64>, dir: Vector3<f64>, max_m: f64) -> Option<f64> {
        let ray = Ray::new(origin.cast::<f32>(), dir.cast::<f32>());
        let mut best: Option<f32> = None;
        for &h in &self.statics {
            let co = &self.colliders[h];
            let limit = best.unwrap_or(max_m as f32);
            if let Some(toi) = co.shape().cast_ray(co.position(), &ray, limit, true) {
                best = Some(best.map_or(toi, |b| b.min(toi)));
            }
        }
        best.map(|t| t as f64)
    }

    /// Signed distance between the robot's box and the nearest wall (metres; negative when they
    /// overlap, by the penetration depth; infinite without a wall within 10 m).
    ///
    /// Uses parry's contact query: parry 0.25's cuboid–cuboid `distance` overestimates the gap
    /// (it applies the relative pose twice; dimforge/parry#431).
    pub fn wall_clearance_m(&self) -> f64 {
        let robot = &self.colliders[self.robot_collider];
        let mut nearest = f64::INFINITY;
        for &h in &self.statics[FIRST_WALL..] {
            let wall = &self.colliders[h];
            let contact = rapier3d::parry::query::contact(
                robot.position(),
                robot.shape(),
                wall.position(),
                wall.shape(),
                10.0,
            );
            match contact {
                Ok(Some(c)) => nearest = nearest.min(c.dist as f64),
                Ok(None) => {}
                Err(_) => nearest = f64::NEG_INFINITY,
            }
        }
        nearest
    }

    fn update_touch(&mut self) {
        let mut nearest = f32::INFINITY;
        for pair in self.narrow_phase.contact_pairs_with(self.robot_collider) {
            for manifold in &pair.manifolds {
                for point in &manifold.points {
                    nearest = nearest.min(point.dist);
                }
            }
        }
        let touching = if self.touching {
            nearest <= TOUCH_LEAVE_M
        } else {
            nearest <= TOUCH_ENTER_M
        };
        if touching && !self.touching {
            self.touch_onsets += 1;
        }
        self.touching = touching;
    }
}

fn planar_pose(x_m: f64, y_m: f64, z_m: f64, yaw_rad: f64) -> Isometry<f32> {
    Isometry3::from_parts(
        nalgebra::Translation3::new(x_m, y_m, z_m),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw_rad),
    )
    .cast::<f32>()
}
