//! `report.html`: one page that shows a run, sweep, trade-off or comparison folder whole, read
//! from the files the folder holds (so that `dem2d report DIR` writes it for any folder, new or
//! old):
//!
//! * how it ended: the stop reason and every warning (a run's `summary.json`; a sweep's
//!   members, counted from `sweep.csv`);
//! * its tables: a run's summary, a sweep's means over seeds (`sweep-mean.csv`), the paper's
//!   trends with their statistics (`trends.json`, under [`crate::studies::trends::COLUMNS`]) and
//!   its members (`sweep.csv`), a trade-off's `tradeoff.csv` and convergence orders, a
//!   comparison's `compare.json`;
//! * every SVG figure of the folder, embedded;
//! * the scene: the overrides it was made with (`[derived_from]`) and the resolved TOML;
//! * links to the folder's data files and to the reports (or folders) of its members.

use std::path::{Path, PathBuf};

use super::html::{Notice, Page};
use crate::run::{OutputError, RunError, Summary};
use crate::scene::{DerivedFrom, InputError, Scene};
use crate::studies::trends::{lines, Trend, COLUMNS, READINGS};

/// The page's file name.
pub const FILE: &str = "report.html";

/// What a folder holds, told by its files.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `scene.toml` with `summary.json` or `timeseries.csv`.
    Run,
    /// `sweep.toml`.
    Sweep,
    /// `tradeoff.csv`.
    Tradeoff,
    /// `compare.json`.
    Comparison,
}

impl Kind {
    /// What `dir` holds; `None` for a folder dem2d did not write.
    pub fn of(dir: &Path) -> Option<Kind> {
        let has = |name: &str| dir.join(name).is_file();
        if has("sweep.toml") {
            Some(Kind::Sweep)
        } else if has("tradeoff.csv") {
            Some(Kind::Tradeoff)
        } else if has("compare.json") {
            Some(Kind::Comparison)
        } else if has("scene.toml") && (has("summary.json") || has("timeseries.csv")) {
            Some(Kind::Run)
        } else {
            None
        }
    }
}

/// Writes `dir/report.html` and returns its path. A folder that holds none of a run, a sweep, a
/// trade-off or a comparison is refused, naming what it lacks.
pub fn write(dir: &Path) -> Result<PathBuf, RunError> {
    let kind = Kind::of(dir).ok_or_else(|| {
        InputError::new(
            "report",
            &dir.display().to_string(),
            "holds no run (scene.toml with summary.json), sweep (sweep.toml), trade-off \
             (tradeoff.csv) or comparison (compare.json)",
        )
    })?;
    let reader = Reader { dir };
    let page = match kind {
        Kind::Run => run(&reader)?,
        Kind::Sweep => sweep(&reader)?,
        Kind::Tradeoff => tradeoff(&reader)?,
        Kind::Comparison => comparison(&reader)?,
    };
    let path = dir.join(FILE);
    crate::output::folder::write_atomically(&path, page.finish().into_bytes())?;
    Ok(path)
}

/// [`write`] at the end of a run, sweep or trade-off that wrote `dir` (`record.report`): a
/// folder it cannot read is an output error of the page.
pub fn write_output(dir: &Path) -> Result<PathBuf, OutputError> {
    write(dir).map_err(|e| match e {
        RunError::Output(e) => e,
        RunError::Input(e) => {
            OutputError::new(&dir.join(FILE), std::io::Error::other(e.to_string()))
        }
    })
}

/// Reads the folder's files, each failure naming the file.
struct Reader<'a> {
    dir: &'a Path,
}

impl Reader<'_> {
    fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    fn has(&self, name: &str) -> bool {
        self.path(name).is_file()
    }

    fn text(&self, name: &str) -> Result<String, RunError> {
        let path = self.path(name);
        std::fs::read_to_string(&path).map_err(|e| OutputError::new(&path, e).into())
    }

    fn unreadable(&self, name: &str, message: impl std::fmt::Display) -> RunError {
        InputError::new(self.path(name).display().to_string(), "syntax", message).into()
    }

    fn json<T: serde::de::DeserializeOwned>(&self, name: &str) -> Result<T, RunError> {
        serde_json::from_str(&self.text(name)?).map_err(|e| self.unreadable(name, e))
    }

    /// A CSV file's header and rows.
    fn csv(&self, name: &str) -> Result<(Vec<String>, Vec<Vec<String>>), RunError> {
        let text = self.text(name)?;
        let mut reader = csv::Reader::from_reader(text.as_bytes());
        let header = reader
            .headers()
            .map_err(|e| self.unreadable(name, e))?
            .iter()
            .map(String::from)
            .collect();
        let rows = reader
            .records()
            .map(|r| r.map(|r| r.iter().map(String::from).collect()))
            .collect::<Result<_, _>>()
            .map_err(|e| self.unreadable(name, e))?;
        Ok((header, rows))
    }

    /// The folder's SVG figures, by name.
    fn figures(&self, page: &mut Page) -> Result<(), RunError> {
        let entries = std::fs::read_dir(self.dir).map_err(|e| OutputError::new(self.dir, e))?;
        let mut names: Vec<String> = entries
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|name| name.ends_with(".svg"))
            .collect();
        names.sort();
        page.heading("Figures");
        if names.is_empty() {
            page.paragraph("This folder holds no figure.");
        }
        for name in names {
            let path = self.path(&name);
            let svg = std::fs::read(&path).map_err(|e| OutputError::new(&path, e))?;
            page.figure(&name, &svg);
        }
        Ok(())
    }

    /// Links to those of `names` the folder holds.
    fn files(&self, page: &mut Page, names: &[&str]) {
        let links: Vec<(String, String)> = names
            .iter()
            .filter(|name| self.has(name))
            .map(|name| (name.to_string(), name.to_string()))
            .collect();
        if !links.is_empty() {
            page.heading("Data");
            page.links(&links);
        }
    }

    /// Links to the member folders `folders` (relative to this one): to each one's report where
    /// it has one, else to the folder.
    fn members(&self, page: &mut Page, folders: &[String]) {
        let links: Vec<(String, String)> = folders
            .iter()
            .map(|folder| {
                let target = if self.path(folder).join(FILE).is_file() {
                    format!("{folder}/{FILE}")
                } else {
                    format!("{folder}/")
                };
                (folder.clone(), target)
            })
            .collect();
        if !links.is_empty() {
            page.links(&links);
        }
    }

    /// The subfolders dem2d wrote, by name.
    fn subfolders(&self) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(self.dir)
            .into_iter()
            .flatten()
            .flatten()
            .filter(|e| Kind::of(&e.path()).is_some())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }
}

/// The scene of `scene.toml` in `reader`'s folder: the overrides it was made with and the
/// resolved file as written.
fn scene_section(reader: &Reader, page: &mut Page, name: &str) -> Result<(), RunError> {
    let text = reader.text(name)?;
    page.heading("Scene");
    if let Ok(scene) = Scene::from_toml(&text, name, &[]) {
        if let Some(derived) = &scene.derived_from {
            let set = if derived.set.is_empty() {
                "no overrides".to_string()
            } else {
                format!("overrides: {}", derived.set.join(", "))
            };
            page.paragraph(&format!("The scene {}, {set}.", derived.scene));
        }
    }
    page.paragraph(&format!("{name}, resolved: every key as the run used it."));
    page.preformatted(&text);
    Ok(())
}

/// The label of the scene in `scene.toml` at `path` (its name and overrides), or `fallback`.
fn label(path: &Path, fallback: &str) -> String {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|text| Scene::from_toml(&text, "scene.toml", &[]).ok())
        .map_or_else(|| fallback.to_string(), |scene| scene.label())
}

/// A JSON value as `key, value` rows: nested objects as `outer.inner`, arrays of numbers or
/// words on one row.
fn flatten(prefix: &str, value: &serde_json::Value, rows: &mut Vec<Vec<String>>) {
    use serde_json::Value;
    let scalar = |v: &Value| match v {
        Value::String(s) => s.clone(),
        Value::Null => String::new(),
        v => v.to_string(),
    };
    match value {
        Value::Object(map) => {
            for (key, v) in map {
                let name = if prefix.is_empty() {
                    key.clone()
                } else {
                    format!("{prefix}.{key}")
                };
                flatten(&name, v, rows);
            }
        }
        Value::Array(items) if items.iter().any(|v| v.is_object() || v.is_array()) => {
            for (k, v) in items.iter().enumerate() {
                flatten(&format!("{prefix}[{k}]"), v, rows);
            }
        }
        Value::Array(items) => rows.push(vec![
            prefix.to_string(),
            items.iter().map(scalar).collect::<Vec<_>>().join(", "),
        ]),
        v => rows.push(vec![prefix.to_string(), scalar(v)]),
    }
}

/// A JSON value as a table: a list of objects with a column per key (`tradeoff.json`), anything
/// else as `figure, value` rows ([`flatten`]).
fn key_value_table(page: &mut Page, value: &serde_json::Value) {
    if let Some(items) = value.as_array() {
        let objects: Vec<_> = items.iter().filter_map(|v| v.as_object()).collect();
        if let Some(first) = objects.first().filter(|_| objects.len() == items.len()) {
            let header: Vec<String> = first.keys().cloned().collect();
            let rows: Vec<Vec<String>> = objects
                .iter()
                .map(|object| {
                    header
                        .iter()
                        .map(|key| match object.get(key) {
                            Some(serde_json::Value::String(s)) => s.clone(),
                            Some(serde_json::Value::Null) | None => String::new(),
                            Some(v) => v.to_string(),
                        })
                        .collect()
                })
                .collect();
            page.table(&header, &rows);
            return;
        }
    }
    let mut rows = Vec::new();
    flatten("", value, &mut rows);
    page.table(&["figure".into(), "value".into()], &rows);
}

/// A run: how it ended, its summary, figures, scene and files.
fn run(reader: &Reader) -> Result<Page, RunError> {
    let mut page = Page::new(&format!(
        "Run: {}",
        label(&reader.path("scene.toml"), "(no scene)")
    ));
    if reader.has("summary.json") {
        let summary: Summary = reader.json("summary.json")?;
        let notice = if summary.stop_reason.completed() {
            Notice::Completed
        } else {
            Notice::Stopped
        };
        page.notice(
            notice,
            &format!(
                "{} after {} steps, t = {:.6e} s, on the {} engine ({} elements).",
                summary.stop_reason, summary.steps, summary.time, summary.engine, summary.elements
            ),
        );
        for warning in &summary.warnings {
            page.notice(Notice::Warning, &format!("warning: {warning}"));
        }
        reader.figures(&mut page)?;
        page.heading("Summary");
        let value = serde_json::to_value(&summary).expect("a summary serializes");
        key_value_table(&mut page, &value);
    } else {
        page.notice(
            Notice::Stopped,
            "No summary.json: the run was killed before its end (dem2d resume DIR continues \
             it from its last checkpoint).",
        );
        reader.figures(&mut page)?;
    }
    scene_section(reader, &mut page, "scene.toml")?;
    reader.files(
        &mut page,
        &[
            "timeseries.csv",
            "summary.json",
            "scene.toml",
            "pairs.csv",
            "wave.csv",
            "wave.json",
            "run.pvd",
            "dumps/index.csv",
        ],
    );
    Ok(page)
}

/// A word of `sweep.toml`, or nothing.
fn word(definition: &toml::Table, key: &str) -> String {
    definition
        .get(key)
        .and_then(toml::Value::as_str)
        .unwrap_or_default()
        .to_string()
}

/// A list of words of `sweep.toml`, or none.
fn words(definition: &toml::Table, key: &str) -> Vec<String> {
    definition
        .get(key)
        .and_then(toml::Value::as_array)
        .map_or_else(Vec::new, |items| {
            items
                .iter()
                .filter_map(|v| v.as_str().map(String::from))
                .collect()
        })
}

/// The scene a sweep ran, labelled as its figures are ([`DerivedFrom::label`]), without the
/// overrides of `keys`: `small [run.t_end=3e-4]`.
fn swept_scene(definition: &toml::Table, keys: &[&str]) -> String {
    DerivedFrom {
        scene: word(definition, "scene"),
        set: words(definition, "overrides")
            .into_iter()
            .filter(|o| !keys.contains(&crate::scene::setting_key(o)))
            .collect(),
    }
    .label()
}

/// A sweep: its members' ends, the means over seeds, the trends, figures, definition and
/// members.
fn sweep(reader: &Reader) -> Result<Page, RunError> {
    let definition: toml::Table = toml::from_str(&reader.text("sweep.toml")?)
        .map_err(|e| reader.unreadable("sweep.toml", e))?;
    let mut page = Page::new(&format!(
        "Sweep of {} over {} ({} seeds): {}",
        word(&definition, "key"),
        words(&definition, "values").join(", "),
        definition
            .get("seeds")
            .map_or(String::new(), |v| v.to_string()),
        swept_scene(&definition, &[]),
    ));
    let (header, rows) = reader.csv("sweep.csv")?;
    let column = |name: &str| header.iter().position(|h| h == name);
    if let Some(stop) = column("stop_reason") {
        let unfinished: Vec<&Vec<String>> =
            rows.iter().filter(|r| r[stop] != "completed").collect();
        if unfinished.is_empty() {
            page.notice(
                Notice::Completed,
                &format!("All {} members completed.", rows.len()),
            );
        } else {
            page.notice(
                Notice::Stopped,
                &format!(
                    "{} of {} members did not complete: {}.",
                    unfinished.len(),
                    rows.len(),
                    unfinished
                        .iter()
                        .map(|r| r[stop].as_str())
                        .collect::<Vec<_>>()
                        .join("; ")
                ),
            );
        }
    }
    if reader.has("sweep-mean.csv") {
        page.heading("Means over seeds");
        let (header, rows) = reader.csv("sweep-mean.csv")?;
        page.table(&header, &rows);
    }
    if reader.has("trends.json") {
        page.heading("The paper's trends as P_pl falls");
        let trends: Vec<Trend> = reader.json("trends.json")?;
        let header: Vec<String> = COLUMNS.iter().map(|c| c.to_string()).collect();
        let cells: Vec<Vec<String>> = lines(&trends)
            .into_iter()
            .map(|l| l.cells.to_vec())
            .collect();
        page.table(&header, &cells);
        for (term, meaning) in READINGS {
            page.definition(term, meaning);
        }
    } else if reader.has("trends.md") {
        page.heading("The paper's trends as P_pl falls");
        let text = reader.text("trends.md")?;
        for paragraph in text.split("\n\n").filter(|p| !p.starts_with('#')) {
            page.paragraph(paragraph.trim());
        }
    }
    reader.figures(&mut page)?;
    page.heading("Definition");
    page.paragraph("sweep.toml: the scene, its overrides, the key, its values and the seeds.");
    page.preformatted(&reader.text("sweep.toml")?);
    page.heading("Members");
    page.table(&header, &rows);
    if let Some(folder) = column("folder") {
        let folders: Vec<String> = rows
            .iter()
            .map(|r| r[folder].clone())
            .filter(|f| !f.is_empty())
            .collect();
        reader.members(&mut page, &folders);
    }
    reader.files(
        &mut page,
        &[
            "sweep.csv",
            "sweep-mean.csv",
            "trends.json",
            "trends.md",
            "sweep.toml",
        ],
    );
    Ok(page)
}

/// A trade-off: its table, the energy error's order of convergence, the figure and the
/// engines' sweeps.
fn tradeoff(reader: &Reader) -> Result<Page, RunError> {
    let members = reader.subfolders();
    let scene = members
        .iter()
        .find_map(|m| {
            let text = std::fs::read_to_string(reader.path(m).join("sweep.toml")).ok()?;
            let definition: toml::Table = toml::from_str(&text).ok()?;
            Some(swept_scene(&definition, &["run.engine"]))
        })
        .unwrap_or_default();
    let mut page = Page::new(&format!("Trade-off of speed and accuracy: {scene}"));
    page.heading("Runs, by engine and multiple of the automatic time step");
    let (header, rows) = reader.csv("tradeoff.csv")?;
    page.table(&header, &rows);
    if reader.has("tradeoff.json") {
        page.heading("Order of convergence of the energy error");
        let value: serde_json::Value = reader.json("tradeoff.json")?;
        key_value_table(&mut page, &value);
    }
    reader.figures(&mut page)?;
    page.heading("The engines' sweeps");
    reader.members(&mut page, &members);
    reader.files(&mut page, &["tradeoff.csv", "tradeoff.json"]);
    Ok(page)
}

/// A comparison of the engines: the agreement report and the two runs.
fn comparison(reader: &Reader) -> Result<Page, RunError> {
    let members = reader.subfolders();
    let scene = members.first().map_or_else(String::new, |m| {
        label(&reader.path(m).join("scene.toml"), m)
    });
    let mut page = Page::new(&format!("Both engines: {scene}"));
    page.heading("Agreement");
    let value: serde_json::Value = reader.json("compare.json")?;
    key_value_table(&mut page, &value);
    reader.figures(&mut page)?;
    page.heading("The runs");
    reader.members(&mut page, &members);
    reader.files(&mut page, &["compare.json"]);
    Ok(page)
}
