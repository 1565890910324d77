//! `zenith-grab --zenith sim` records the renderer's zenith view: 480×360 sRGB frames in which
//! the robot's red marker lies where the start pose projects (compared with a tolerance, as GPU
//! output must be).

use std::process::Command;

#[test]
fn the_sim_source_shows_the_robot_at_its_start_pose() {
    let out = tempfile::tempdir().unwrap();
    let result = Command::new(env!("CARGO_BIN_EXE_aibo-nav"))
        .args([
            "zenith-grab",
            "--zenith",
            "sim",
            "--frames",
            "2",
            "--json",
            "--out",
        ])
        .arg(out.path())
        .output()
        .unwrap();
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&result.stdout).unwrap();
    assert_eq!(report["frames"], 2);
    assert_eq!(report["source"], "sim");
    for i in 0..2 {
        let img = image::open(out.path().join(format!("zenith_{i:06}.png")))
            .unwrap()
            .to_rgb8();
        assert_eq!(img.dimensions(), (480, 360));
        // Red marker pixels in the left half (the goal's red squares are in the right half).
        let (mut n, mut su, mut sv) = (0u32, 0.0, 0.0);
        for (u, v, p) in img.enumerate_pixels() {
            let [r, g, b] = p.0;
            if u < 240 && r > 180 && g < 80 && b < 80 {
                n += 1;
                su += u as f64;
                sv += v as f64;
            }
        }
        assert!(n > 10, "frame {i}: no robot marker");
        // The start (−1.2, 0) m heading +x, seen from 2.7 m with a 70° field of view (127 px/m
        // on the plot); the red marker sits at the robot's rear, about 0.14 m behind the body
        // origin: u ≈ 240 − 1.34 · 127 ≈ 70, v ≈ 180. The tolerance (15 px ≈ 12 cm) covers the
        // start-pose perturbation.
        let (cu, cv) = (su / n as f64, sv / n as f64);
        assert!(
            (cu - 70.0).abs() < 15.0 && (cv - 180.0).abs() < 15.0,
            "frame {i}: marker at ({cu:.0}, {cv:.0})"
        );
    }
}
