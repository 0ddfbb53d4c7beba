//! The git commit the program is built from, when it is built from a checkout: `DEM2D_COMMIT`,
//! the commit's hash with `-dirty` when the sources it is built from differ from it, or unset
//! (built from a packaged source, or without git). Every `summary.json` and `sweep.csv` names it.

use std::process::Command;

/// What the binary is built from.
const SOURCES: [&str; 5] = ["src", "experiments", "Cargo.toml", "Cargo.lock", "build.rs"];

fn main() {
    for watched in SOURCES {
        println!("cargo:rerun-if-changed={watched}");
    }
    let git = |args: &[&str]| {
        Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|out| out.status.success())
            .map(|out| String::from_utf8_lossy(&out.stdout).trim().to_string())
    };
    // Only this crate's own checkout: not one that happens to contain the packaged source.
    let top = git(&["rev-parse", "--show-toplevel"]);
    let here = std::env::var("CARGO_MANIFEST_DIR").ok();
    let own = match (top, here) {
        (Some(top), Some(here)) => {
            std::fs::canonicalize(top).ok() == std::fs::canonicalize(here).ok()
        }
        _ => false,
    };
    if !own {
        return;
    }
    // A new commit moves HEAD, the branch it names, or the packed refs; a change staged or
    // committed rewrites the index.
    for state in ["HEAD", "index", "packed-refs"] {
        if let Some(path) = git(&["rev-parse", "--git-path", state]) {
            println!("cargo:rerun-if-changed={path}");
        }
    }
    if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"]) {
        if let Some(path) = git(&["rev-parse", "--git-path", &branch]) {
            println!("cargo:rerun-if-changed={path}");
        }
    }
    if let Some(commit) = git(&["rev-parse", "HEAD"]) {
        // Dirty: the program's own sources differ from the commit (docs and tests do not change
        // the binary).
        let mut status = vec!["status", "--porcelain", "--untracked-files=no", "--"];
        status.extend(SOURCES);
        let dirty = git(&status).is_some_and(|changes| !changes.is_empty());
        let suffix = if dirty { "-dirty" } else { "" };
        println!("cargo:rustc-env=DEM2D_COMMIT={commit}{suffix}");
    }
}
