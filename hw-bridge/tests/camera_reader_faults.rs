//! The camera and world-state readers against small scripted servers that fail the way wireless
//! links do: the connection drops mid-frame, a frame is cut short, garbage arrives, the stream
//! stalls, the server goes away for good. The reader reports each fault, recovers where it can,
//! and never hands out a partial frame.

mod common;

use std::time::{Duration, Instant};

use common::{Act, ScriptedServer, camera_frame_bytes, frame_pixels, test_timeouts};
use hw_bridge::client::{CameraReader, Endpoint, FaultLog, LinkError, WorldStateReader};
use hw_bridge::codec::{ChannelPayload, Encode, WorldState};

fn endpoint(server: &ScriptedServer) -> Endpoint {
    Endpoint {
        server: "camera",
        addr: server.addr,
        kind: None,
    }
}

/// Collects frames until `last` is seen (or 10 s pass), checking every frame is whole: its
/// pixels are exactly its frame number's pattern.
/// A camera reader of `server` with the test timeouts and no stall watchdog, and its fault log.
fn spawn_reader(server: &ScriptedServer) -> (CameraReader, FaultLog) {
    let faults = FaultLog::new();
    let reader = CameraReader::spawn(
        endpoint(server),
        test_timeouts(),
        None,
        faults.clone(),
        None,
    )
    .unwrap();
    (reader, faults)
}

fn frames_until(reader: &CameraReader, last: u32) -> Vec<u32> {
    let mut seen = Vec::new();
    let mut seq = 0;
    let give_up = Instant::now() + Duration::from_secs(10);
    while Instant::now() < give_up {
        let Some((s, image)) = reader
            .latest()
            .wait_for(seq, Duration::from_millis(100), |_| true)
            .unwrap()
        else {
            continue;
        };
        seq = s;
        let block = image.luminance_block().expect("a Y block");
        assert_eq!(
            block.payload,
            ChannelPayload::Raw(frame_pixels(image.frame, 32, 24)),
            "frame {} is not whole",
            image.frame
        );
        seen.push(image.frame);
        if image.frame == last {
            break;
        }
    }
    seen
}

fn faults_text(faults: &FaultLog) -> String {
    faults
        .take()
        .0
        .iter()
        .map(|f| f.to_string())
        .collect::<Vec<_>>()
        .join("\n")
}

fn gap() -> Act {
    Act::Sleep(Duration::from_millis(60))
}

#[test]
fn a_connection_dropped_mid_frame_is_reported_and_the_reader_reconnects() {
    let half = camera_frame_bytes(2)[..400].to_vec();
    let server = ScriptedServer::start(vec![
        vec![Act::Send(camera_frame_bytes(1)), gap(), Act::Send(half)],
        vec![
            Act::Send(camera_frame_bytes(3)),
            gap(),
            Act::Send(camera_frame_bytes(4)),
            Act::Hold,
        ],
    ]);
    let (reader, faults) = spawn_reader(&server);
    let seen = frames_until(&reader, 4);
    assert!(
        !seen.contains(&2),
        "the cut frame 2 was handed out: {seen:?}"
    );
    assert_eq!(seen.last(), Some(&4), "{seen:?}");
    let text = faults_text(&faults);
    assert!(text.contains("inside a record"), "{text}");
    assert!(reader.connections() >= 2);
}

#[test]
fn a_frame_cut_short_is_dropped_and_the_stream_resynchronises_without_reconnecting() {
    let frame2 = camera_frame_bytes(2);
    let cut = frame2[..frame2.len() - 300].to_vec();
    let server = ScriptedServer::start(vec![vec![
        Act::Send(camera_frame_bytes(1)),
        gap(),
        Act::Send(cut),
        Act::Send(camera_frame_bytes(3)),
        gap(),
        Act::Send(camera_frame_bytes(4)),
        Act::Hold,
    ]]);
    let (reader, faults) = spawn_reader(&server);
    let seen = frames_until(&reader, 4);
    assert!(!seen.contains(&2), "{seen:?}");
    assert!(seen.contains(&3), "{seen:?}");
    let text = faults_text(&faults);
    assert!(text.contains("frame 2 is truncated"), "{text}");
    assert!(text.contains("resynchronised"), "{text}");
    assert_eq!(reader.connections(), 1);
}

#[test]
fn garbage_is_a_reported_protocol_error_and_the_reader_starts_over() {
    let garbage: Vec<u8> = (0..2000u32).map(|i| (i * 131 % 251) as u8).collect();
    let server = ScriptedServer::start(vec![
        vec![Act::Send(camera_frame_bytes(1)), gap(), Act::Send(garbage)],
        vec![Act::Send(camera_frame_bytes(5)), Act::Hold],
    ]);
    let (reader, faults) = spawn_reader(&server);
    let seen = frames_until(&reader, 5);
    assert_eq!(seen.last(), Some(&5), "{seen:?}");
    let text = faults_text(&faults);
    assert!(
        text.contains("camera message") && text.contains("at byte"),
        "{text}"
    );
    assert_eq!(reader.connections(), 2);
}

#[test]
fn a_stalled_stream_is_reported_after_the_stall_timeout_and_reopened() {
    let half = camera_frame_bytes(2)[..500].to_vec();
    let server = ScriptedServer::start(vec![
        vec![Act::Send(camera_frame_bytes(1)), Act::Send(half), Act::Hold],
        vec![Act::Send(camera_frame_bytes(3)), Act::Hold],
    ]);
    let faults = FaultLog::new();
    let t = test_timeouts();
    let reader = CameraReader::spawn(
        endpoint(&server),
        t,
        None,
        faults.clone(),
        Some(t.stall_timeout),
    )
    .unwrap();
    let seen = frames_until(&reader, 3);
    assert_eq!(seen.last(), Some(&3), "{seen:?}");
    assert!(!seen.contains(&2));
    let text = faults_text(&faults);
    assert!(text.contains("stalled"), "{text}");
    assert!(
        text.contains("500 bytes of a partial record dropped"),
        "{text}"
    );
}

#[test]
fn close_connection_from_the_robot_makes_the_reader_reconnect() {
    let close = hw_bridge::codec::CameraMessage::CloseConnection
        .to_bytes()
        .unwrap();
    let server = ScriptedServer::start(vec![
        vec![
            Act::Send(camera_frame_bytes(1)),
            gap(),
            Act::Send(close),
            Act::Hold,
        ],
        vec![Act::Send(camera_frame_bytes(2)), Act::Hold],
    ]);
    let (reader, faults) = spawn_reader(&server);
    assert_eq!(frames_until(&reader, 2).last(), Some(&2));
    assert!(faults_text(&faults).contains("CloseConnection"));
}

#[test]
fn a_server_gone_for_good_fails_the_reader_after_the_deadline_with_a_clear_error() {
    let server = ScriptedServer::start(vec![vec![Act::Send(camera_frame_bytes(1))]]);
    let ep = endpoint(&server);
    let mut t = test_timeouts();
    t.reconnect_deadline = Duration::from_millis(700);
    let faults = FaultLog::new();
    let reader = CameraReader::spawn(ep, t, None, faults, None).unwrap();
    // Let it read frame 1 and see the close, then take the server away.
    reader
        .latest()
        .wait_for(0, Duration::from_secs(5), |_| true)
        .unwrap()
        .expect("frame 1");
    drop(server);
    let err = loop {
        match reader
            .latest()
            .wait_for(1, Duration::from_secs(10), |_| true)
        {
            Err(e) => break e,
            Ok(Some(_)) => continue,
            Ok(None) => panic!("the reader neither failed nor delivered"),
        }
    };
    assert!(matches!(err, LinkError::Unreachable { .. }), "{err}");
    let text = err.to_string();
    assert!(
        text.contains("camera server") && text.contains("not reachable within"),
        "{text}"
    );
}

#[test]
fn the_world_state_reader_recovers_from_a_record_cut_by_a_dropped_connection() {
    let record = |frame| {
        WorldState {
            frame,
            timestamp_ms: frame * 32,
            ..WorldState::default()
        }
        .to_bytes()
        .unwrap()
    };
    let server = ScriptedServer::start(vec![
        vec![
            Act::Send(record(1)),
            gap(),
            Act::Send(record(2)[..100].to_vec()),
        ],
        vec![Act::Send(record(3)), Act::Hold],
    ]);
    let faults = FaultLog::new();
    let reader = WorldStateReader::spawn(
        Endpoint {
            server: "world state",
            addr: server.addr,
            kind: None,
        },
        test_timeouts(),
        None,
        faults.clone(),
        None,
    )
    .unwrap();
    let (_, ws) = reader
        .latest()
        .wait_for(0, Duration::from_secs(10), |w| w.frame == 3)
        .unwrap()
        .expect("record 3");
    assert_eq!(ws.timestamp_ms, 96);
    assert!(faults_text(&faults).contains("100 bytes of it dropped"));
}
