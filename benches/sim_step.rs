//! `sim_step`: physics steps per second of the simulated ERS-7 in the default T-maze, walk,
//! head and sensors included (target ≥ 20,000 steps/s on one core, ≥ 80× real time at 240 Hz).
//!
//! Run with `cargo bench --bench sim_step`; criterion reports the throughput in elements/s,
//! one element being one physics step (a frame is `physics.steps_per_frame` of them).

use std::hint::black_box;
use std::path::Path;

use aibo_nav::robot::{HeadCommand, WalkCommand};
use aibo_nav::sim::Simulator;
use aibo_nav::world::World;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};

fn tmaze() -> World {
    World::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/tmaze.ron"))
        .expect("worlds/tmaze.ron loads")
}

fn sim_step(c: &mut Criterion) {
    let world = tmaze();
    let steps_per_frame = world.physics.steps_per_frame as u64;
    let mut group = c.benchmark_group("sim_step");
    group.throughput(Throughput::Elements(steps_per_frame));

    // Walking and turning down the stem, head moving; back to the start every 10 s.
    let mut sim = Simulator::new(&world, 0).expect("simulator");
    let start = sim.start_pose();
    let mut frame = 0u32;
    group.bench_function("walking", |b| {
        b.iter(|| {
            if frame.is_multiple_of(300) {
                sim.set_pose(start.0, start.1, start.2);
            }
            if frame.is_multiple_of(30) {
                let s = if frame.is_multiple_of(60) { 1.0 } else { -1.0 };
                sim.apply_walk(WalkCommand::new(1.0, 0.0, 0.2 * s));
                sim.apply_head(HeadCommand::from_angles_rad(-0.3, 0.6 * s, 0.1));
            }
            frame += 1;
            sim.step_frame();
            black_box(sim.observation())
        })
    });

    // Pushing into the stem's end wall: the contact solver works every step.
    let mut sim = Simulator::new(&world, 1).expect("simulator");
    sim.set_pose(-1.2, 0.0, std::f64::consts::PI);
    let mut frame = 0u32;
    group.bench_function("against_wall", |b| {
        b.iter(|| {
            if frame.is_multiple_of(30) {
                sim.apply_walk(WalkCommand::new(1.0, 0.2, 0.0));
            }
            frame += 1;
            sim.step_frame();
            black_box(sim.ground_truth())
        })
    });
    group.finish();
}

criterion_group!(benches, sim_step);
criterion_main!(benches);
