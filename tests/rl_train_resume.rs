//! Training runs lose nothing: a run killed with SIGKILL mid-way and resumed (after its newest
//! checkpoint was damaged, so the one before is used) ends with the same log.csv, policy.ron and
//! summary.json (timing aside) as a run never interrupted; a folder holding a run is never
//! overwritten, and `--resume` of another run is refused (open-loop actions: the test mode).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn cache() -> PathBuf {
    // Shared by the tests of this binary: the default dictionary is built once.
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("rl-dictionary-cache")
}

/// `train` of the test's run: the default preset, `robust`, which keeps the memory of its last
/// step, so the resume must rebuild the memory of the experiment in progress too (the only
/// state the learner reads that no checkpoint field holds).
fn train(out: &Path, extra: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_aibo-nav"));
    c.args([
        "train",
        "--actions",
        "open",
        "--max-experiments",
        "2",
        "--seed",
        "3",
        "--out",
    ])
    .arg(out)
    .args(extra)
    .env("XDG_CACHE_HOME", cache())
    .stdin(Stdio::null());
    c
}

/// `aibo-nav episode ARGS --out OUT` (open loop) with the shared dictionary cache; the run must
/// succeed.
fn episode(out: &Path, args: &[&str]) -> std::process::Output {
    let output = Command::new(env!("CARGO_BIN_EXE_aibo-nav"))
        .args(["episode", "--open-loop"])
        .args(args)
        .arg("--out")
        .arg(out)
        .env("XDG_CACHE_HOME", cache())
        .stdin(Stdio::null())
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

fn without_timing(path: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("timing");
    v
}

fn rows(path: &Path) -> usize {
    std::fs::read_to_string(path).map_or(0, |t| t.lines().count().saturating_sub(1))
}

#[test]
fn a_killed_run_resumed_from_a_damaged_checkpoint_equals_an_uninterrupted_one() {
    let tmp = tempfile::tempdir().unwrap();
    let (whole, killed) = (tmp.path().join("whole"), tmp.path().join("killed"));
    let out = train(&whole, &[]).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );

    let mut child = train(&killed, &[])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let log = killed.join("log.csv");
    let started = Instant::now();
    while rows(&log) < 40 {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it was killed"
        );
        assert!(started.elapsed() < Duration::from_secs(600), "no progress");
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    assert!(!killed.join("summary.json").exists());
    // Damage the newest checkpoint: the resume must fall back to the one before.
    // (A kill between the write's two renames leaves only checkpoint.prev.json: the newest is
    // then made from it, damaged the same way.)
    let cp = killed.join("checkpoint.json");
    let text = std::fs::read(&cp)
        .or_else(|_| std::fs::read(killed.join("checkpoint.prev.json")))
        .unwrap();
    std::fs::write(&cp, &text[..text.len() / 2]).unwrap();
    let out = train(&killed, &["--resume"]).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("checkpoint"),
        "the fallback is reported: {stderr}"
    );

    for file in ["log.csv", "policy.ron"] {
        let (a, b) = (
            std::fs::read_to_string(whole.join(file)).unwrap(),
            std::fs::read_to_string(killed.join(file)).unwrap(),
        );
        let first = a.lines().zip(b.lines()).position(|(x, y)| x != y);
        assert!(
            a == b,
            "{file} differs after kill and resume, first at line {first:?}"
        );
    }
    assert_eq!(
        without_timing(&whole.join("summary.json")),
        without_timing(&killed.join("summary.json"))
    );
    let summary = without_timing(&whole.join("summary.json"));
    assert_eq!(summary["action_mode"], "open");
    assert_eq!(summary["experiments"], 2);
    assert_eq!(summary["goal_reached"].as_array().unwrap().len(), 2);
    for key in ["outcome", "actions", "seed", "config", "world", "backend"] {
        assert!(summary.get(key).is_some(), "summary.json lacks {key}");
    }
    // The timing's shares by component add up to the run's wall time.
    let full: serde_json::Value =
        serde_json::from_slice(&std::fs::read(whole.join("summary.json")).unwrap()).unwrap();
    let shares = full["timing"]["shares"].as_object().expect("timing.shares");
    let keys: Vec<&str> = shares.keys().map(String::as_str).collect();
    for key in [
        "render", "vision", "physics", "tracking", "learning", "other",
    ] {
        assert!(keys.contains(&key), "timing.shares lacks {key}: {keys:?}");
    }
    let total: f64 = shares.values().map(|v| v.as_f64().unwrap()).sum();
    assert!((total - 1.0).abs() < 0.01, "the shares add up to {total}");
    assert!(shares["render"].as_f64().unwrap() > 0.0);
    for file in ["learning_curve.png", "learned.gif"] {
        assert!(
            image::open(whole.join(file)).is_ok(),
            "{file} is not an image"
        );
    }

    // The trained policy replayed greedily: each row gives π(·|state), and the action taken is
    // its most probable one.
    let replay = tmp.path().join("replay");
    let policy = whole.join("policy.ron");
    episode(
        &replay,
        &[
            "--greedy",
            "--seed",
            "3",
            "--policy",
            policy.to_str().unwrap(),
        ],
    );
    let log = std::fs::read_to_string(replay.join("log.csv")).unwrap();
    let header: Vec<&str> = log.lines().next().unwrap().split(',').collect();
    // The training log's columns, then the probabilities.
    let base = aibo_nav::rl::LOG_HEADER.split(',').count();
    assert_eq!(
        &header[base..],
        &["p_forward", "p_backward", "p_left", "p_right"]
    );
    for row in log.lines().skip(1) {
        let cols: Vec<&str> = row.split(',').collect();
        let p: Vec<f64> = cols[base..].iter().map(|c| c.parse().unwrap()).collect();
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-3, "{row}");
        let action: usize = cols[2].parse().unwrap();
        assert!(
            p.iter().all(|q| *q <= p[action] + 1e-4),
            "not greedy: {row}"
        );
    }

    // A finished run: --resume changes nothing and exits 0.
    let before = std::fs::read(whole.join("log.csv")).unwrap();
    let out = train(&whole, &["--resume"]).output().unwrap();
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("nothing changed"));
    assert!(
        before == std::fs::read(whole.join("log.csv")).unwrap(),
        "a finished run's log changed"
    );

    // Never overwrite a run; never resume another one.
    let out = train(&whole, &[]).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("already holds a training run"));
    let out = Command::new(env!("CARGO_BIN_EXE_aibo-nav"))
        .args([
            "train",
            "--actions",
            "open",
            "--max-experiments",
            "2",
            "--seed",
            "4",
            "--resume",
            "--out",
        ])
        .arg(&whole)
        .env("XDG_CACHE_HOME", cache())
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("another run"));
}

#[test]
fn an_episode_replays_the_actions_of_a_log_with_the_same_rows() {
    let tmp = tempfile::tempdir().unwrap();
    let out = episode(
        &tmp.path().join("a"),
        &["--seed", "5", "--actions", "0,0,3,1,2", "--json"],
    );
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        summary["actions"],
        serde_json::json!([0, 0, 3, 1, 2]),
        "{summary}"
    );
    episode(
        &tmp.path().join("b"),
        &["--seed", "5", "--actions", "0,0,3,1,2"],
    );
    let (a, b) = (
        std::fs::read_to_string(tmp.path().join("a/log.csv")).unwrap(),
        std::fs::read_to_string(tmp.path().join("b/log.csv")).unwrap(),
    );
    assert_eq!(a, b, "the same seed and actions give the same episode");
    assert_eq!(a.lines().count(), 6);
    // A list of actions has no policy: its probability columns are empty.
    assert!(
        a.lines()
            .next()
            .unwrap()
            .ends_with(",p_forward,p_backward,p_left,p_right")
    );
    assert!(a.lines().skip(1).all(|r| r.ends_with(",,,,")), "{a}");
    let bad = Command::new(env!("CARGO_BIN_EXE_aibo-nav"))
        .args(["episode", "--actions", "0,7", "--out"])
        .arg(tmp.path().join("c"))
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("7 is not an action"));
}
