//! The named experiments: where `NAME` is looked for, and the list `dem2d list` prints.

use std::path::{Path, PathBuf};

use super::{InputError, Scene};

/// `NAME` → `experiments/NAME.toml` in the working directory if there is one, else the built-in
/// experiment of the source tree the binary was built from; a path to a TOML file as it is.
pub(super) fn experiment_path(name_or_path: &str) -> PathBuf {
    let path = Path::new(name_or_path);
    if path.extension().is_some_and(|e| e == "toml") || path.components().count() > 1 {
        return path.to_path_buf();
    }
    let file = format!("{name_or_path}.toml");
    experiment_dirs()
        .into_iter()
        .map(|dir| dir.join(&file))
        .find(|candidate| candidate.exists())
        .unwrap_or_else(|| builtin_experiments().join(file))
}

/// The built-in experiments.
fn builtin_experiments() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments")
}

/// Where named experiments are looked for, first to last: the working directory's
/// `experiments/`, then the built-in ones.
pub fn experiment_dirs() -> Vec<PathBuf> {
    let local = PathBuf::from("experiments");
    let builtin = builtin_experiments();
    let same = std::fs::canonicalize(&local).ok() == std::fs::canonicalize(&builtin).ok();
    if local.is_dir() && !same {
        vec![local, builtin]
    } else {
        vec![builtin]
    }
}

/// The named experiments, sorted, with their descriptions (or the error that stops one loading);
/// a local experiment hides the built-in one of the same name.
pub fn experiments() -> Vec<(String, Result<String, InputError>)> {
    let mut names: Vec<String> = experiment_dirs()
        .iter()
        .filter_map(|dir| std::fs::read_dir(dir).ok())
        .flatten()
        .flatten()
        .filter_map(|entry| {
            let path = entry.path();
            (path.extension()? == "toml").then(|| path.file_stem()?.to_str().map(String::from))?
        })
        .collect();
    names.sort();
    names.dedup();
    names
        .into_iter()
        .map(|name| {
            let description = Scene::load(&name, &[]).map(|(scene, _)| scene.description);
            (name, description)
        })
        .collect()
}

/// A parser's message on one line: its lines joined without the source excerpt's markers, each
/// cut to [`MESSAGE_LINE`] characters (a 200 KB line of a scene file is not quoted whole).
pub(super) fn one_line(message: &str) -> String {
    message
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('|') && !l.chars().all(|c| c == '^'))
        .map(|l| match l.char_indices().nth(MESSAGE_LINE) {
            Some((end, _)) => format!("{}…", &l[..end]),
            None => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join(" ")
        .replace("unknown field", "unknown key")
}

/// The most characters of one line of a parser's message.
const MESSAGE_LINE: usize = 200;
