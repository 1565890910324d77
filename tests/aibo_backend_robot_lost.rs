//! A fake robot killed in the middle of `drive --backend aibo` ends the drive with the
//! documented error (the server named, "not reachable within 15.0 s") within the reconnection
//! deadline plus one second of the kill. (A bound on a deadline, checked generously, is
//! behaviour, not a benchmark.)

mod common;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::fake_aibo::{BIN, FakeAiboProcess};

/// The port offset of this file's fake robot (ARCHITECTURE.md lists the tests' offsets).
const PORT_OFFSET: &str = "11100";
/// The bridge's default reconnection deadline, which the README promises.
const DEADLINE: Duration = Duration::from_secs(15);

#[test]
fn a_robot_killed_mid_drive_ends_it_with_the_documented_error_within_the_deadline() {
    let fake = FakeAiboProcess::start(&["--no-render", "--port-offset", PORT_OFFSET]);
    let dir = tempfile::tempdir().unwrap();
    let stderr_path = dir.path().join("drive.stderr");
    let mut drive = Command::new(BIN)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "drive",
            "--cmd",
            "walk 0.5,0,0 for 120s",
            "--backend",
            "aibo",
            "--addr",
            "127.0.0.1",
            "--port-offset",
            PORT_OFFSET,
            "--out",
        ])
        .arg(dir.path().join("out"))
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(&stderr_path).unwrap())
        .spawn()
        .unwrap();
    // Walking: the walk server has had a client for a second.
    let started = Instant::now();
    while !fake.log_text().contains("walk server: client") {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "the drive never connected its walk: {}",
            fake.log_text()
        );
        assert!(drive.try_wait().unwrap().is_none(), "the drive ended early");
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(Duration::from_secs(1));
    drop(fake); // killed (SIGKILL) and reaped: every port refuses from now on
    let killed = Instant::now();
    let status = loop {
        if let Some(status) = drive.try_wait().unwrap() {
            break status;
        }
        if killed.elapsed() > Duration::from_secs(120) {
            let _ = drive.kill();
            panic!("the drive never ended");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let took = killed.elapsed();
    let stderr = std::fs::read_to_string(&stderr_path).unwrap();
    eprintln!("the drive ended {took:?} after the kill");
    assert!(!status.success(), "{stderr}");
    assert!(
        stderr.contains("server at 127.0.0.1:") && stderr.contains("not reachable within 15.0 s"),
        "{stderr}"
    );
    assert!(
        took <= DEADLINE + Duration::from_secs(1),
        "the drive ended {took:?} after the kill: {stderr}"
    );
}
