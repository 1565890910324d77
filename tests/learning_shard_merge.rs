//! Guards the learning experiment's slices (`--shard K/N`) and their merge (`--merge DIR`): a
//! slice writes `DIR/shard-K-of-N/` and never a `learning.json`; a merge with a slice missing
//! exits 1 naming it and writes nothing; the merge of all slices equals the unsliced run's
//! `learning.json` and `learning.png` (timing aside); slices of another grid are refused (a
//! tiny grid: 2 learners × 1 world × 1 run of one open-loop experiment, the test mode, in 3
//! slices, one of them empty).

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn cache() -> PathBuf {
    // The dictionary cache the rl tests share: the default dictionary is built once.
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("rl-dictionary-cache")
}

/// The tiny grid's flags.
const GRID: [&str; 12] = [
    "--quick",
    "--runs",
    "1",
    "--fresh-episodes",
    "1",
    "--max-experiments",
    "1",
    "--actions",
    "open",
    "--seed",
    "7",
    "--json",
];

fn learning(extra: &[&str], out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aibo-nav"))
        .args(["experiment", "learning"])
        .args(extra)
        .arg("--out")
        .arg(out)
        .env("XDG_CACHE_HOME", cache())
        .stdin(Stdio::null())
        .output()
        .expect("the binary runs")
}

fn merge(dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aibo-nav"))
        .args(["experiment", "learning", "--merge"])
        .arg(dir)
        .env("XDG_CACHE_HOME", cache())
        .stdin(Stdio::null())
        .output()
        .expect("the binary runs")
}

fn ok(o: &Output, what: &str) {
    assert!(
        o.status.success(),
        "{what}: {}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

fn without_timing(path: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("timing");
    v
}

fn files_named(dir: &Path, name: &str) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let p = entry.path();
        if p.is_dir() {
            found.extend(files_named(&p, name));
        } else if p.file_name().is_some_and(|n| n == name) {
            found.push(p);
        }
    }
    found
}

#[test]
fn the_merge_of_all_slices_equals_the_unsliced_run_and_names_missing_slices() {
    let tmp = tempfile::tempdir().unwrap();
    let (single, sweep) = (tmp.path().join("single"), tmp.path().join("sweep"));
    ok(&learning(&GRID, &single), "the unsliced run");

    for k in ["1/3", "3/3"] {
        let o = learning(&[&GRID[..], &["--shard", k]].concat(), &sweep);
        ok(&o, k);
        let file: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(file["format"], "aibo-nav-learning-shard", "{k}");
    }
    // Slice 1 of 3 holds job 0 of the 2 (robust), slice 3 none: an empty slice is a slice too.
    let one: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(sweep.join("shard-1-of-3/shard.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(one["jobs"], serde_json::json!([0]));
    let three: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(sweep.join("shard-3-of-3/shard.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(three["jobs"], serde_json::json!([]));
    assert!(sweep.join("shard-1-of-3/learning-runs").is_dir());

    let o = merge(&sweep);
    assert_eq!(
        o.status.code(),
        Some(1),
        "a merge with a slice missing fails"
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("1 of 3 slices missing: 2/3"),
        "names the missing slice: {stderr}"
    );
    assert!(!sweep.join("learning.json").exists(), "and writes nothing");

    ok(
        &learning(&[&GRID[..], &["--shard", "2/3"]].concat(), &sweep),
        "2/3",
    );
    assert_eq!(
        files_named(&sweep, "learning.json"),
        Vec::<PathBuf>::new(),
        "no slice writes learning.json"
    );
    ok(&merge(&sweep), "the merge");
    assert_eq!(
        without_timing(&sweep.join("learning.json")),
        without_timing(&single.join("learning.json")),
        "the merge equals the unsliced run"
    );
    assert_eq!(
        std::fs::read(sweep.join("learning.png")).unwrap(),
        std::fs::read(single.join("learning.png")).unwrap(),
        "and so does its plot"
    );
    let merged: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(sweep.join("learning.json")).unwrap())
            .unwrap();
    assert_eq!(merged["runs"].as_array().unwrap().len(), 2);
    assert_eq!(merged["timing"]["shards"].as_array().unwrap().len(), 3);

    // A slice of another grid (another first seed) is refused, naming its file.
    let path = sweep.join("shard-3-of-3/shard.json");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut other: serde_json::Value = serde_json::from_str(&text).unwrap();
    other["grid"]["first_seed"] = serde_json::json!(8);
    std::fs::write(&path, other.to_string()).unwrap();
    let o = merge(&sweep);
    assert_eq!(o.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("shard-3-of-3") && stderr.contains("another sweep"),
        "{stderr}"
    );
}

#[test]
fn bad_slices_and_empty_folders_are_refused_with_the_reason() {
    let tmp = tempfile::tempdir().unwrap();
    let o = learning(&["--shard", "4/3"], tmp.path());
    assert_eq!(o.status.code(), Some(2), "a usage error");
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("K must be in 1..=N"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let o = merge(tmp.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("no slices"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let o = merge(&tmp.path().join("no-sweep-here"));
    assert_eq!(o.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("no-sweep-here: no such folder"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let o = Command::new(env!("CARGO_BIN_EXE_aibo-nav"))
        .args(["experiment", "tracking", "--shard", "1/2"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("learning experiment only"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn fresh_episodes_are_kept_per_run_and_not_redone_on_a_resumed_experiment() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("grid");
    ok(&learning(&GRID, &dir), "the first run");
    let records = files_named(&dir, "fresh.json");
    assert_eq!(records.len(), 2, "one record per run: {records:?}");
    // Mark every kept episode a success: a resumed experiment that reads its records (and
    // does not play the episodes again) reports 100 %.
    for r in &records {
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(r).unwrap()).unwrap();
        assert_eq!(v["goals"].as_array().unwrap().len(), 1, "{}", r.display());
        v["goals"] = serde_json::json!([true]);
        std::fs::write(r, v.to_string()).unwrap();
    }
    let o = learning(&GRID, &dir);
    ok(&o, "the resumed run");
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for group in ["configs", "baselines"] {
        assert_eq!(v[group][0]["fresh_success_rate"], 1.0, "{group}: {v}");
    }
    // More episodes asked for: the kept one stays, the new one is played and added.
    let mut more = GRID;
    more[4] = "2";
    ok(&learning(&more, &dir), "two fresh episodes");
    for r in &records {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(r).unwrap()).unwrap();
        let goals = v["goals"].as_array().unwrap();
        assert_eq!((goals.len(), &goals[0]), (2, &serde_json::json!(true)));
    }
    // Without --fresh-sampled the report has no sampled columns (its contract unchanged);
    // with it, each run's fresh starts are played again sampled from the policy, the greedy
    // records kept, and the report has the sampled rate beside the greedy one.
    let o = learning(&more, &dir);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(
        v["configs"][0].get("fresh_sampled_success_rate").is_none(),
        "{v}"
    );
    let mut sampled = more.to_vec();
    sampled.push("--fresh-sampled");
    let o = learning(&sampled, &dir);
    ok(&o, "the sampled episodes");
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for group in ["configs", "baselines"] {
        let row = &v[group][0];
        assert_eq!(row["fresh_sampled_episodes"], 2, "{group}: {v}");
        assert!(
            row["fresh_sampled_success_rate"].as_f64().is_some(),
            "{group}: {v}"
        );
        assert_eq!(
            row["fresh_sampled_success_rate_ci95"]
                .as_array()
                .map(Vec::len),
            Some(2)
        );
        assert_eq!(
            row["fresh_episodes"], 2,
            "{group}: the greedy episodes as they were"
        );
    }
    for r in &records {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(r).unwrap()).unwrap();
        let (goals, sampled) = (
            v["goals"].as_array().unwrap(),
            v["sampled"].as_array().unwrap(),
        );
        assert_eq!(
            (goals.len(), &goals[0], sampled.len()),
            (2, &serde_json::json!(true), 2)
        );
        // `random` has no greedy action: its evaluation is uniform from the same stream that
        // its sampled episodes draw from, so the episode played both ways ends alike.
        if r.to_string_lossy().contains("random") {
            assert_eq!(goals[1], sampled[1], "{}", r.display());
        }
    }
}
