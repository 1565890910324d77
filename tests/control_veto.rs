//! Guards the anti-collision layer: FORWARD at a wall is vetoed before the robot touches it,
//! closed and open loop, in every seed tried; BACKWARD is never vetoed (the ERS-7 has no rear
//! sensor), so backing into a wall shows only in the ground truth.

mod common;

use aibo_nav::control::{Action, LoopMode, Outcome};
use aibo_nav::experiments::{EpisodeSpec, action_params_for_world, run_episode};
use aibo_nav::render::Renderer;
use aibo_nav::world::World;

/// The T-maze with the robot starting in the crossbar, 0.37 m (nose to wall) from its far wall
/// and facing it, with a start heading spread of ±15°.
fn facing_the_crossbar_wall() -> World {
    let mut world = common::world("tmaze");
    world.start.x_m = 0.95;
    world.start.y_m = 0.0;
    world.start.perturb_yaw_rad = 15f64.to_radians();
    world.start.perturb_xy_m = 0.05;
    world
}

#[test]
fn walking_at_a_wall_is_vetoed_before_contact() {
    let world = facing_the_crossbar_wall();
    let params = action_params_for_world(&world);
    let g = common::render::gpu();
    let mut renderer =
        Some(Renderer::new(&g.device, &g.queue, &world, &common::repo_path("worlds")).unwrap());
    for (mode, seeds) in [(LoopMode::Open, 0..12u64), (LoopMode::Closed, 0..3u64)] {
        for seed in seeds {
            let spec = EpisodeSpec {
                world: &world,
                seed,
                action: Action::Forward,
                extent: 1.0,
                mode,
                params: &params,
            };
            let (episode, r) = run_episode(&spec, renderer.take()).unwrap();
            renderer = r;
            let last = episode.final_truth();
            assert_eq!(
                episode.report.outcome,
                Some(Outcome::Vetoed),
                "{mode:?} seed {seed}: {last}"
            );
            assert!(
                !episode.touched_a_wall(),
                "{mode:?} seed {seed} touched the wall: {last}"
            );
            // It did walk up to the wall (the veto is not a refusal to start).
            assert!(
                last.x_m > world.start.x_m + 0.1,
                "{mode:?} seed {seed}: {last}"
            );
        }
    }
}

#[test]
fn backing_into_a_wall_is_not_vetoed() {
    let world = common::world("tmaze");
    let params = action_params_for_world(&world);
    // From the start pose the back wall is 0.16 m behind the robot's tail.
    let spec = EpisodeSpec {
        world: &world,
        seed: 1,
        action: Action::Backward,
        extent: 0.5,
        mode: LoopMode::Open,
        params: &params,
    };
    let (episode, _) = run_episode(&spec, None).unwrap();
    assert_eq!(episode.report.outcome, Some(Outcome::Completed));
    assert!(episode.touched_a_wall());
}
