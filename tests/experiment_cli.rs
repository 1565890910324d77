//! Guards the `experiment` command: each of the vision experiments runs with `--quick`, prints
//! its table beside the thesis's figures and writes `DIR/NAME.json` with `ours`, `thesis`,
//! `criterion` and `timing`, and the world it ran in (`world`, `world_file`, `world_sha256`, as
//! `summary.json`); an unknown name is refused with the list of names.

use std::process::Command;

fn aibo_nav(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_aibo-nav"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .expect("the binary runs")
}

#[test]
fn each_vision_experiment_writes_its_json_beside_the_thesis() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    for (name, keys) in [
        (
            "correspondences",
            &["exhaustive", "kdtree", "kdtree_agrees_with_exhaustive_pct"][..],
        ),
        (
            "forward-matching",
            &[
                "correspondence_pct",
                "inlier_precision_pct",
                "inlier_precision_best_of_3x3_depths_pct",
                "estimates",
            ][..],
        ),
        (
            "turn-matching",
            &[
                "correspondence_pct",
                "inlier_precision_pct",
                "inlier_precision_best_of_3x3_depths_pct",
                "steering_sign_right_pct",
            ][..],
        ),
    ] {
        let o = aibo_nav(&["experiment", name, "--quick", "--seed", "1", "--out", out]);
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(
            o.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(
            stdout.contains("| thesis"),
            "{name}: no table beside the thesis: {stdout}"
        );
        let text = std::fs::read_to_string(dir.path().join(format!("{name}.json"))).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        for key in ["ours", "thesis", "criterion", "timing"] {
            assert!(v.get(key).is_some(), "{name}: no {key}");
        }
        assert_eq!(v["world"], "tmaze", "{name}");
        assert!(v["world_file"].is_null(), "{name}: the default is built in");
        assert_eq!(v["world_sha256"].as_str().map(str::len), Some(64), "{name}");
        for key in keys {
            assert!(
                v["ours"].get(*key).is_some(),
                "{name}: ours has no {key}: {}",
                v["ours"]
            );
        }
        // Precision with the keypoint's own depth, and beside it the best of the 3 × 3 depths
        // (over the correspondences with any of those depths known, as the figures were
        // computed before: not always higher, since it may judge more of them).
        let (own, best) = match name {
            "correspondences" => (
                &v["ours"]["exhaustive"]["precision_pct"],
                &v["ours"]["exhaustive"]["precision_best_of_3x3_depths_pct"],
            ),
            _ => (
                &v["ours"]["inlier_precision_pct"],
                &v["ours"]["inlier_precision_best_of_3x3_depths_pct"],
            ),
        };
        for p in [own, best] {
            let p = p.as_f64().unwrap_or(f64::NAN);
            assert!((0.0..=100.0).contains(&p), "{name}: {own} {best}");
        }
        assert!(stdout.contains("best of 3 × 3 depths"), "{name}: {stdout}");
        // Every share is of the pairs it judged (RANSAC's count once exceeded the pairs).
        for e in v["ours"]["estimates"].as_array().into_iter().flatten() {
            let share = e["within_3_deg_pct"].as_f64().unwrap();
            let [lo, hi] = [0, 1].map(|i| e["within_3_deg_ci95_pct"][i].as_f64().unwrap());
            assert!(
                (0.0..=100.0).contains(&share) && lo <= share && share <= hi,
                "{e}"
            );
        }
    }
}

#[test]
fn an_experiment_s_figures_are_a_function_of_its_seed() {
    let dir = tempfile::tempdir().unwrap();
    let mut ours = Vec::new();
    for run in ["a", "b"] {
        let out = dir.path().join(run);
        let o = aibo_nav(&[
            "experiment",
            "turn-matching",
            "--quick",
            "--seed",
            "2",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success());
        let text = std::fs::read_to_string(out.join("turn-matching.json")).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        ours.push(v["ours"].clone());
    }
    assert_eq!(ours[0], ours[1]);
}

#[test]
fn an_unknown_experiment_is_refused_with_the_names() {
    let o = aibo_nav(&["experiment", "no-such-thing"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("forward-matching") && err.contains("turn-matching"),
        "{err}"
    );
}
