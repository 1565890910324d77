//! Guards the tracker's commands: `aibo-nav track IMG --json --annotate OUT.png` on a rendered
//! frame, `aibo-nav track --zenith dir:PATH --json` (one JSON object per line, the ROI carried
//! from frame to frame), and `aibo-nav experiment tracking --quick` (`DIR/tracking.json` with
//! the fields, meeting its goals on the quick drive, and `DIR/tracking.png`).

use std::process::{Command, Output};

fn aibo_nav(args: &[&str]) -> Output {
    let o = Command::new(env!("CARGO_BIN_EXE_aibo-nav"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("NODEVICE_SELECT", "1")
        .args(args)
        .output()
        .expect("the binary runs");
    assert!(
        o.status.success(),
        "aibo-nav {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

#[test]
fn track_prints_the_robot_and_the_goal_of_an_image_and_of_a_stream() {
    let dir = tempfile::tempdir().unwrap();
    let frame = dir.path().join("z.png");
    let frame = frame.to_str().unwrap();
    aibo_nav(&[
        "render",
        "--camera",
        "zenith",
        "--pose",
        "-1.2,0.1,30",
        "--out",
        frame,
    ]);
    let annotated = dir.path().join("a.png");
    let o = aibo_nav(&[
        "track",
        frame,
        "--json",
        "--annotate",
        annotated.to_str().unwrap(),
    ]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["status"], "found", "{v}");
    let robot = &v["robot"];
    assert!((robot["x_m"].as_f64().unwrap() + 1.2).abs() < 0.01, "{v}");
    assert!((robot["y_m"].as_f64().unwrap() - 0.1).abs() < 0.01, "{v}");
    assert!(
        (robot["heading_deg"].as_f64().unwrap() - 30.0).abs() < 3.0,
        "{v}"
    );
    for key in ["x_px", "y_px"] {
        assert!(robot[key].is_f64() && v["goal"][key].is_f64(), "{v}");
    }
    assert!(v["goal"].get("heading_deg").is_none());
    assert!(v["distance_m"].is_f64() && v["phi_deg"].is_f64(), "{v}");
    assert_eq!(v["in_workspace"], true);
    let a = image::open(&annotated).unwrap();
    assert_eq!((a.width(), a.height()), (480, 360));
    // The human summary.
    let o = aibo_nav(&["track", frame]);
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("found: robot at (-1.200, 0.100) m"));
    // A stream: three frames of the simulator's standing robot, recorded and replayed.
    let rec = dir.path().join("rec");
    aibo_nav(&[
        "zenith-grab",
        "--zenith",
        "sim",
        "--frames",
        "3",
        "--out",
        rec.to_str().unwrap(),
    ]);
    let o = aibo_nav(&[
        "track",
        "--zenith",
        &format!("dir:{}", rec.display()),
        "--json",
    ]);
    let lines: Vec<serde_json::Value> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).expect("one JSON object per line"))
        .collect();
    assert_eq!(lines.len(), 3);
    for (k, line) in lines.iter().enumerate() {
        assert_eq!(line["frame"], k);
        assert_eq!(line["status"], "found", "{line}");
    }
}

#[test]
fn the_tracking_experiment_writes_its_table_and_meets_the_goals_on_the_quick_drive() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let o = aibo_nav(&["experiment", "tracking", "--quick", "--out", out]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("huge time reduction"), "{stdout}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("tracking.json")).unwrap())
            .unwrap();
    assert!(v["thesis"].is_null());
    assert!(v["timing"].is_object());
    for mode in ["roi", "full"] {
        for field in [
            "ms_per_frame",
            "detection_rate",
            "false_detections",
            "position_error_cm_median",
            "position_error_cm_p95",
            "heading_error_deg_median",
        ] {
            for kind in ["clear", "occluded"] {
                assert!(
                    v[mode][field][kind].is_number(),
                    "{mode}.{field}.{kind}: {v}"
                );
            }
        }
        let m = &v[mode];
        assert!(
            m["detection_rate"]["clear"].as_f64().unwrap() >= 0.99,
            "{m}"
        );
        for kind in ["clear", "occluded"] {
            assert_eq!(m["false_detections"][kind], 0, "{mode} {kind}: {m}");
            assert!(
                m["position_error_cm_median"][kind].as_f64().unwrap() < 2.0,
                "{m}"
            );
            assert!(
                m["heading_error_deg_median"][kind].as_f64().unwrap() < 3.0,
                "{m}"
            );
        }
    }
    let png = image::open(dir.path().join("tracking.png")).unwrap();
    assert_eq!((png.width(), png.height()), (480, 360));
}
