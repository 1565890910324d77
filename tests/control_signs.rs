//! Guards the signs of the feedback loops in simulation, derived under CONVENTIONS.md (a sign
//! error is positive feedback): walking forward while yawing left puts the vanishing point left
//! of centre and Table 3.2 answers with a right turn; walking backward the same yaw puts it
//! right of centre and the backward controller answers with a right turn too; turning left
//! moves the scene right (Δex > 0), which the turn control reads as a left rotation and
//! answers by panning the head right.

mod common;

use aibo_nav::control::{
    ActionParams, ForwardController, ForwardParams, TurnController, TurnGeometry, TurnPhase,
    ViewingPose, WalkSense,
};
use aibo_nav::render::Renderer;
use aibo_nav::robot::{HeadCommand, Robot, WalkCommand};
use aibo_nav::sim::Simulator;
use aibo_nav::sim_robot::SimRobot;
use aibo_nav::vision::{Estimate, Motion, VisionModule};
use aibo_nav::world::World;

/// A renderer of `world` on the test binary's device (shared with the other tests' renderers,
/// which render at the same time).
fn renderer(world: &World) -> Renderer {
    let g = common::render::gpu();
    Renderer::new(&g.device, &g.queue, world, &common::repo_path("worlds")).unwrap()
}

/// Walks the noise-free T-maze with `walk` (the walk's gait motion included) and the head in
/// the walking pose, running the vision with `motion`; returns the estimates' ex (radians)
/// after the first second.
fn walk_and_see(walk: WalkCommand, motion: Motion, frames: usize) -> Vec<f32> {
    let world = common::world("tmaze").without_noise();
    let renderer = renderer(&world);
    let mut robot = SimRobot::with_renderer(Simulator::new(&world, 0).unwrap(), renderer);
    let params = ActionParams::default();
    let mut vision = VisionModule::new(params.vision.clone()).unwrap();
    robot.next_observation().unwrap();
    // Mid-stem, so that walking backward does not meet the wall behind the start.
    robot.simulator_mut().set_pose(-0.4, 0.0, 0.0);
    robot
        .send_head(HeadCommand::from_angles_rad(
            0.0,
            0.0,
            params.walk_pose.nod_rad,
        ))
        .unwrap();
    robot.send_walk(walk).unwrap();
    let mut ex = Vec::new();
    for k in 0..frames {
        let o = robot.next_observation().unwrap();
        let step = vision.step(&o, motion).unwrap();
        if let (true, Some((e, _))) = (k >= 30, step.estimate.errors_rad()) {
            ex.push(e);
        }
    }
    ex
}

fn mean(v: &[f32]) -> f32 {
    v.iter().sum::<f32>() / v.len() as f32
}

#[test]
fn a_left_yaw_walking_forward_moves_the_vanishing_point_left_and_turns_right() {
    let ex = walk_and_see(WalkCommand::new(1.0, 0.0, 0.05), Motion::Forward, 75);
    assert!(ex.len() > 20, "{} estimates", ex.len());
    let e = mean(&ex);
    assert!(e.to_degrees() < -5.0, "mean ex {}°", e.to_degrees());
    let mut c = ForwardController::new(ForwardParams::default(), WalkSense::Forward);
    assert!(c.update(Some(e), 1.0 / 30.0).turn < 0.0);
}

#[test]
fn a_left_yaw_walking_backward_moves_the_vanishing_point_right_and_turns_right() {
    let ex = walk_and_see(WalkCommand::new(-1.0, 0.0, 0.05), Motion::Backward, 75);
    assert!(ex.len() > 20, "{} estimates", ex.len());
    let e = mean(&ex);
    assert!(e.to_degrees() > 5.0, "mean ex {}°", e.to_degrees());
    let mut c = ForwardController::new(ForwardParams::default(), WalkSense::Backward);
    let cmd = c.update(Some(e), 1.0 / 30.0);
    assert!(cmd.turn < 0.0 && cmd.forward < 0.0, "{cmd:?}");
}

#[test]
fn a_left_turn_moves_the_scene_right_and_the_head_pans_right() {
    let world = common::world("tmaze").without_noise();
    let renderer = renderer(&world);
    let mut robot = SimRobot::with_renderer(Simulator::new(&world, 0).unwrap(), renderer);
    let params = ActionParams::default();
    let pose = ViewingPose::turning();
    let mut vision = VisionModule::new(params.vision.clone()).unwrap();
    let mut o = robot.next_observation().unwrap();
    robot
        .send_head(HeadCommand::from_angles_rad(
            0.0,
            60f32.to_radians(),
            pose.nod_rad,
        ))
        .unwrap();
    for _ in 0..10 {
        o = robot.next_observation().unwrap();
    }
    vision.step(&o, Motion::Turn).unwrap();
    // The body turns left while the head holds its pan.
    robot.send_walk(WalkCommand::new(0.0, 0.0, 0.3)).unwrap();
    let mut controller = TurnController::new(60f64.to_radians(), params.turn, pose);
    controller.update(&o, None, 1.0 / 30.0);
    assert_eq!(controller.phase(), TurnPhase::BodyFollow, "{:?}", o.head);
    let geometry = TurnGeometry::default();
    let mut pans = Vec::new();
    for _ in 0..15 {
        o = robot.next_observation().unwrap();
        let step = vision.step(&o, Motion::Turn).unwrap();
        let Estimate::Steering(s) = step.estimate else {
            continue;
        };
        assert!(s.delta_ex_rad > 0.0 && s.dx_px > 0.0, "{s:?}");
        assert!(geometry.body_rotation_rad(o.head, s.delta_ex_rad as f64, 0.0, 0.5) > 0.0);
        let commands = controller.update(&o, Some((s.delta_ex_rad, s.delta_ey_rad)), 1.0 / 30.0);
        pans.push(commands.head.to_angles_rad().1);
        assert!(commands.walk.turn > 0.0);
    }
    assert!(pans.len() >= 10);
    // The pan target moves right (down from 60°) as the body turns left.
    assert!(pans.last().unwrap() < &pans[0], "{pans:?}");
    assert!(controller.rotation_rad() > 0.0);
}
