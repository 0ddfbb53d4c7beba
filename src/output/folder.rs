//! The run folder: what a run writes there, and the rules that keep one folder one run.
//!
//! * A folder that exists, is not empty and holds no earlier run (`scene.toml` with
//!   `timeseries.csv` or `summary.json`) is refused: it is someone's data.
//! * A scene or packing file that a run would overwrite or remove is refused.
//! * Both checks come before any file is touched; a new run into an earlier run's folder then
//!   removes the earlier outputs, so the folder never mixes two runs (and an interrupted run
//!   leaves no stale `summary.json`).
//! * `scene.toml` and `summary.json` are written whole or not at all: to a temporary file
//!   beside them, then renamed.
//! * A folder in use is refused: whoever writes a folder (a run, a resume, a sweep, a
//!   comparison, a trade-off, a merge) holds [`LOCK`] in it, an advisory lock (`flock`) on a
//!   file that names its process. A second writer is refused (exit 2) naming that process. The
//!   operating system drops the lock when the process ends, however it ends; a lock file left by
//!   a killed process is unlocked and taken over.

use std::fs::{File, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

use crate::run::OutputError;
use crate::scene::{InputError, Resolved};

/// The scene file's name without its extension, which names what is made of it.
pub fn scene_name(scene: &Path) -> String {
    scene
        .file_stem()
        .map_or("run".into(), |s| s.to_string_lossy().into_owned())
}

/// Where a command writes unless told: `runs/NAME{suffix}`, NAME the scene file's stem
/// (`runs/paper-steel`, `runs/small-compare`, `runs/paper-flat-sweep`).
pub fn default_folder(scene: &Path, suffix: &str) -> PathBuf {
    PathBuf::from("runs").join(format!("{}{suffix}", scene_name(scene)))
}

/// The files a run writes into its folder (and `pair-I-J.svg`).
pub const OUTPUTS: [&str; 10] = [
    "scene.toml",
    "checkpoint.bin",
    "timeseries.csv",
    "summary.json",
    "deformation.svg",
    "energies.svg",
    "forces.svg",
    "pairs.csv",
    "run.pvd",
    "report.html",
];

/// The lock file of a folder in use.
pub const LOCK: &str = ".dem2d.lock";

/// A folder held by this process until dropped: its [`LOCK`], locked, holding our process id.
/// A folder the lock created is removed with it if nothing else was written to it (the run
/// refused its input): bad input leaves nothing behind.
#[derive(Debug)]
pub struct FolderLock {
    dir: PathBuf,
    created: bool,
    path: PathBuf,
    _file: File,
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        // Removed while still locked: a writer that opened it meanwhile fails to lock it.
        let _ = std::fs::remove_file(&self.path);
        if self.created {
            // Fails, as it should, unless the folder is empty.
            let _ = std::fs::remove_dir(&self.dir);
        }
    }
}

/// Creates `dir` if need be and holds it; refuses it (naming `key` and the holder's process)
/// while another process holds it. `None` when `dir` cannot be created: then no one can write
/// it, and the run's first write reports why (after its input has been checked).
pub fn lock(dir: &Path, key: &str) -> Result<Option<FolderLock>, crate::run::RunError> {
    if dir.exists() && !dir.is_dir() {
        return Err(not_a_folder(dir, key).into());
    }
    let created = !dir.exists();
    if std::fs::create_dir_all(dir).is_err() {
        return Ok(None);
    }
    let path = dir.join(LOCK);
    let mut file = File::options()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(|e| OutputError::new(&path, e))?;
    match file.try_lock() {
        Ok(()) => {}
        Err(TryLockError::WouldBlock) => {
            let mut holder = String::new();
            let _ = file.read_to_string(&mut holder);
            let holder = match holder.trim() {
                "" => "another process".to_string(),
                pid => format!("process {pid}"),
            };
            return Err(InputError::new(
                key,
                &dir.display().to_string(),
                format!(
                    "is in use by dem2d ({holder}, {}): wait for it to end, or name another \
                     folder",
                    path.display()
                ),
            )
            .into());
        }
        Err(TryLockError::Error(e)) => return Err(OutputError::new(&path, e).into()),
    }
    let mut write_pid = || -> std::io::Result<()> {
        file.set_len(0)?;
        file.rewind()?;
        write!(file, "{}", std::process::id())?;
        file.flush()
    };
    write_pid().map_err(|e| OutputError::new(&path, e))?;
    Ok(Some(FolderLock {
        dir: dir.to_path_buf(),
        created,
        path,
        _file: file,
    }))
}

/// [`lock`] for a folder that must exist already (one to resume): `None`, touching nothing,
/// when it does not, for the caller's own error.
pub fn lock_existing(dir: &Path) -> Result<Option<FolderLock>, crate::run::RunError> {
    if !dir.is_dir() {
        return Ok(None);
    }
    lock(dir, "resume")
}

/// The refusal of an output folder that is a file.
fn not_a_folder(path: &Path, key: &str) -> InputError {
    InputError::new(
        key,
        &path.display().to_string(),
        "is a file, not a folder: name a new or empty folder",
    )
}

/// True when `dir` holds nothing but, perhaps, a [`LOCK`]; also when it does not exist.
pub fn is_empty(dir: &Path) -> bool {
    std::fs::read_dir(dir).map_or(true, |entries| {
        entries.flatten().all(|e| e.file_name() == LOCK)
    })
}

/// True when `name` is a file a run writes (a figure's PNG copy too).
fn is_output(name: &str) -> bool {
    let figure = |name: &str| {
        OUTPUTS.contains(&name) || (name.starts_with("pair-") && name.ends_with(".svg"))
    };
    figure(name)
        || name
            .strip_suffix(".png")
            .is_some_and(|stem| figure(&format!("{stem}.svg")))
        || name.ends_with(".partial")
}

/// Refuses `out` when it is not a run folder but holds files, or when the run would overwrite
/// the scene's own file or its packing file. Touches nothing.
pub fn check(resolved: &Resolved, out: &Path) -> Result<(), InputError> {
    if out.exists() && !out.is_dir() {
        return Err(not_a_folder(out, "--out"));
    }
    let refuse = |message: String| InputError::new("--out", &out.display().to_string(), message);
    let Ok(entries) = std::fs::read_dir(out) else {
        return Ok(());
    };
    let names: Vec<String> = entries
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|name| name != LOCK)
        .collect();
    let is_run = names.iter().any(|n| n == "scene.toml")
        && names
            .iter()
            .any(|n| n == "timeseries.csv" || n == "summary.json");
    if !names.is_empty() && !is_run {
        return Err(refuse(format!(
            "is not empty and holds no run (found {}); name a new or empty folder, or an earlier \
             run's",
            names.iter().take(3).cloned().collect::<Vec<_>>().join(", ")
        )));
    }
    let inputs = [
        Some(PathBuf::from(&resolved.origin)),
        resolved.scene.packing.file.clone(),
    ];
    let out_dir = std::fs::canonicalize(out).ok();
    for input in inputs.iter().flatten() {
        let (Ok(file), Some(dir)) = (std::fs::canonicalize(input), &out_dir) else {
            continue;
        };
        let name = file.file_name().map(|n| n.to_string_lossy().into_owned());
        if file.parent() == Some(dir.as_path()) && name.as_deref().is_some_and(is_output) {
            return Err(refuse(format!(
                "holds {}, an input of this run that its outputs would replace; name another \
                 folder",
                file.display()
            )));
        }
    }
    Ok(())
}

/// Creates `out` and removes an earlier run's outputs from it (its files, its `vtk/` frames
/// and its `dumps/`).
pub fn prepare(out: &Path) -> Result<(), OutputError> {
    std::fs::create_dir_all(out).map_err(|e| OutputError::new(out, e))?;
    for frames in ["vtk", "dumps"].map(|name| out.join(name)) {
        if frames.is_dir() {
            std::fs::remove_dir_all(&frames).map_err(|e| OutputError::new(&frames, e))?;
        }
    }
    let entries = std::fs::read_dir(out).map_err(|e| OutputError::new(out, e))?;
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if is_output(&name) && entry.path().is_file() {
            std::fs::remove_file(entry.path()).map_err(|e| OutputError::new(&entry.path(), e))?;
        }
    }
    Ok(())
}

/// Writes `text` to `path` whole or not at all: a temporary file beside it, then a rename.
pub fn write_atomically(path: &Path, text: impl AsRef<[u8]>) -> Result<(), OutputError> {
    crate::report::whole::write_whole(path, text.as_ref())
        .map_err(|(path, e)| OutputError::new(&path, e))
}
