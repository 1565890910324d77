//! Guards the tracker's anti-error layer on rendered frames: an occluder passing over the robot
//! turns the status to `recovered` or `held` and then `lost`, never to a detection in a wrong
//! place, and the robot is found again once the occluder has passed; a frame without the robot
//! is `lost`, not a detection.

mod common;

use aibo_nav::render::{Renderer, SceneState};
use aibo_nav::tracking::{TrackStatus, Tracker};
use aibo_nav::world::Occluder;
use nalgebra::{Isometry3, Translation3};

#[test]
fn an_occluder_over_the_robot_gives_held_then_lost_and_never_a_wrong_place() {
    let mut world = common::render::world_file("worlds/empty.ron");
    // A person 1.5 m above the plot walking along y over the robot at (−0.5, 0) (the point
    // it must stand over to hide the trunk's top from the camera: x·(2.7 − 1.5)/(2.7 − 0.15)).
    let x = -0.5 * 1.2 / 2.55;
    world.occluders.push(Occluder {
        size_m: (0.3, 0.3),
        height_m: 1.5,
        grey: 0.25,
        path: vec![(1.0, x, -1.2), (7.0, x, 1.2)],
    });
    let g = common::render::gpu();
    let mut renderer = Renderer::new(&g.device, &g.queue, &world, common::render::repo()).unwrap();
    let mut tracker = Tracker::new(&world).unwrap();
    let body = common::render::body_at(&world, -0.5, 0.0, 20.0);
    let mut statuses = Vec::new();
    for k in 0..150 {
        let t = k as f64 / 30.0;
        let frame = renderer
            .render_zenith(&SceneState {
                world_from_body: body,
                time_s: t,
            })
            .unwrap();
        let track = tracker.track(&frame);
        if let Some(r) = track.robot {
            let err = ((r.x_m + 0.5).powi(2) + r.y_m.powi(2)).sqrt();
            assert!(
                err < 0.05,
                "frame {k}: {} {err:.3} m from the truth: {r:?}",
                track.status
            );
        }
        statuses.push(track.status);
    }
    let text: Vec<&str> = statuses.iter().map(|s| s.as_str()).collect();
    assert_eq!(statuses[0], TrackStatus::Found);
    let first_gone = statuses
        .iter()
        .position(|s| *s != TrackStatus::Found)
        .expect("the occluder hides the robot");
    let first_lost = statuses
        .iter()
        .position(|s| *s == TrackStatus::Lost)
        .expect("the robot is lost while hidden");
    assert!(first_lost > first_gone, "{text:?}");
    assert!(
        statuses[first_gone..first_lost]
            .iter()
            .all(|s| matches!(s, TrackStatus::Recovered | TrackStatus::Held)),
        "{text:?}"
    );
    assert_eq!(
        *statuses.last().unwrap(),
        TrackStatus::Found,
        "found again: {text:?}"
    );
}

#[test]
fn a_frame_without_the_robot_is_lost_not_a_detection() {
    let world = common::render::world_file("worlds/tmaze.ron");
    let mut renderer = common::render::renderer("worlds/tmaze.ron");
    // The robot 5 m under the plot: out of sight.
    let hidden = Isometry3::from_parts(Translation3::new(0.0, 0.0, -5.0), Default::default());
    let frame = renderer
        .render_zenith(&SceneState {
            world_from_body: hidden,
            time_s: 0.0,
        })
        .unwrap();
    let mut tracker = Tracker::new(&world).unwrap();
    let track = tracker.track(&frame);
    assert_eq!(track.status, TrackStatus::Lost, "{track:?}");
    assert!(track.robot.is_none() && track.distance_m.is_none());
    assert!(track.goal.is_some(), "the goal is still seen");
    // After a detection the robot vanishing is held a while, then lost, never found.
    let seen = renderer
        .render_zenith(&SceneState {
            world_from_body: common::render::body_at(&world, -1.2, 0.0, 0.0),
            time_s: 0.0,
        })
        .unwrap();
    assert_eq!(tracker.track(&seen).status, TrackStatus::Found);
    let statuses: Vec<TrackStatus> = (0..15).map(|_| tracker.track(&frame).status).collect();
    assert!(
        statuses[..10].iter().all(|s| *s == TrackStatus::Held),
        "{statuses:?}"
    );
    assert!(
        statuses[10..].iter().all(|s| *s == TrackStatus::Lost),
        "{statuses:?}"
    );
    // A frame of the wrong size is lost too, and says why through try_track.
    let small = image::RgbImage::new(240, 180);
    assert_eq!(tracker.track(&small).status, TrackStatus::Lost);
    assert!(
        tracker
            .try_track(&small)
            .unwrap_err()
            .to_string()
            .contains("240×180")
    );
}
