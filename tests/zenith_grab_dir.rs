//! `zenith-grab --zenith dir:PATH` replays a recording in name order and writes the frames
//! unchanged; a recording that runs out, or changes size, is a clear error.

use std::path::Path;
use std::process::Command;

fn write_frame(path: &Path, w: u32, h: u32, seed: u8) {
    let img = image::RgbImage::from_fn(w, h, |x, y| {
        image::Rgb([seed, (x % 256) as u8, (y as u8).wrapping_add(seed)])
    });
    img.save(path).unwrap();
}

fn grab(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_aibo-nav"))
        .arg("zenith-grab")
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn a_recording_is_replayed_in_name_order_and_written_unchanged() {
    let rec = tempfile::tempdir().unwrap();
    // Written out of order: the source sorts by name.
    write_frame(&rec.path().join("b.png"), 48, 36, 2);
    write_frame(&rec.path().join("a.png"), 48, 36, 1);
    write_frame(&rec.path().join("c.png"), 48, 36, 3);
    std::fs::write(rec.path().join("notes.txt"), "not a frame").unwrap();
    let out = tempfile::tempdir().unwrap();
    let result = grab(&[
        "--zenith",
        &format!("dir:{}", rec.path().display()),
        "--frames",
        "3",
        "--out",
        &out.path().display().to_string(),
        "--json",
    ]);
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&result.stdout).unwrap();
    assert_eq!(report["frames"], 3);
    assert_eq!(
        (report["width"].as_u64(), report["height"].as_u64()),
        (Some(48), Some(36))
    );
    for (i, name) in ["a.png", "b.png", "c.png"].iter().enumerate() {
        let written = image::open(out.path().join(format!("zenith_{i:06}.png")))
            .unwrap()
            .to_rgb8();
        let original = image::open(rec.path().join(name)).unwrap().to_rgb8();
        assert_eq!(written, original, "frame {i}");
    }
}

#[test]
fn asking_for_more_frames_than_recorded_fails_naming_the_recording() {
    let rec = tempfile::tempdir().unwrap();
    write_frame(&rec.path().join("a.png"), 8, 8, 1);
    let out = tempfile::tempdir().unwrap();
    let result = grab(&[
        "--zenith",
        &format!("dir:{}", rec.path().display()),
        "--frames",
        "2",
        "--out",
        &out.path().display().to_string(),
    ]);
    assert!(!result.status.success());
    let err = String::from_utf8_lossy(&result.stderr);
    assert!(err.contains("ends after 1 frames"), "{err}");
}

#[test]
fn a_frame_of_another_size_is_refused_by_name() {
    let rec = tempfile::tempdir().unwrap();
    write_frame(&rec.path().join("a.png"), 8, 8, 1);
    write_frame(&rec.path().join("b.png"), 9, 8, 1);
    let out = tempfile::tempdir().unwrap();
    let result = grab(&[
        "--zenith",
        &format!("dir:{}", rec.path().display()),
        "--frames",
        "2",
        "--out",
        &out.path().display().to_string(),
    ]);
    assert!(!result.status.success());
    let err = String::from_utf8_lossy(&result.stderr);
    assert!(
        err.contains("b.png") && err.contains("9×8 differs"),
        "{err}"
    );
}

#[test]
fn an_unknown_source_is_a_usage_error() {
    let result = grab(&["--zenith", "usb:0", "--frames", "1", "--out", "x"]);
    assert!(!result.status.success());
    assert!(String::from_utf8_lossy(&result.stderr).contains("expected sim, dir:PATH or v4l2"));
}
