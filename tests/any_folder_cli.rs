//! Guards `aibo-nav` run from a folder outside the repository, as after `cargo install`: the
//! built-in worlds need no files, for `check-world tmaze`, `drive`, `act FORWARD` and `render`,
//! with no `--world` (the built-in `tmaze`) and with `--world tmaze-mirrored`; the outputs say
//! which built-in world they used.

use std::path::Path;
use std::process::{Command, Output};

/// Runs the binary in `dir` (a temporary folder: the repository's `worlds/` is not there).
fn run_in(dir: &Path, args: &[&str]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_aibo-nav"))
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "aibo-nav {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn summary(path: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

#[test]
fn every_command_runs_outside_the_repository_with_the_built_in_worlds() {
    let dir = tempfile::tempdir().unwrap();
    let here = dir.path();
    assert!(!here.join("worlds").exists());
    for (world, extra) in [
        ("tmaze", &[][..]),
        ("tmaze-mirrored", &["--world", "tmaze-mirrored"][..]),
    ] {
        let text = String::from_utf8(run_in(here, &["check-world", world]).stdout).unwrap();
        assert!(text.contains(&format!("world \"{world}\"")), "{text}");

        let sha256 = aibo_nav::world::resolve(world).unwrap().world_ref.sha256;
        let drive_dir = format!("drive-{world}");
        let mut args = vec!["drive", "--cmd", "walk 1,0,0 for 0.2s", "--out", &drive_dir];
        args.extend(extra);
        run_in(here, &args);
        let s = summary(&here.join(&drive_dir).join("summary.json"));
        assert_eq!(s["world"], world);
        assert!(s["world_file"].is_null(), "{s}");
        assert_eq!(s["world_sha256"], sha256.as_str());

        let act_dir = format!("act-{world}");
        let mut args = vec!["act", "FORWARD", "--extent", "0.05", "--out", &act_dir];
        args.extend(extra);
        run_in(here, &args);
        let s = summary(&here.join(&act_dir).join("summary.json"));
        assert_eq!(s["world"], world);
        assert!(s["outcome"].is_string(), "{s}");

        let png = format!("{world}.png");
        let mut args = vec![
            "render", "--pose", "-1.2,0,0", "--camera", "zenith", "--out", &png,
        ];
        args.extend(extra);
        run_in(here, &args);
        let image = image::open(here.join(&png)).unwrap();
        assert_eq!((image.width(), image.height()), (480, 360));
    }
}
