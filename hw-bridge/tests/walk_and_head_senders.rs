//! The walk and head senders send each command once (the caller keeps commands alive; the
//! drive loop does, every second), and send the newest one again after a dropped connection
//! without a new call.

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
fn each_walk_command_is_sent_once_and_again_only_when_the_caller_sends_it() {
    let (addr, rx) = record_server::<WalkRecord>(None);
    let sender = CommandSender::spawn(
        CommandKind::Walk,
        Endpoint {
            server: "walk",
            addr,
            kind: None,
        },
        test_timeouts(),
        None,
        FaultLog::new(),
    )
    .unwrap();
    let triple = [
        WalkRecord::Forward(0.5),
        WalkRecord::Strafe(0.0),
        WalkRecord::Rotate(-0.25),
    ];
    let next = || {
        rx.recv_timeout(Duration::from_secs(10))
            .expect("a record")
            .1
    };
    sender.send([0.5, 0.0, -0.25]).unwrap();
    assert_eq!([next(), next(), next()], triple);
    // Nothing more without a call: no heartbeat of the sender's own (1.5 s is longer than any
    // keep-alive period; silence is what is checked, not a duration).
    assert!(rx.recv_timeout(Duration::from_millis(1500)).is_err());
    // The caller's keep-alive: the same command again is sent again.
    sender.send([0.5, 0.0, -0.25]).unwrap();
    assert_eq!([next(), next(), next()], triple);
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
