//! The git commit the program is built from, when it is built from a checkout: `DEM2D_COMMIT`,
//! the commit's hash with `-dirty` when the work tree differs from it, or unset (built from a
//! packaged source, or without git). Every `summary.json` and `sweep.csv` names it.

use std::process::Command;

fn main() {
    for watched in [
        ".git/HEAD",
        ".git/index",
        "src",
        "experiments",
        "Cargo.toml",
    ] {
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
    if let Some(commit) = git(&["rev-parse", "HEAD"]) {
        let dirty = git(&["status", "--porcelain", "--untracked-files=no"])
            .is_some_and(|changes| !changes.is_empty());
        let suffix = if dirty { "-dirty" } else { "" };
        println!("cargo:rustc-env=DEM2D_COMMIT={commit}{suffix}");
    }
}
