//! Records the commit the binary is built from (`AIBO_NAV_BUILD_COMMIT`, for `reproduce`'s
//! report), with "+ uncommitted changes" where the tracked files differed from it at build
//! time; empty without git. Reruns when HEAD moves or the sources change.

use std::path::Path;
use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    Command::new("git")
        .args(args)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
}

fn main() {
    let commit = match git(&["rev-parse", "HEAD"]) {
        Some(commit) => {
            let dirty = git(&["status", "--porcelain", "--untracked-files=no"])
                .is_some_and(|s| !s.is_empty());
            if dirty {
                format!("{commit} + uncommitted changes")
            } else {
                commit
            }
        }
        None => String::new(),
    };
    println!("cargo:rustc-env=AIBO_NAV_BUILD_COMMIT={commit}");
    // HEAD, the branch it names and the packed refs: a commit or a checkout reruns this.
    if let Some(git_dir) = git(&["rev-parse", "--git-dir"]) {
        let git_dir = Path::new(&git_dir);
        println!("cargo:rerun-if-changed={}", git_dir.join("HEAD").display());
        println!(
            "cargo:rerun-if-changed={}",
            git_dir.join("packed-refs").display()
        );
        if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"]) {
            println!("cargo:rerun-if-changed={}", git_dir.join(branch).display());
        }
    }
    // The sources, for the "uncommitted changes" mark.
    for path in ["build.rs", "Cargo.toml", "src", "shaders", "worlds"] {
        println!("cargo:rerun-if-changed={path}");
    }
}
