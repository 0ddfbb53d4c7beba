//! Two writers of one folder, with real processes (issue 23): the second is refused, naming
//! the first's process, and the folder stays the first's; a lock left by a killed process is
//! taken over.

mod common;

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use common::dem2d;

/// `dem2d ARGS` started in the background.
fn start(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_dem2d"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

/// Waits until `path` exists.
fn wait_for(path: &Path) {
    let started = Instant::now();
    while !path.exists() {
        assert!(started.elapsed() < Duration::from_secs(60), "{path:?}");
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// A second writer of `dir` while `first` holds it exits 2 naming `first`'s process.
fn assert_refused_while_held(first: &Child, args: &[&str], dir: &Path) {
    let out = dem2d(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(stderr.contains("in use"), "{stderr}");
    assert!(stderr.contains(&first.id().to_string()), "{stderr}");
    assert!(stderr.contains(&dir.display().to_string()), "{stderr}");
}

#[test]
fn a_folder_in_use_is_refused_to_a_second_run_resume_or_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let run_text = run.to_str().unwrap();
    let long = ["--set", "run.t_end=0.2", "--quiet"];
    let mut first = start(&[&["run", "small", "--out", run_text], &long[..]].concat());
    wait_for(&run.join("timeseries.csv"));
    assert_refused_while_held(
        &first,
        &[
            "run",
            "small",
            "--set",
            "packing.count=200",
            "--out",
            run_text,
        ],
        &run,
    );
    assert_refused_while_held(&first, &["resume", run_text], &run);
    first.kill().unwrap();
    first.wait().unwrap();
    // The first run's scene is the folder's: the second wrote nothing.
    let scene = std::fs::read_to_string(run.join("scene.toml")).unwrap();
    assert!(scene.contains("count = 500"), "{scene}");

    let sweep = dir.path().join("sweep");
    let sweep_text = sweep.to_str().unwrap();
    let args = [
        "sweep",
        "small",
        "--key",
        "contact.p_pl",
        "--values",
        "inf,1e9",
        "--jobs",
        "1",
        "--out",
        sweep_text,
    ];
    let mut first = start(&[&args[..], &long[..]].concat());
    wait_for(&sweep.join("sweep.toml"));
    assert_refused_while_held(&first, &args, &sweep);
    first.kill().unwrap();
    first.wait().unwrap();
}

#[test]
fn a_lock_left_by_a_killed_process_is_taken_over() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let run_text = run.to_str().unwrap();
    let mut first = start(&["run", "small", "--set", "run.t_end=0.2", "--out", run_text]);
    wait_for(&run.join("timeseries.csv"));
    first.kill().unwrap();
    first.wait().unwrap();
    assert!(run.join(".dem2d.lock").exists());
    let out = dem2d(&["run", "small", "--set", "run.t_end=1e-4", "--out", run_text]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!run.join(".dem2d.lock").exists());
}
