//! Guards the world file's optional `tracker` and `reward` sections: a file without them loads
//! with the defaults, one with them reads its values, and bad values are refused by field.

use std::path::Path;

use aibo_nav::world::{RewardParams, TrackerParams, World};

fn tmaze_text() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/tmaze.ron")).unwrap()
}

#[test]
fn a_world_without_tracker_and_reward_sections_loads_with_the_defaults() {
    let text = tmaze_text();
    assert!(!text.contains("tracker:") && !text.contains("reward:"));
    let world = World::from_ron_str(&text, Path::new("tmaze.ron")).unwrap();
    assert_eq!(world.tracker, TrackerParams::default());
    assert_eq!(world.reward, RewardParams::default());
    assert_eq!(world.tracker.roi_width_px, 120);
    assert_eq!(world.reward.goal_radius_m, 0.30);
}

#[test]
fn the_sections_are_read_when_given_and_checked() {
    let text = tmaze_text();
    let with = text.trim_end().trim_end_matches(')').to_string()
        + "    tracker: (roi_width_px: 100, red_hue_deg: (330.0, 20.0), use_roi: false),\n    reward: (goal_radius_m: 0.25),\n)\n";
    let world = World::from_ron_str(&with, Path::new("w.ron")).unwrap();
    assert_eq!(world.tracker.roi_width_px, 100);
    assert!(!world.tracker.use_roi);
    assert!((world.tracker.red_hue_rad.0.to_degrees() - 330.0).abs() < 1e-9);
    assert_eq!(world.tracker.roi_height_px, 120, "the rest default");
    assert_eq!(world.reward.goal_radius_m, 0.25);
    let bad = with.replace("goal_radius_m: 0.25", "goal_radius_m: -1.0");
    let err = World::from_ron_str(&bad, Path::new("w.ron"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("reward.goal_radius_m"), "{err}");
    let unknown = with.replace("use_roi: false", "roi: false");
    let err = World::from_ron_str(&unknown, Path::new("w.ron"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("w.ron:"), "{err}");
}
