//! Speed of the bridge: decoding a 208×160 raw camera message and a world-state record, and one
//! lockstep step over loopback TCP (step request, record counts, frame and record on their own
//! sockets) against the fake robot with a trivial body.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use hw_bridge::Ports;
use hw_bridge::client::{AiboLink, LinkConfig, LinkMode, LinkTimeouts};
use hw_bridge::codec::{CameraImage, CameraMessage, Decode, Encode, WorldState};
use hw_bridge::robot_side::{
    BodyError, BodyFrame, FakeAibo, FakeAiboConfig, FakeMode, GrayImage, RobotBody,
};

/// A body that only counts frames and draws a fixed 208×160 image.
struct Still {
    frame: u32,
}

impl RobotBody for Still {
    fn apply_walk(&mut self, _: [f32; 3]) -> Result<(), BodyError> {
        Ok(())
    }
    fn apply_head(&mut self, _: [f32; 3]) -> Result<(), BodyError> {
        Ok(())
    }
    fn step(&mut self) -> Result<BodyFrame, BodyError> {
        let frame = self.frame;
        self.frame += 1;
        Ok(BodyFrame {
            camera_frame: frame,
            timestamp_ms: frame * 33,
            image: Some(GrayImage {
                width: 208,
                height: 160,
                pixels: vec![(frame % 251) as u8; 208 * 160],
            }),
            linear_luminance: true,
            world_state: WorldState::default(),
            truth: None,
        })
    }
}

fn codecs(c: &mut Criterion) {
    let pixels: Vec<u8> = (0..208 * 160).map(|i| (i * 7 % 256) as u8).collect();
    let camera = CameraMessage::Image(CameraImage::raw_luminance(208, 160, 4, 1, 2, pixels))
        .to_bytes()
        .unwrap();
    c.bench_function("decode/camera_208x160_raw", |b| {
        b.iter(|| CameraMessage::decode_complete(black_box(&camera)).unwrap())
    });
    let ws = WorldState::default().to_bytes().unwrap();
    c.bench_function("decode/world_state", |b| {
        b.iter(|| WorldState::decode_complete(black_box(&ws)).unwrap())
    });
}

fn lockstep(c: &mut Criterion) {
    let ports = Ports::default().with_offset(19_000).unwrap();
    let fake = FakeAibo::start(
        FakeAiboConfig {
            ports,
            mode: FakeMode::Lockstep,
            ..FakeAiboConfig::default()
        },
        Box::new(Still { frame: 0 }),
    )
    .unwrap();
    let mut config = LinkConfig::new("127.0.0.1", LinkMode::Lockstep);
    config.ports = ports;
    config.timeouts = LinkTimeouts {
        select_wait: Duration::from_millis(200),
        ..LinkTimeouts::default()
    };
    let mut link = AiboLink::connect(config).unwrap();
    c.bench_function("lockstep/step_208x160_loopback", |b| {
        b.iter(|| {
            link.send_walk([0.5, 0.0, 0.0]).unwrap();
            black_box(link.next_observation().unwrap())
        })
    });
    link.shutdown();
    fake.shutdown();
}

criterion_group!(benches, codecs, lockstep);
criterion_main!(benches);
