//! `act --backend aibo` checks the robot's frame size against the world's robot camera: a fake
//! robot serving 104×80 frames (another of the ERS-7's 13:10 layers) runs FORWARD with the
//! intrinsics scaled to them and one warning; one serving 160×120 (4:3, what Tekkotsu's host
//! simulator sends) is refused with both sizes named.

mod common;

use common::fake_aibo::{FakeAiboProcess, aibo_nav, assert_success};

/// Runs `act FORWARD` (the default world's 208×160 camera) against a lockstep fake robot
/// rendering `world` at `offset` (ARCHITECTURE.md lists the tests' offsets).
fn act_against(world: &str, offset: &str) -> (std::process::Output, FakeAiboProcess) {
    let fake = FakeAiboProcess::start(&["--lockstep", "--world", world, "--port-offset", offset]);
    let dir = tempfile::tempdir().unwrap();
    let out = aibo_nav(
        &[
            "act",
            "FORWARD",
            "--backend",
            "aibo",
            "--addr",
            "127.0.0.1",
            "--port-offset",
            offset,
        ],
        dir.path(),
    );
    (out, fake)
}

#[test]
fn frames_of_another_layer_run_with_scaled_intrinsics_and_one_warning() {
    let (out, fake) = act_against("tests/worlds/tmaze-104x80.ron", "10900");
    assert_success(&out, "act against 104×80 frames", Some(&fake));
    let stderr = String::from_utf8_lossy(&out.stderr);
    let warnings: Vec<&str> = stderr
        .lines()
        .filter(|l| l.contains("intrinsics are scaled"))
        .collect();
    assert_eq!(warnings.len(), 1, "{stderr}");
    let w = warnings[0];
    assert!(
        w.contains("104×80") && w.contains("208×160") && w.contains("cx 52.0, cy 40.0"),
        "{w}"
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("FORWARD"), "{stdout}");
}

#[test]
fn frames_of_another_aspect_ratio_are_refused_naming_both_sizes() {
    let (out, fake) = act_against("tests/worlds/tmaze-160x120.ron", "11000");
    assert!(
        !out.status.success(),
        "act ran on 160×120 frames with 208×160 intrinsics; fake-aibo:\n{}",
        fake.log_text()
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("160×120") && stderr.contains("208×160"),
        "{stderr}"
    );
}
