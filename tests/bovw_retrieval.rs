//! Guards the retrieval experiment and the commands around the dictionary: `experiment
//! retrieval --quick` writes `retrieval.json` and `retrieval.png` with a first-output success
//! well above chance; `dictionary` with the same seed writes identical files and another seed
//! another dictionary whose quick retrieval is as good; `retrieve` ranks a folder's images and
//! refuses a bad dictionary naming the file.

use std::path::Path;
use std::process::{Command, Output};

use serde_json::Value;

fn aibo_nav(cache: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aibo-nav"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("XDG_CACHE_HOME", cache)
        .env("NODEVICE_SELECT", "1")
        .args(args)
        .output()
        .expect("the binary runs")
}

fn ok(o: &Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The quick experiment's JSON.
fn quick_retrieval(cache: &Path, out: &Path, dictionary_seed: &str) -> Value {
    let stdout = ok(&aibo_nav(
        cache,
        &[
            "experiment",
            "retrieval",
            "--quick",
            "--dictionary-seed",
            dictionary_seed,
            "--out",
            out.to_str().unwrap(),
        ],
    ));
    assert!(stdout.contains("thesis Table 4.6"), "{stdout}");
    assert!(out.join("retrieval.png").is_file());
    serde_json::from_str(&std::fs::read_to_string(out.join("retrieval.json")).unwrap()).unwrap()
}

/// First-output successes over answerable queries, and what chance would give (a random
/// database view answers query q with probability answerable_views(q) / 200).
fn first_output(v: &Value, words: u64) -> (f64, f64) {
    let d = v["dictionaries"]
        .as_array()
        .unwrap()
        .iter()
        .find(|d| d["words"] == words)
        .unwrap();
    assert_eq!(d["queries"], 25);
    let answerable = d["answerable"][0].as_f64().unwrap();
    let success = d["first_k_success"][0].as_f64().unwrap() / answerable;
    let views: Vec<f64> = v["answerable_views"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a.as_f64().unwrap())
        .filter(|&a| a > 0.0)
        .collect();
    let chance = views.iter().map(|a| a / 200.0).sum::<f64>() / views.len() as f64;
    (success, chance)
}

#[test]
fn quick_retrieval_beats_chance_and_another_dictionary_seed_is_as_good() {
    let dir = tempfile::tempdir().unwrap();
    let cache = dir.path().join("cache");
    let a = quick_retrieval(&cache, &dir.path().join("a"), "0");
    for key in [
        "dictionaries",
        "same_place_similarity",
        "different_place_similarity",
        "criterion",
        "thesis",
        "timing",
    ] {
        assert!(a.get(key).is_some(), "no {key}");
    }
    assert_eq!(a["criterion"]["max_distance_m"], 0.3);
    assert_eq!(a["criterion"]["max_angle_deg"], 30.0);
    let (success, chance) = first_output(&a, 50);
    assert!(
        success >= 0.25 && success >= 8.0 * chance,
        "first output right for {success:.2} of the answerable queries (chance {chance:.3})"
    );
    assert!(
        a["same_place_similarity"].as_f64().unwrap()
            > a["different_place_similarity"].as_f64().unwrap() + 0.05
    );
    // Another dictionary seed: another dictionary, as good within a few queries (seed 0 on
    // lavapipe: 11 of 23, seed 1: 8 of 23; chance about 0.02).
    let b = quick_retrieval(&cache, &dir.path().join("b"), "1");
    let files = |v: &Value| v["dictionaries"][1]["dictionary"]["file"].clone();
    assert_ne!(files(&a), files(&b));
    let (other, _) = first_output(&b, 50);
    assert!(
        other >= success - 0.25 && other >= 8.0 * chance,
        "seed 1: {other:.2}, seed 0: {success:.2}"
    );
}

#[test]
fn dictionary_command_is_deterministic_and_retrieve_ranks_a_folder() {
    let dir = tempfile::tempdir().unwrap();
    let cache = dir.path().join("cache");
    let file = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let build = |seed: &str, out: &str| {
        ok(&aibo_nav(
            &cache,
            &[
                "dictionary",
                "--seed",
                seed,
                "--images",
                "12",
                "--words",
                "25",
                "--out",
                out,
                "--json",
            ],
        ))
    };
    let summary: Value = serde_json::from_str(&build("0", &file("a.bovw"))).unwrap();
    assert_eq!(summary["words"], 25);
    assert_eq!(summary["descriptor_len"], 128);
    assert_eq!(summary["images"], 12);
    build("0", &file("b.bovw"));
    build("1", &file("c.bovw"));
    let read = |name: &str| std::fs::read(dir.path().join(name)).unwrap();
    assert_eq!(read("a.bovw"), read("b.bovw"));
    assert_ne!(read("a.bovw"), read("c.bovw"));

    // A folder of rendered views; the query is one of them, so it comes first at similarity 1.
    let db = dir.path().join("db");
    std::fs::create_dir(&db).unwrap();
    for (i, pose) in ["-1.2,0,0", "-0.6,0,180", "1.2,0.8,90", "1.2,-0.8,-90"]
        .iter()
        .enumerate()
    {
        ok(&aibo_nav(
            &cache,
            &[
                "render",
                "--camera",
                "robot",
                "--pose",
                pose,
                "--out",
                db.join(format!("view{i}.png")).to_str().unwrap(),
            ],
        ));
    }
    std::fs::write(db.join("notes.txt"), "not an image").unwrap();
    let query = db.join("view2.png");
    let out = ok(&aibo_nav(
        &cache,
        &[
            "retrieve",
            "--db",
            db.to_str().unwrap(),
            "--query",
            query.to_str().unwrap(),
            "--dictionary",
            &file("a.bovw"),
            "--top",
            "3",
            "--json",
        ],
    ));
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["images"], 4);
    let results = v["results"].as_array().unwrap();
    assert_eq!(results.len(), 3);
    assert!(results[0]["file"].as_str().unwrap().ends_with("view2.png"));
    assert!((results[0]["similarity"].as_f64().unwrap() - 1.0).abs() < 1e-5);
    assert!(
        results[1]["similarity"].as_f64().unwrap() <= results[0]["similarity"].as_f64().unwrap()
    );

    // Without --dictionary: the world's default, built on first use into the cache, then read
    // from it.
    let args = [
        "retrieve",
        "--db",
        db.to_str().unwrap(),
        "--query",
        query.to_str().unwrap(),
        "--json",
    ];
    let first: Value = serde_json::from_str(&ok(&aibo_nav(&cache, &args))).unwrap();
    let again: Value = serde_json::from_str(&ok(&aibo_nav(&cache, &args))).unwrap();
    let path = first["dictionary"].as_str().unwrap();
    assert!(
        path.starts_with(cache.join("aibo-nav").to_str().unwrap()),
        "{path}"
    );
    assert_eq!(first["words"], 50);
    assert_eq!(first, again);

    // A truncated dictionary is refused, naming the file.
    let bytes = read("a.bovw");
    std::fs::write(dir.path().join("bad.bovw"), &bytes[..bytes.len() / 3]).unwrap();
    let o = aibo_nav(
        &cache,
        &[
            "retrieve",
            "--db",
            db.to_str().unwrap(),
            "--query",
            query.to_str().unwrap(),
            "--dictionary",
            &file("bad.bovw"),
        ],
    );
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("bad.bovw") && err.contains("truncated"),
        "{err}"
    );
}
