//! The walk sender re-sends the newest command at least every `walk_resend_interval` (the walk
//! server stops after 3 s of silence) and, like the head sender, sends it again after a dropped
//! connection without a new call.

mod common;

use std::net::TcpListener;
use std::sync::mpsc;
use std::time::Duration;

use common::test_timeouts;
use hw_bridge::StreamDecoder;
use hw_bridge::client::{CommandKind, CommandSender, Endpoint, FaultLog};
use hw_bridge::codec::{HeadRecord, WalkRecord};

/// A walk server that forwards each record it decodes, and closes the first connection after
/// `close_after` records.
fn record_server<R: hw_bridge::codec::Decode + Send + 'static>(
    close_after: Option<usize>,
) -> (std::net::SocketAddr, mpsc::Receiver<(usize, R)>) {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    let (tx, rx) = mpsc::sync_channel(1024);
    std::thread::Builder::new()
        .name("test-record-server".into())
        .spawn(move || {
            for (n, stream) in listener.incoming().enumerate() {
                let Ok(mut stream) = stream else { return };
                let mut decoder = StreamDecoder::<R>::new();
                let mut count = 0;
                while let Ok(r) = decoder.read_record(&mut stream) {
                    count += 1;
                    if tx.send((n, r)).is_err() {
                        return;
                    }
                    if n == 0 && Some(count) == close_after {
                        break;
                    }
                }
                drop(stream);
            }
        })
        .unwrap();
    (addr, rx)
}

#[test]
fn the_walk_command_is_re_sent_without_new_calls() {
    let (addr, rx) = record_server::<WalkRecord>(None);
    let mut t = test_timeouts();
    t.walk_resend_interval = Duration::from_millis(100);
    let sender = CommandSender::spawn(
        CommandKind::Walk,
        Endpoint {
            server: "walk",
            addr,
            kind: None,
        },
        t,
        None,
        FaultLog::new(),
        Some(t.walk_resend_interval),
    )
    .unwrap();
    sender.send([0.5, 0.0, -0.25]).unwrap();
    // Three sends of the same command: nine records, f s r each time.
    let records: Vec<WalkRecord> = (0..9)
        .map(|_| {
            rx.recv_timeout(Duration::from_secs(10))
                .expect("a record")
                .1
        })
        .collect();
    for triple in records.chunks(3) {
        assert_eq!(
            triple,
            [
                WalkRecord::Forward(0.5),
                WalkRecord::Strafe(0.0),
                WalkRecord::Rotate(-0.25)
            ]
        );
    }
    // The third write may not have returned yet; the first two have.
    assert!(sender.records_written() >= 6);
}

#[test]
fn the_head_command_is_sent_again_on_a_new_connection_after_a_drop() {
    let (addr, rx) = record_server::<HeadRecord>(Some(3));
    let faults = FaultLog::new();
    let sender = CommandSender::spawn(
        CommandKind::Head,
        Endpoint {
            server: "head",
            addr,
            kind: None,
        },
        test_timeouts(),
        None,
        faults.clone(),
        None,
    )
    .unwrap();
    sender.send([-0.5, 0.25, 1.0]).unwrap();
    let first: Vec<_> = (0..3)
        .map(|_| rx.recv_timeout(Duration::from_secs(10)).unwrap())
        .collect();
    assert!(first.iter().all(|(conn, _)| *conn == 0));
    // The server closed the connection; no new call, yet the newest command arrives again.
    let again: Vec<_> = (0..3)
        .map(|_| rx.recv_timeout(Duration::from_secs(10)).unwrap())
        .collect();
    assert!(again.iter().all(|(conn, _)| *conn == 1), "{again:?}");
    assert_eq!(
        again.into_iter().map(|(_, r)| r).collect::<Vec<_>>(),
        HeadRecord::all_joints(-0.5, 0.25, 1.0)
    );
    let text: Vec<String> = faults.take().0.iter().map(|f| f.to_string()).collect();
    assert!(
        text.iter().any(|t| t.contains("closed the connection")),
        "{text:?}"
    );
}
