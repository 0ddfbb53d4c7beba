//! `dem2d merge`: shards of one sweep joined into the folder the whole sweep would have written.

use std::path::{Path, PathBuf};

use super::figures::draw_figures;
use super::run::write_definition;
use super::tables::write_tables;
use super::{Definition, Outcome, Row};
use crate::run::{OutputError, RunError};
use crate::scene::InputError;

/// Why shards cannot be joined.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// A shard is missing, unreadable, or of another sweep.
    #[error(transparent)]
    Input(#[from] InputError),
    /// The joined sweep could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

impl From<RunError> for MergeError {
    fn from(e: RunError) -> Self {
        match e {
            RunError::Input(e) => MergeError::Input(e),
            RunError::Output(e) => MergeError::Output(e),
        }
    }
}

/// Joins the shard folders `shards` into `out`: the run folders are copied, `sweep.csv` gets
/// the rows in the sweep's order, and `sweep-mean.csv` and the figures are made again.
pub fn merge(shards: &[PathBuf], out: &Path) -> Result<Outcome, MergeError> {
    let mut definition: Option<Definition> = None;
    let mut rows: Vec<Row> = Vec::new();
    let mut sources = std::collections::HashMap::new();
    for shard in shards {
        let path = shard.join("sweep.toml");
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(&path)
            .map_err(|e| InputError::new(origin.as_str(), "sweep.toml", e))?;
        let mut this: Definition = toml::from_str(&text)
            .map_err(|e| InputError::new(origin.as_str(), "sweep.toml", e.message()))?;
        // Each shard is its own slice of the one sweep; the merge is the whole.
        this.shard = None;
        match &definition {
            Some(first) if *first != this => {
                return Err(InputError::new(
                    origin.as_str(),
                    "sweep.toml",
                    "is another sweep than the first shard's (scene, overrides, key, values \
                     or seeds differ)",
                )
                .into())
            }
            _ => definition = Some(this),
        }
        let path = shard.join("sweep.csv");
        let origin = path.display().to_string();
        let mut reader = csv::Reader::from_path(&path)
            .map_err(|e| InputError::new(origin.as_str(), "sweep.csv", e))?;
        for record in reader.records() {
            let record = record.map_err(|e| InputError::new(origin.as_str(), "sweep.csv", e))?;
            let fields: Vec<&str> = record.iter().collect();
            let row = Row::parse(&fields)
                .map_err(|e| InputError::new(origin.as_str(), "sweep.csv", format!("a row {e}")))?;
            let folder = shard.join(row.folder());
            if !row.folder().is_empty() && !folder.join("scene.toml").is_file() {
                return Err(InputError::new(
                    origin.as_str(),
                    row.folder(),
                    format!(
                        "names a run folder that {} does not hold: merge the shard as it was \
                         written",
                        shard.display()
                    ),
                )
                .into());
            }
            sources.insert(row.folder().to_string(), folder);
            rows.push(row);
        }
    }
    let Some(definition) = definition else {
        return Err(
            InputError::new("command line", "merge", "name at least one shard folder").into(),
        );
    };
    let mut seen = std::collections::HashSet::new();
    if let Some(twice) = rows.iter().find(|r| !seen.insert(r.folder().to_string())) {
        return Err(InputError::new(
            "command line",
            "merge",
            format!(
                "the run {} is in two shards; name each shard once",
                twice.folder()
            ),
        )
        .into());
    }
    let expected = definition.values.len() * definition.seeds as usize;
    if rows.len() != expected {
        return Err(InputError::new(
            "command line",
            "merge",
            format!(
                "the shards hold {} of the sweep's {expected} runs; name every shard",
                rows.len()
            ),
        )
        .into());
    }
    let position = |row: &Row| {
        let value = definition.values.iter().position(|v| *v == row.value);
        (value.unwrap_or(usize::MAX), row.seed)
    };
    rows.sort_by_key(position);
    let _held = crate::output::folder::lock(out, "--out")?;
    std::fs::create_dir_all(out).map_err(|e| OutputError::new(out, e))?;
    // Every shard checked: only now is anything copied.
    for row in rows.iter().filter(|r| !r.folder().is_empty()) {
        copy_folder(&sources[row.folder()], &out.join(row.folder()))?;
    }
    write_definition(&definition, out)?;
    write_tables(&definition, &rows, out)?;
    // The members drew PNG copies of their figures (record.png): the sweep's get them too.
    let png = rows
        .iter()
        .any(|r| !r.folder().is_empty() && out.join(r.folder()).join("deformation.png").is_file());
    draw_figures(&definition, &rows, out, png)?;
    // And their reports (record.report): the sweep's page too.
    if rows.iter().any(|r| {
        !r.folder().is_empty()
            && out
                .join(r.folder())
                .join(crate::report::page::FILE)
                .is_file()
    }) {
        crate::report::page::write_output(out)?;
    }
    let failed = rows.iter().filter(|r| !r.completed()).count();
    Ok(Outcome { rows, failed })
}

/// Copies folder `from` into `to`, with its subfolders (a run's `vtk/` frames).
fn copy_folder(from: &Path, to: &Path) -> Result<(), OutputError> {
    if from == to {
        return Ok(());
    }
    std::fs::create_dir_all(to).map_err(|e| OutputError::new(to, e))?;
    let entries = std::fs::read_dir(from).map_err(|e| OutputError::new(from, e))?;
    for entry in entries {
        let entry = entry.map_err(|e| OutputError::new(from, e))?;
        let target = to.join(entry.file_name());
        if entry.path().is_dir() {
            copy_folder(&entry.path(), &target)?;
        } else {
            std::fs::copy(entry.path(), &target).map_err(|e| OutputError::new(&target, e))?;
        }
    }
    Ok(())
}
