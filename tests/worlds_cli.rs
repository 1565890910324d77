//! Guards `aibo-nav worlds` and the `--world` resolution: the list names every built-in world
//! with a line about it, `--export` writes a world file that loads back (a file on disk then
//! wins over the built-in name), the JSON list carries the hash `summary.json` records, and a
//! world that is neither a file nor a built-in name is refused with the path, the folder it was
//! looked in and the built-in names, each said once.

use std::path::Path;
use std::process::{Command, Output};

use aibo_nav::world::BUILT_IN_WORLDS;

fn aibo_nav(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aibo-nav"))
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn the_list_names_every_built_in_world_with_one_line_each() {
    let dir = tempfile::tempdir().unwrap();
    let out = aibo_nav(dir.path(), &["worlds"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let names: Vec<&str> = text
        .lines()
        .map(|l| l.split_whitespace().next().unwrap())
        .collect();
    assert_eq!(names, ["tmaze", "tmaze-mirrored", "empty"], "{text}");
    assert!(
        text.lines().next().unwrap().ends_with("(the default)"),
        "{text}"
    );

    let out = aibo_nav(dir.path(), &["worlds", "--json"]);
    assert!(out.status.success());
    let list: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(list.as_array().unwrap().len(), BUILT_IN_WORLDS.len());
    let hash = aibo_nav::world::resolve("empty").unwrap().world_ref.sha256;
    assert_eq!(list[2]["name"], "empty");
    assert_eq!(list[2]["world_sha256"], hash.as_str());
    assert_eq!(list[0]["default"], true);
}

#[test]
fn an_exported_world_loads_back_and_the_file_wins_over_the_name() {
    let dir = tempfile::tempdir().unwrap();
    let out = aibo_nav(dir.path(), &["worlds", "--export", "tmaze-mirrored"]);
    assert!(out.status.success());
    assert_eq!(out.stdout, BUILT_IN_WORLDS[1].ron.as_bytes());
    // A file called like a built-in world, holding another world: the file is used.
    std::fs::write(dir.path().join("empty"), &out.stdout).unwrap();
    let out = aibo_nav(dir.path(), &["check-world", "empty"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("world \"tmaze-mirrored\""), "{text}");

    let out = aibo_nav(dir.path(), &["worlds", "--export", "no-such"]);
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("tmaze-mirrored"), "{err}");
}

#[test]
fn a_missing_world_names_path_folder_and_built_ins_once() {
    let dir = tempfile::tempdir().unwrap();
    let out = aibo_nav(
        dir.path(),
        &[
            "drive",
            "--world",
            "worlds/tmaze.ron",
            "--cmd",
            "wait 1s",
            "--out",
            "x",
        ],
    );
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    let folder = std::fs::canonicalize(dir.path()).unwrap();
    assert!(err.contains("worlds/tmaze.ron"), "{err}");
    assert!(err.contains(&folder.display().to_string()), "{err}");
    assert!(err.contains("tmaze, tmaze-mirrored, empty"), "{err}");
    assert_eq!(err.matches("worlds/tmaze.ron").count(), 1, "{err}");
    assert!(!err.contains("os error"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
}

#[test]
fn an_unreadable_world_says_its_os_error_once() {
    let dir = tempfile::tempdir().unwrap();
    // A folder is an existing path that is no world file.
    std::fs::create_dir(dir.path().join("tmaze")).unwrap();
    let out = aibo_nav(dir.path(), &["check-world", "tmaze"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("tmaze: cannot read world file"), "{err}");
    assert_eq!(err.matches("os error").count(), 1, "{err}");
}
