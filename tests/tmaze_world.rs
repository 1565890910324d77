//! Guards the T-maze worlds against the issue's layout: a stem of at least 1.8 m, corridors of
//! about 0.6 m, walls at least 0.3 m high and above the robot camera, the goal at the end of the
//! left arm (the right one in the mirrored maze), and a noise-free scripted drive that turns in
//! the corridors and reaches the goal without touching a wall.

use aibo_nav::sim::{HeadJoints, Simulator, body_from_camera};

mod common;

#[test]
fn the_maze_has_the_layout_the_issue_asks_for() {
    for name in ["tmaze", "tmaze-mirrored"] {
        let w = common::world(name);
        // Stem: two parallel walls along x, at y = ±0.3.
        let stem: Vec<_> = w
            .walls
            .iter()
            .filter(|wall| wall.start.1 == wall.end.1 && wall.start.1.abs() < 0.5)
            .collect();
        assert_eq!(stem.len(), 2, "{name}");
        let length = stem[0].length_m().min(stem[1].length_m());
        assert!(length >= 1.8, "{name}: stem {length} m");
        let width = (stem[0].start.1 - stem[1].start.1).abs()
            - (stem[0].thickness_m + stem[1].thickness_m) / 2.0;
        assert!((0.55..=0.65).contains(&width), "{name}: corridor {width} m");
        for (i, wall) in w.walls.iter().enumerate() {
            assert!(
                wall.height_m >= 0.3,
                "{name}: walls[{i}] {} m",
                wall.height_m
            );
        }
        // The robot's footprint turns in the corridor: its farthest corner from the body origin.
        let r = &w.robot;
        let reach = (r.length_m / 2.0 + r.footprint_center_x_m.abs()).hypot(r.width_m / 2.0);
        assert!(
            2.0 * reach < width,
            "{name}: a {reach} m reach cannot turn in {width} m"
        );
        // Goal at the end of an arm of the crossbar (x in 0.9 … 1.5, |y| > 0.6).
        assert!(
            (0.9..1.5).contains(&w.goal.x_m) && w.goal.y_m.abs() > 0.6,
            "{name}"
        );
        let left = w.goal.y_m > 0.0;
        assert_eq!(left, name == "tmaze", "{name}: goal in the wrong arm");
    }
}

#[test]
fn the_walls_stand_above_the_robot_camera() {
    let w = common::world("tmaze");
    let lowest_wall = w
        .walls
        .iter()
        .map(|wall| wall.height_m)
        .fold(f64::MAX, f64::min);
    let sim = Simulator::new(&w.clone().without_noise(), 0).unwrap();
    let body = sim.world_from_body();
    let mut highest = f64::MIN;
    for tilt in [-75f64, -40.0, 0.0] {
        for nod in [-15f64, 0.0, 20.0, 45.0] {
            let joints = HeadJoints {
                tilt_rad: tilt.to_radians(),
                pan_rad: 0.0,
                nod_rad: nod.to_radians(),
            };
            let z = (body * body_from_camera(joints)).translation.z;
            highest = highest.max(z);
        }
    }
    // Plus the gait's bob.
    highest += w.walk.bob_m;
    assert!(
        highest < lowest_wall,
        "camera up to {highest} m, walls {lowest_wall} m"
    );
    assert!((0.12..0.25).contains(&highest), "camera at {highest} m");
}

fn solve(name: &str, turn_sign: f64) {
    let w = common::world(name).without_noise();
    let walk = &w.walk;
    // Down the stem to the crossbar's centre line (x = 1.2), turn 90°, up the arm to the goal.
    let stem_s = (1.2 - w.start.x_m) / walk.max_forward_m_per_s;
    let turn = turn_sign * std::f64::consts::FRAC_PI_2 / (walk.max_turn_rad_per_s * 0.8);
    let arm_s = w.goal.y_m.abs() / walk.max_forward_m_per_s;
    let script = format!(
        "walk 1,0,0 for {stem_s:.4}s; walk 0,0,{turn:.6} for 800ms; head pan=20 tilt=-30; \
         walk 1,0,0 for {arm_s:.4}s; walk 0,0,0 for 1s"
    );
    let (_, outcome, sim) = common::drive_script(&w, 0, &script);
    let end = outcome.final_ground_truth.unwrap();
    assert_eq!(end.contact_onsets, 0, "{name}: touched a wall");
    let miss = (end.x_m - w.goal.x_m).hypot(end.y_m - w.goal.y_m);
    assert!(miss < 0.05, "{name}: ended {miss} m from the goal");
    assert!(sim.wall_clearance_m() > 0.05);
}

#[test]
fn a_noise_free_drive_reaches_the_goal_of_each_maze_without_touching_a_wall() {
    solve("tmaze", 1.0);
    solve("tmaze-mirrored", -1.0);
}
