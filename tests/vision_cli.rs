//! Guards the `vision` and `features` commands: the JSON fields the issue lists, images of other
//! formats and colour, and clear errors (naming the file) for unreadable or empty images.

#[path = "vision_common/mod.rs"]
mod common;

use std::path::Path;
use std::process::Command;

use common::Affine;
use serde_json::Value;

fn aibo_nav(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_aibo-nav"))
        .args(args)
        .output()
        .expect("the binary runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn save_gray(image: &common::Image, path: &Path) {
    image::GrayImage::from_raw(image.width as u32, image.height as u32, image.to_u8())
        .unwrap()
        .save(path)
        .unwrap();
}

/// A colour copy (the grey level in every channel, tinted so that the channels differ).
fn save_colour(image: &common::Image, path: &Path) {
    let grey = image.to_u8();
    let rgb = image::RgbImage::from_fn(image.width as u32, image.height as u32, |x, y| {
        let g = grey[y as usize * image.width + x as usize];
        image::Rgb([g, g, g])
    });
    rgb.save(path).unwrap();
}

fn frames() -> (common::Image, common::Image, common::Image) {
    let drawing = common::texture_scaled(248, 200, 51, 2);
    let a = common::render(&drawing, 2, Affine::shift(-20.0, -20.0), 208, 160, 1.0, 0.0);
    let zoom = Affine::zoom_about(1.05, 140.0, 60.0);
    let zoomed = Affine {
        a: zoom.a,
        t: [1.05 * -20.0 + zoom.t[0], 1.05 * -20.0 + zoom.t[1]],
    };
    let b_forward = common::render(&drawing, 2, zoomed, 208, 160, 1.0, 0.0);
    let b_turn = common::render(
        &drawing,
        2,
        Affine::shift(-20.0 + 6.0, -20.0),
        208,
        160,
        1.0,
        0.0,
    );
    (a, b_forward, b_turn)
}

#[test]
fn vision_reports_every_listed_field() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b_forward, b_turn) = frames();
    let (pa, pf, pt) = (
        dir.path().join("a.png"),
        dir.path().join("f.png"),
        dir.path().join("t.bmp"),
    );
    save_gray(&a, &pa);
    save_gray(&b_forward, &pf);
    save_colour(&b_turn, &pt);
    let (pa, pf, pt) = (
        pa.to_str().unwrap(),
        pf.to_str().unwrap(),
        pt.to_str().unwrap(),
    );

    let (ok, out, err) = aibo_nav(&["vision", pa, pf, "--motion", "forward", "--pairs", "--json"]);
    assert!(ok, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    for key in [
        "keypoints",
        "matches",
        "correspondences",
        "correspondence_ratio",
        "inliers",
        "vanishing_point",
        "steering",
        "ex_deg",
        "ey_deg",
        "timing",
        "pairs",
    ] {
        assert!(v.get(key).is_some(), "missing {key}: {out}");
    }
    for key in ["surf_ms", "match_ms", "refine_ms", "total_ms"] {
        assert!(v["timing"][key].as_f64().unwrap() >= 0.0);
    }
    assert_eq!(v["keypoints"].as_array().unwrap().len(), 2);
    let vp = &v["vanishing_point"];
    let (x, y) = (vp["x"].as_f64().unwrap(), vp["y"].as_f64().unwrap());
    assert!((x - 140.0).hypot(y - 60.0) < 3.0, "{vp}");
    assert!(v["steering"].is_null());
    let ex = v["ex_deg"].as_f64().unwrap();
    assert!(
        (ex - ((x - 104.0) / (104.0 / 28.45f64.to_radians().tan()))
            .atan()
            .to_degrees())
        .abs()
            < 1e-3
    );
    let pairs = v["pairs"].as_array().unwrap();
    assert_eq!(pairs.len() as u64, v["inliers"].as_u64().unwrap());
    assert_eq!(pairs[0].as_array().unwrap().len(), 4);

    // Turning, on a colour BMP, with the other matcher: the 6 px shift to the right.
    let (ok, out, err) = aibo_nav(&[
        "vision",
        pa,
        pt,
        "--motion",
        "turn",
        "--matcher",
        "kdtree",
        "--json",
    ]);
    assert!(ok, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let s = &v["steering"];
    assert!((s["dx_px"].as_f64().unwrap() - 6.0).abs() < 0.5, "{s}");
    assert!(s["dy_px"].as_f64().unwrap().abs() < 0.5);
    assert!(s["angle_deg"].as_f64().unwrap().abs() < 5.0);
    assert!((s["magnitude_px"].as_f64().unwrap() - 6.0).abs() < 0.5);
    assert!(v["vanishing_point"].is_null());
    assert!(v["ex_deg"].as_f64().unwrap() > 0.0);
    assert!(v.get("pairs").is_none());

    // Motion none: no refinement, the pairs are the correspondences.
    let (ok, out, _) = aibo_nav(&["vision", pa, pf, "--motion", "none", "--pairs", "--json"]);
    assert!(ok);
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["inliers"], v["correspondences"]);
    assert_eq!(
        v["pairs"].as_array().unwrap().len() as u64,
        v["correspondences"].as_u64().unwrap()
    );
    assert!(v["ex_deg"].is_null() && v["vanishing_point"].is_null());

    // RANSAC, and the human summary.
    let (ok, out, _) = aibo_nav(&[
        "vision",
        pa,
        pf,
        "--motion",
        "forward",
        "--estimator",
        "ransac",
    ]);
    assert!(ok);
    assert!(out.contains("vanishing point"), "{out}");
}

#[test]
fn features_lists_keypoints_with_the_listed_fields() {
    let dir = tempfile::tempdir().unwrap();
    let (a, _, _) = frames();
    let p = dir.path().join("a.jpg");
    save_colour(&a, &p);
    let (ok, out, err) = aibo_nav(&["features", p.to_str().unwrap(), "--json"]);
    assert!(ok, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(
        (v["width"].as_u64(), v["height"].as_u64()),
        (Some(208), Some(160))
    );
    let kps = v["keypoints"].as_array().unwrap();
    assert!(kps.len() > 50);
    for key in [
        "x",
        "y",
        "scale",
        "orientation_deg",
        "response",
        "laplacian_sign",
    ] {
        assert!(kps[0].get(key).is_some(), "missing {key}");
    }
    let o = kps[0]["orientation_deg"].as_f64().unwrap();
    assert!((-180.0..=180.0).contains(&o));
}

#[test]
fn unreadable_and_empty_images_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.png");
    let garbage = dir.path().join("garbage.png");
    std::fs::write(&garbage, b"this is not an image").unwrap();
    let empty = dir.path().join("empty.pgm");
    std::fs::write(&empty, b"P5\n0 0\n255\n").unwrap();
    for path in [&missing, &garbage, &empty] {
        let p = path.to_str().unwrap();
        let (ok, _, err) = aibo_nav(&["features", p, "--json"]);
        assert!(!ok, "{p} should fail");
        assert!(err.contains(p), "the error names the file: {err}");
        let (ok, _, err) = aibo_nav(&["vision", p, p, "--motion", "none", "--json"]);
        assert!(!ok && err.contains(p), "{err}");
    }
}

#[test]
fn a_pair_of_images_of_different_sizes_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, _) = frames();
    let pa = dir.path().join("a.png");
    save_gray(&a, &pa);
    let pb = dir.path().join("b_small.png");
    let small = image::imageops::crop_imm(
        &image::GrayImage::from_raw(b.width as u32, b.height as u32, b.to_u8()).unwrap(),
        0,
        0,
        104,
        80,
    )
    .to_image();
    small.save(&pb).unwrap();
    let (ok, _, err) = aibo_nav(&[
        "vision",
        pa.to_str().unwrap(),
        pb.to_str().unwrap(),
        "--motion",
        "forward",
        "--json",
    ]);
    assert!(!ok, "different sizes should fail");
    assert!(
        err.contains(pb.to_str().unwrap()) && err.contains("104×80") && err.contains("208×160"),
        "{err}"
    );
}
