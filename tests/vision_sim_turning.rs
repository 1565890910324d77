//! Guards the steering estimator (Table 3.3) in simulation: turning in place left and right at
//! changing rates, the sign of Δex is right on every pair of a steady turn, and its magnitude
//! tracks the true
//! change of the camera's yaw (correlation ≥ 0.95; the gain Δex/Δyaw exceeds 1 because the
//! camera, 15 cm ahead of the turning axis, also moves, and the near walls shift more).

use std::path::Path;

use aibo_nav::experiments::ground_truth::yaw_change_rad;
use aibo_nav::experiments::sim_run::{intrinsics, record, rendering_robot};
use aibo_nav::robot::WalkCommand;
use aibo_nav::vision::{Estimate, Motion, VisionModule, VisionParams};
use aibo_nav::world::World;

/// The turn command over time: left slowly, faster, then right.
fn turn(k: usize) -> f32 {
    match k {
        0..40 => 0.2,
        40..80 => 0.35,
        80..100 => 0.0,
        _ => -0.25,
    }
}

#[test]
fn turning_in_place_the_steering_sign_is_right_and_its_size_tracks_the_yaw() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let world = World::load(repo.join("worlds/tmaze.ron"))
        .unwrap()
        .without_noise();
    let mut robot = rendering_robot(&world, &repo.join("worlds"), 0).unwrap();
    let frames = record(&mut robot, 150, false, |k| {
        WalkCommand::new(0.0, 0.0, turn(k))
    })
    .unwrap();
    let mut module = VisionModule::new(VisionParams {
        camera: intrinsics(&world),
        ..Default::default()
    })
    .unwrap();
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    let (mut checked, mut refused) = (0, 0);
    for (k, f) in frames.iter().enumerate().skip(5) {
        let step = module.step(&f.observation, Motion::Turn).unwrap();
        let Some(pair) = &step.pair else { continue };
        let dyaw = yaw_change_rad(
            &frames[pair.frame_a as usize].world_from_camera,
            &f.world_from_camera,
        );
        match &step.estimate {
            Estimate::Steering(s) => {
                let dex = f64::from(s.delta_ex_rad);
                // Turning left (yaw up) moves the scene right in the image (Δex > 0). Judged
                // once a turn is steady: as the gait starts, its first bob and sway move the
                // view more than the first fraction of a degree of turn does.
                let steady =
                    (k.saturating_sub(6)..k).all(|j| turn(j) == turn(k - 1) && turn(j) != 0.0);
                if steady {
                    checked += 1;
                    assert_eq!(dex > 0.0, dyaw > 0.0, "frame {k}: Δex {dex}, Δyaw {dyaw}");
                }
                xs.push(dyaw);
                ys.push(dex);
            }
            _ => refused += 1,
        }
    }
    let n = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let cov: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let (vx, vy): (f64, f64) = (
        xs.iter().map(|x| (x - mx).powi(2)).sum(),
        ys.iter().map(|y| (y - my).powi(2)).sum(),
    );
    let r = cov / (vx * vy).sqrt();
    let gain =
        xs.iter().zip(&ys).map(|(x, y)| x * y).sum::<f64>() / xs.iter().map(|x| x * x).sum::<f64>();
    println!(
        "{} pairs ({checked} turning, {refused} refused): correlation of Δex with Δyaw {r:.3}, gain {gain:.2}",
        xs.len()
    );
    assert!(checked >= 100, "{checked} turning pairs checked");
    assert!(refused <= 5, "{refused} refused");
    assert!(r >= 0.95, "correlation {r}");
    assert!((1.0..=2.5).contains(&gain), "gain {gain}");
}
