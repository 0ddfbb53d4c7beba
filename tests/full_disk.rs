//! A full disk, on a small tmpfs (issue 23): the run stops with exit 1 naming the file, its last
//! CSV row whole, no `.partial` file left, and a failed resume leaves the summary it found.
//! Mounting needs root; elsewhere the test says so and passes without checking.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::dem2d;

/// A tmpfs of `size` mounted on a new folder, unmounted when dropped.
struct SmallDisk {
    _dir: tempfile::TempDir,
    mount: PathBuf,
}

impl SmallDisk {
    fn new(size: &str) -> Option<SmallDisk> {
        let dir = tempfile::tempdir().unwrap();
        let mount = dir.path().join("disk");
        std::fs::create_dir(&mount).unwrap();
        let mounted = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(&mount)
            .output()
            .is_ok_and(|o| o.status.success());
        mounted.then_some(SmallDisk { _dir: dir, mount })
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.mount).status();
    }
}

fn partial_files(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|name| name.ends_with(".partial"))
        .collect()
}

#[test]
fn a_full_disk_tears_no_row_and_loses_no_summary() {
    let Some(disk) = SmallDisk::new("300k") else {
        eprintln!("skipped: cannot mount a tmpfs here (needs root)");
        return;
    };
    // Rows every microsecond fill 300 KB within the run.
    let out = disk.mount.join("run");
    let run = dem2d(&[
        "run",
        "small",
        "--set",
        "run.record_interval=1e-6",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("timeseries.csv"));
    let text = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let columns = |line: &str| line.split(',').count();
    let header = text.lines().next().unwrap();
    assert!(text.ends_with('\n'));
    assert_eq!(columns(text.lines().last().unwrap()), columns(header));
    assert!(partial_files(&out).is_empty());

    // A completed run, then a disk filled up, then a resume that cannot write.
    std::fs::remove_dir_all(&out).unwrap();
    let done = dem2d(&[
        "run",
        "small",
        "--set",
        "run.t_end=2e-4",
        "--set",
        "run.record_interval=1e-5",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(done.status.success());
    let summary = std::fs::read(out.join("summary.json")).unwrap();
    let filler = vec![0u8; 4096];
    let mut file = std::fs::File::create(disk.mount.join("filler")).unwrap();
    while std::io::Write::write_all(&mut file, &filler).is_ok() {}
    drop(file);
    let resumed = dem2d(&["resume", out.to_str().unwrap(), "--set", "run.t_end=3e-3"]);
    assert_eq!(resumed.status.code(), Some(1));
    assert_eq!(std::fs::read(out.join("summary.json")).unwrap(), summary);
    assert!(partial_files(&out).is_empty(), "{:?}", partial_files(&out));
}
