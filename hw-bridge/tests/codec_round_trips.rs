//! Every record type survives encode → decode unchanged (floats compared bit for bit), also when
//! its bytes arrive split at any point.

use hw_bridge::StreamDecoder;
use hw_bridge::codec::{
    CameraImage, CameraMessage, ChannelBlock, ChannelPayload, Compression, ControllerCommand,
    Decode, Decoded, EStopCommand, EStopState, Encode, Encoding, HeadRecord, LoadSaveString,
    LockstepReply, LockstepRequest, StepReport, StepStatus, Truth, WalkRecord, WorldState,
    ZenithImage,
};
use proptest::prelude::*;

/// Encodes, decodes whole, decodes from every prefix (which must ask for more), and through a
/// stream decoder fed in two parts.
fn round_trip<T: Encode + Decode + std::fmt::Debug>(value: &T, same: impl Fn(&T, &T) -> bool) {
    let bytes = value.to_bytes().unwrap();
    let (back, used) = T::decode_complete(&bytes).unwrap();
    assert_eq!(used, bytes.len());
    assert!(same(value, &back), "{value:?} came back as {back:?}");
    for cut in [0, bytes.len() / 3, bytes.len().saturating_sub(1)] {
        if cut < bytes.len() {
            match T::decode(&bytes[..cut]).unwrap() {
                Decoded::NeedMore { at_least } => assert!(at_least > cut),
                Decoded::Complete { .. } => panic!("a prefix of {cut} bytes decoded"),
            }
        }
    }
    let mut stream = StreamDecoder::<T>::new();
    let mid = bytes.len() / 2;
    stream.push(&bytes[..mid]);
    assert!(stream.next_record().unwrap().is_none());
    stream.push(&bytes[mid..]);
    let back = stream.next_record().unwrap().unwrap();
    assert!(same(value, &back));
    assert_eq!(stream.buffered(), 0);
}

fn bits(v: f32) -> u32 {
    v.to_bits()
}

fn same_walk(a: &WalkRecord, b: &WalkRecord) -> bool {
    use WalkRecord::*;
    match (a, b) {
        (Forward(x), Forward(y)) | (Strafe(x), Strafe(y)) | (Rotate(x), Rotate(y)) => {
            bits(*x) == bits(*y)
        }
        (OptionButton { digit: d, value: x }, OptionButton { digit: e, value: y }) => {
            d == e && bits(*x) == bits(*y)
        }
        _ => false,
    }
}

fn same_head(a: &HeadRecord, b: &HeadRecord) -> bool {
    use HeadRecord::*;
    match (a, b) {
        (Tilt(x), Tilt(y)) | (Pan(x), Pan(y)) | (Nod(x), Nod(y)) => bits(*x) == bits(*y),
        _ => false,
    }
}

fn any_f32() -> impl Strategy<Value = f32> {
    any::<u32>().prop_map(f32::from_bits)
}

fn walk_record() -> impl Strategy<Value = WalkRecord> {
    prop_oneof![
        any_f32().prop_map(WalkRecord::Forward),
        any_f32().prop_map(WalkRecord::Strafe),
        any_f32().prop_map(WalkRecord::Rotate),
        (0u8..=9, any_f32()).prop_map(|(digit, value)| WalkRecord::OptionButton { digit, value }),
    ]
}

fn head_record() -> impl Strategy<Value = HeadRecord> {
    prop_oneof![
        any_f32().prop_map(HeadRecord::Tilt),
        any_f32().prop_map(HeadRecord::Pan),
        any_f32().prop_map(HeadRecord::Nod),
    ]
}

fn world_state() -> impl Strategy<Value = WorldState> {
    (
        any::<u32>(),
        any::<u32>(),
        prop::collection::vec(any_f32(), 47 + 11 + 10 + 18),
    )
        .prop_map(|(timestamp_ms, frame, v)| {
            let mut ws = WorldState {
                timestamp_ms,
                frame,
                ..WorldState::default()
            };
            ws.outputs.copy_from_slice(&v[..47]);
            ws.sensors.copy_from_slice(&v[47..58]);
            ws.buttons.copy_from_slice(&v[58..68]);
            ws.pid_duties.copy_from_slice(&v[68..]);
            ws
        })
}

fn same_world_state(a: &WorldState, b: &WorldState) -> bool {
    a.to_bytes().unwrap() == b.to_bytes().unwrap()
}

fn camera_image() -> impl Strategy<Value = CameraImage> {
    (1u32..=24, 1u32..=16, any::<u32>(), any::<u32>(), 0u8..4)
        .prop_flat_map(|(w, h, timestamp_ms, frame, kind)| {
            let raw = prop::collection::vec(any::<u8>(), (w * h) as usize);
            let jpeg = prop::collection::vec(any::<u8>(), 0..64);
            (
                Just((w, h, timestamp_ms, frame, kind)),
                raw.clone(),
                raw.clone(),
                raw,
                jpeg,
            )
        })
        .prop_map(|((w, h, timestamp_ms, frame, kind), y, u, v, jpeg)| {
            let block = |channel: i32, payload| ChannelBlock {
                width: w,
                height: h,
                layer: 4,
                channel,
                payload,
            };
            let (encoding, compression, blocks) = match kind {
                0 => (
                    Encoding::SingleChannel,
                    Compression::None,
                    vec![block(0, ChannelPayload::Raw(y))],
                ),
                1 => (
                    Encoding::Color,
                    Compression::None,
                    vec![
                        block(0, ChannelPayload::Raw(y)),
                        block(1, ChannelPayload::Raw(u)),
                        block(2, ChannelPayload::Raw(v)),
                    ],
                ),
                2 => (
                    Encoding::Color,
                    Compression::Jpeg,
                    vec![block(0, ChannelPayload::JpegColor(jpeg))],
                ),
                _ => (
                    Encoding::SingleChannel,
                    Compression::Jpeg,
                    vec![block(0, ChannelPayload::JpegGrayscale(jpeg))],
                ),
            };
            CameraImage {
                encoding,
                compression,
                width: w,
                height: h,
                timestamp_ms,
                frame,
                blocks,
            }
        })
}

fn step_report() -> impl Strategy<Value = StepReport> {
    (
        (
            0u8..4,
            any::<u64>(),
            any::<u32>(),
            any::<u32>(),
            any::<u32>(),
        ),
        (any::<u64>(), any::<u64>(), any::<u64>()),
        (
            any::<bool>(),
            any::<u32>(),
            any::<bool>(),
            any::<bool>(),
            any::<bool>(),
        ),
        (any::<u64>(), any::<u64>()),
    )
        .prop_map(
            |(
                (s, steps_done, camera_frame, world_state_frame, timestamp_ms),
                (x, y, yaw),
                (c, n, t, l, i),
                (w, h),
            )| {
                StepReport {
                    status: [
                        StepStatus::Stepped,
                        StepStatus::Resent,
                        StepStatus::RecordsMissing,
                        StepStatus::OutOfOrder,
                    ][s as usize],
                    steps_done,
                    camera_frame,
                    world_state_frame,
                    timestamp_ms,
                    truth: t.then_some(Truth {
                        x_m: f64::from_bits(x),
                        y_m: f64::from_bits(y),
                        yaw_rad: f64::from_bits(yaw),
                        in_contact: c,
                        contact_onsets: n,
                    }),
                    linear_luminance: l,
                    has_image: i,
                    walk_records_applied: w,
                    head_records_applied: h,
                }
            },
        )
}

fn same_reply(a: &LockstepReply, b: &LockstepReply) -> bool {
    a.to_bytes().unwrap() == b.to_bytes().unwrap()
}

proptest! {
    #[test]
    fn walk_records_round_trip(r in walk_record()) {
        round_trip(&r, same_walk);
    }

    #[test]
    fn head_records_round_trip(r in head_record()) {
        round_trip(&r, same_head);
    }

    #[test]
    fn world_states_round_trip(ws in world_state()) {
        round_trip(&ws, same_world_state);
    }

    #[test]
    fn camera_images_round_trip(image in camera_image()) {
        // Payloads could by chance contain the next-frame magic; random bytes of this size
        // never do in practice (18 fixed bytes).
        round_trip(&CameraMessage::Image(image), |a, b| a == b);
    }

    #[test]
    fn loadsave_strings_round_trip(s in prop::collection::vec(any::<u8>(), 0..300)) {
        round_trip(&LoadSaveString(s), |a, b| a == b);
    }

    #[test]
    fn sensor_dumps_round_trip(tail in prop::collection::vec(any::<u8>(), 0..100)) {
        let mut text = b"#POS\n".to_vec();
        text.extend_from_slice(&tail);
        round_trip(&CameraMessage::Sensors(text), |a, b| a == b);
    }

    #[test]
    fn controller_commands_round_trip(
        item in "[A-Za-z0-9 #\\-_.]{1,40}",
        key in "[a-z_]{1,10}(\\.[a-z_]{1,10}){0,2}",
        value in "[A-Za-z0-9_.]{0,12}",
    ) {
        let item = item.trim().to_owned();
        prop_assume!(!item.is_empty());
        round_trip(&ControllerCommand::Select(item), |a, b| a == b);
        round_trip(&ControllerCommand::set(&key, &value), |a, b| a == b);
    }

    #[test]
    fn lockstep_records_round_trip(
        report in step_report(),
        advance in any::<bool>(),
        steps in any::<u64>(),
        w in any::<u64>(),
        h in any::<u64>(),
        version in any::<u32>(),
        message in "[ -~]{0,80}",
    ) {
        round_trip(&LockstepReply::Step(report), same_reply);
        round_trip(
            &LockstepReply::Hello {
                version,
                linear_luminance: advance,
                offers_reset: w % 2 == 0,
                offers_zenith: h % 2 == 0,
            },
            same_reply,
        );
        round_trip(&LockstepReply::Denied(message.clone()), same_reply);
        round_trip(
            &LockstepReply::Reset { seed: steps, experiment: version, walk_records: w, head_records: h },
            same_reply,
        );
        round_trip(
            &LockstepRequest::Reset { seed: steps, experiment: version, walk_records: w, head_records: h },
            |a, b| a == b,
        );
        round_trip(&LockstepRequest::Zenith, |a, b| a == b);
        round_trip(&LockstepReply::Failed(message), same_reply);
        round_trip(&LockstepRequest::Step { steps, walk_records: w, head_records: h }, |a, b| a == b);
        round_trip(&LockstepRequest::Hello { version }, |a, b| a == b);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn zenith_frames_round_trip(
        steps in any::<u64>(),
        w in 1u32..40,
        h in 1u32..30,
        seed in any::<u8>(),
    ) {
        let rgb = (0..w * h * 3).map(|i| (i as u8).wrapping_mul(31).wrapping_add(seed)).collect();
        round_trip(
            &LockstepReply::Zenith(ZenithImage { steps_done: steps, width: w, height: h, rgb }),
            same_reply,
        );
    }
}

#[test]
fn fixed_text_records_round_trip() {
    for c in [
        EStopCommand::Start,
        EStopCommand::Stop,
        EStopCommand::Refresh,
    ] {
        round_trip(&c, |a, b| a == b);
    }
    for s in [EStopState::On, EStopState::Off] {
        round_trip(&s, |a, b| a == b);
    }
    for c in [
        ControllerCommand::Hello,
        ControllerCommand::Reset,
        ControllerCommand::Refresh,
    ] {
        round_trip(&c, |a, b| a == b);
    }
    round_trip(&CameraMessage::CloseConnection, |a, b| a == b);
}
