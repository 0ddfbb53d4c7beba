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

use std::path::{Path, PathBuf};

use super::run::OutputError;
use crate::scene::{InputError, Resolved};

/// The files a run writes into its folder (and `pair-I-J.svg`).
pub const OUTPUTS: [&str; 9] = [
    "scene.toml",
    "checkpoint.bin",
    "timeseries.csv",
    "summary.json",
    "deformation.svg",
    "energies.svg",
    "forces.svg",
    "pairs.csv",
    "run.pvd",
];

/// True when `name` is a file a run writes.
fn is_output(name: &str) -> bool {
    OUTPUTS.contains(&name)
        || (name.starts_with("pair-") && name.ends_with(".svg"))
        || name.ends_with(".partial")
}

/// Refuses `out` when it is not a run folder but holds files, or when the run would overwrite
/// the scene's own file or its packing file. Touches nothing.
pub fn check(resolved: &Resolved, out: &Path) -> Result<(), InputError> {
    let refuse = |message: String| InputError::new("--out", &out.display().to_string(), message);
    let Ok(entries) = std::fs::read_dir(out) else {
        return Ok(());
    };
    let names: Vec<String> = entries
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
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

/// Creates `out` and removes an earlier run's outputs from it (its files and its `vtk/` frames).
pub fn prepare(out: &Path) -> Result<(), OutputError> {
    std::fs::create_dir_all(out).map_err(|e| OutputError::new(out, e))?;
    let frames = out.join("vtk");
    if frames.is_dir() {
        std::fs::remove_dir_all(&frames).map_err(|e| OutputError::new(&frames, e))?;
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
    let partial = path.with_extension(format!(
        "{}.partial",
        path.extension()
            .map_or(String::new(), |e| e.to_string_lossy().into_owned())
    ));
    std::fs::write(&partial, text).map_err(|e| OutputError::new(&partial, e))?;
    std::fs::rename(&partial, path).map_err(|e| OutputError::new(path, e))
}
