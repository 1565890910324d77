//! Guards the IR distance sensors (ray casts, aibo-ers7.md §1.3): the head's near IR facing a
//! wall at 150, 300 and 450 mm reads those distances within its noise; the chest IR, 30° below
//! the body axis, reads the floor a short way ahead on a flat plot, a little less in front of a
//! wall, and long past the edge of a raised plot.

use aibo_nav::robot::HeadCommand;
use aibo_nav::sim::{
    CHEST_IR_DOWN_RAD, CHEST_IR_IN_BODY_M, NEAR_IR_IN_NOD_M, Simulator, body_from_head,
};
use aibo_nav::world::World;
use nalgebra::{Point3, Vector3};

mod common;

/// The stem's closed end: the wall at x = −1.5, 20 mm thick; its face towards +x.
const WALL_FACE_X_M: f64 = -1.49;

/// A simulator facing the stem's end wall with the head levelled (nod = the walk's pitch), the
/// near IR `distance_m` from the wall's face.
fn facing_wall(world: &World, seed: u64, distance_m: f64) -> Simulator {
    let mut sim = Simulator::new(world, seed).unwrap();
    let pitch = world.robot.body_pitch_rad;
    sim.apply_head(HeadCommand::from_angles_rad(0.0, 0.0, pitch as f32));
    let yaw = std::f64::consts::PI;
    sim.set_pose(-1.0, 0.0, yaw);
    for _ in 0..10 {
        sim.step_frame();
    }
    let sensor = near_ir_origin(&sim);
    let dx = (WALL_FACE_X_M + distance_m) - sensor.x;
    let x = sim.ground_truth().x_m + dx;
    sim.set_pose(x, 0.0, yaw);
    assert!((near_ir_origin(&sim).x - WALL_FACE_X_M - distance_m).abs() < 1e-6);
    sim
}

fn near_ir_origin(sim: &Simulator) -> Point3<f64> {
    sim.world_from_body() * body_from_head(sim.head_joints()) * Point3::from(NEAR_IR_IN_NOD_M)
}

/// Where the chest beam meets the plane z = `floor_z_m`, as a distance along the beam (metres).
fn chest_range_to_plane(sim: &Simulator, floor_z_m: f64) -> f64 {
    let body = sim.world_from_body();
    let origin = body * Point3::from(CHEST_IR_IN_BODY_M);
    let dir = body.rotation * Vector3::new(CHEST_IR_DOWN_RAD.cos(), 0.0, -CHEST_IR_DOWN_RAD.sin());
    (floor_z_m - origin.z) / dir.z
}

fn sigma_mm(world: &World, distance_mm: f64) -> f64 {
    let s = &world.sensors.near;
    s.relative_sigma * distance_mm + s.absolute_sigma_mm
}

#[test]
fn near_ir_reads_a_wall_at_150_300_and_450_mm_within_its_noise() {
    let world = common::world("tmaze");
    for (k, d_mm) in [150.0, 300.0, 450.0].into_iter().enumerate() {
        let mut sim = facing_wall(&world, k as u64, d_mm / 1000.0);
        let sigma = sigma_mm(&world, d_mm);
        let mut readings = Vec::new();
        for _ in 0..60 {
            sim.step_frame();
            let r = sim.observation().ir.near_mm as f64;
            assert!(
                (r - d_mm).abs() < 4.0 * sigma,
                "{d_mm} mm read as {r} (σ {sigma})"
            );
            readings.push(r);
        }
        let mean = readings.iter().sum::<f64>() / readings.len() as f64;
        assert!((mean - d_mm).abs() < sigma, "{d_mm} mm: mean {mean}");
        // The readings are noisy, not constant.
        assert!(readings.iter().any(|&r| (r - readings[0]).abs() > 0.01));
    }
}

#[test]
fn without_noise_the_near_ir_reads_the_exact_distance() {
    let world = common::world("tmaze").without_noise();
    for d_mm in [150.0, 300.0, 450.0] {
        let mut sim = facing_wall(&world, 0, d_mm / 1000.0);
        sim.step_frame();
        let o = sim.observation();
        assert!(
            (o.ir.near_mm as f64 - d_mm).abs() < 1.0,
            "{d_mm}: {:?}",
            o.ir
        );
    }
    // Nose at the wall: the near IR reads its minimum, never "free"; the far one its minimum too.
    let mut sim = facing_wall(&world, 0, 0.03);
    sim.step_frame();
    let ir = sim.observation().ir;
    assert_eq!((ir.near_mm, ir.far_mm), (50.0, 200.0));
    // Nothing ahead within range: the maximum.
    let mut sim = Simulator::new(&world, 0).unwrap();
    sim.apply_head(HeadCommand::from_angles_rad(
        0.0,
        0.0,
        world.robot.body_pitch_rad as f32,
    ));
    sim.set_pose(-1.0, 0.0, 0.0);
    for _ in 0..10 {
        sim.step_frame();
    }
    assert_eq!(sim.observation().ir.near_mm, 500.0);
}

#[test]
fn chest_ir_reads_the_floor_a_short_way_ahead_on_a_flat_plot() {
    let world = common::world("empty");
    let mut sim = Simulator::new(&world, 5).unwrap();
    let expected_mm = chest_range_to_plane(&sim, 0.0) * 1000.0;
    // 105 mm body height, 12° pitch, 30° beam: about 118 mm.
    assert!((100.0..140.0).contains(&expected_mm), "{expected_mm}");
    let sigma =
        world.sensors.chest.relative_sigma * expected_mm + world.sensors.chest.absolute_sigma_mm;
    for _ in 0..30 {
        sim.step_frame();
        let r = sim.observation().ir.chest_mm as f64;
        assert!(
            (r - expected_mm).abs() < 4.0 * sigma,
            "{r} vs {expected_mm}"
        );
    }
}

#[test]
fn chest_ir_reads_shorter_just_in_front_of_a_wall() {
    let world = common::world("tmaze").without_noise();
    let mut sim = Simulator::new(&world, 0).unwrap();
    let floor_mm = sim.observation().ir.chest_mm as f64;
    // Nose 4 mm from the stem's end wall.
    let nose_m = world.robot.length_m / 2.0 + world.robot.footprint_center_x_m;
    sim.set_pose(WALL_FACE_X_M + nose_m + 0.004, 0.0, std::f64::consts::PI);
    let near_wall_mm = sim.observation().ir.chest_mm as f64;
    assert!(
        near_wall_mm < floor_mm - 5.0,
        "floor {floor_mm} mm, wall {near_wall_mm} mm"
    );
}

#[test]
fn chest_ir_reads_long_past_the_edge_of_a_raised_plot() {
    let height_m = 0.3;
    let text = common::world_text("empty")
        .replace("plot_height_m: 0.0", &format!("plot_height_m: {height_m}"));
    let raised = common::parse(&text).unwrap().without_noise();
    assert_eq!(raised.plot.plot_height_m, height_m);
    let half_length = raised.plot.length_m / 2.0;

    // In the middle of the raised plot: the plot's surface, as on a flat one.
    let mut sim = Simulator::new(&raised, 0).unwrap();
    sim.set_pose(0.0, 0.0, 0.0);
    let on_plot = sim.observation().ir.chest_mm as f64;
    assert!((on_plot - chest_range_to_plane(&sim, 0.0) * 1000.0).abs() < 1.0);

    // Nose over the edge, facing out: the beam misses the plot and meets the lab floor.
    sim.set_pose(half_length - 0.17, 0.0, 0.0);
    let past_edge = sim.observation().ir.chest_mm as f64;
    let expected = chest_range_to_plane(&sim, -height_m) * 1000.0;
    assert!(past_edge > 3.0 * on_plot, "{past_edge} mm past the edge");
    assert!(
        (past_edge - expected).abs() < 1.0,
        "{past_edge} vs {expected}"
    );

    // The same spot on a flat plot reads the floor.
    let mut flat = Simulator::new(&common::world("empty").without_noise(), 0).unwrap();
    flat.set_pose(half_length - 0.17, 0.0, 0.0);
    assert!((flat.observation().ir.chest_mm as f64 - on_plot).abs() < 1.0);
}
