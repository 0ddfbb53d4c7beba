//! The sweep's runs: the members on `jobs` threads, each into its folder, `sweep.csv` rewritten
//! as each finishes; and the completion of an interrupted sweep.

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use indicatif::{ProgressBar, ProgressStyle};

use super::figures::draw_figures;
use super::tables::{write_rows, write_tables};
use super::{members, Definition, Member, Row, Shard};
use crate::engine::Core;
use crate::output::observers::{resume_folder, run_folder};
use crate::run::{Context, Observer, OutputError, RunError, Summary};
use crate::scene::InputError;
use crate::studies::Execution;

/// What a sweep did.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// The rows of `sweep.csv`.
    pub rows: Vec<Row>,
    /// Rows whose run did not complete.
    pub failed: usize,
}

/// Counts the steps of every run for one progress bar.
struct SharedProgress<'a> {
    bar: &'a ProgressBar,
}

impl Observer for SharedProgress<'_> {
    fn step(&mut self, core: &Core) -> Result<(), OutputError> {
        if core.steps().is_multiple_of(64) {
            self.bar.inc(64);
        }
        Ok(())
    }

    fn finish(&mut self, _run: &Context, summary: &Summary) -> Result<(), OutputError> {
        self.bar.inc(summary.steps % 64);
        Ok(())
    }
}

/// Runs the members `shard` takes, `jobs` at a time, into `out`, and writes `sweep.toml`,
/// `sweep.csv` (again as each member finishes, its rows in the sweep's order, so that a killed
/// sweep keeps the rows of its finished members), `sweep-mean.csv` and the figures.
///
/// With `resume`, `out` is an earlier sweep of `definition` (see [`resume`]): a member whose
/// folder holds a completed run keeps it, one stopped by a signal resumes from its checkpoint,
/// and every other one runs again from the start.
pub fn sweep(
    definition: &Definition,
    members: &[Member],
    shard: Shard,
    out: &Path,
    resume: bool,
    execution: &Execution,
) -> Result<Outcome, RunError> {
    let Execution {
        jobs,
        show_progress,
        ref cancel,
    } = *execution;
    let mine: Vec<&Member> = members.iter().filter(|m| shard.takes(m.index)).collect();
    let _held = crate::output::folder::lock(out, "--out")?;
    if !resume {
        clear_earlier_sweep(out)?;
    }
    let mut folders = std::collections::HashSet::new();
    for member in &mine {
        if !folders.insert(&member.folder) {
            return Err(InputError::new(
                "--values",
                &definition.key,
                format!(
                    "two values share the folder name {}: give distinct values",
                    member.folder
                ),
            )
            .into());
        }
        if !resume {
            crate::output::folder::check(&member.resolved, &out.join(&member.folder))?;
        }
    }
    std::fs::create_dir_all(out).map_err(|e| OutputError::new(out, e))?;
    write_definition(definition, out)?;
    let total: u64 = mine.iter().map(|m| m.resolved.total_steps()).sum();
    let bar = if show_progress && std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        ProgressBar::new(total).with_style(
            ProgressStyle::with_template(
                "{bar:40} {pos}/{len} steps of {msg}, {elapsed} elapsed, {eta} left",
            )
            .expect("a valid template"),
        )
    } else {
        ProgressBar::hidden()
    };
    bar.set_message(format!("{} runs", mine.len()));
    let next = AtomicUsize::new(0);
    let finished: Mutex<Finished> = Mutex::new(Finished {
        rows: (0..mine.len()).map(|_| None).collect(),
        failure: None,
    });
    let jobs = jobs.clamp(1, mine.len().max(1));
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| loop {
                if cancel.requested().is_some() {
                    break;
                }
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(member) = mine.get(k) else { break };
                let mut progress = SharedProgress { bar: &bar };
                let folder = out.join(&member.folder);
                let kept = resume.then(|| Row::completed_in(member, &folder)).flatten();
                let (row, outcome) = match kept {
                    Some(row) => (row, Ok(())),
                    None => {
                        let outcome = if resume && stopped_by_signal(&folder) {
                            resume_folder(&folder, &[], false, cancel)
                        } else {
                            let resolved = member.resolved.sharing_cores(jobs);
                            run_folder(&resolved, &folder, false, &mut [&mut progress], cancel)
                        };
                        (Row::of(member, &outcome), outcome.map(|_| ()))
                    }
                };
                let mut finished = finished.lock().expect("no run panicked");
                finished.rows[k] = Some(row);
                let so_far: Vec<Row> = finished.rows.iter().flatten().cloned().collect();
                let written = write_rows(definition, &so_far, out);
                // An output that could not be written is the machine's failure, not a run's.
                let failure = match (outcome, written) {
                    (Err(RunError::Output(e)), _) | (_, Err(e)) => Some(e),
                    _ => None,
                };
                if finished.failure.is_none() {
                    finished.failure = failure;
                }
            });
        }
    });
    bar.finish_and_clear();
    let finished = finished.into_inner().expect("no run panicked");
    let rows: Vec<Row> = mine
        .iter()
        .zip(finished.rows)
        .map(|(member, row)| row.unwrap_or_else(|| Row::not_run(member)))
        .collect();
    write_tables(definition, &rows, out)?;
    let png = mine.first().is_some_and(|m| m.resolved.scene.record.png);
    draw_figures(definition, &rows, out, png)?;
    if mine.first().is_some_and(|m| m.resolved.scene.record.report) {
        crate::report::page::write_output(out)?;
    }
    if let Some(e) = finished.failure {
        return Err(RunError::Output(e));
    }
    let failed = rows.iter().filter(|r| !r.completed()).count();
    Ok(Outcome { rows, failed })
}

/// What the members of a sweep gave so far: a row per finished member, the first output that
/// could not be written.
struct Finished {
    rows: Vec<Option<Row>>,
    failure: Option<OutputError>,
}

/// True when the run folder `folder` holds a run that a signal stopped, with its checkpoint.
pub(super) fn stopped_by_signal(folder: &Path) -> bool {
    let summary = std::fs::read_to_string(folder.join("summary.json")).unwrap_or_default();
    let reason = serde_json::from_str::<serde_json::Value>(&summary)
        .map(|s| s["stop_reason"] == "interrupted")
        .unwrap_or(false);
    reason && folder.join(crate::output::checkpoints::FILE).is_file()
}

/// `dem2d sweep --resume DIR`: the definition an earlier sweep recorded in `DIR/sweep.toml`,
/// with its members and its shard, to complete it with [`sweep`].
pub fn resume(dir: &Path) -> Result<(Definition, Vec<Member>, Shard), InputError> {
    let path = dir.join("sweep.toml");
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(&path).map_err(|e| {
        InputError::new(
            origin.as_str(),
            "sweep.toml",
            format!("cannot be read: {e}"),
        )
    })?;
    let definition: Definition = toml::from_str(&text)
        .map_err(|e| InputError::new(origin.as_str(), "sweep.toml", e.message()))?;
    let shard = definition
        .shard
        .as_deref()
        .map_or(Ok(Shard::WHOLE), Shard::parse)?;
    let members = members(&definition)?;
    Ok((definition, members, shard))
}

/// Refuses a folder that holds files but no sweep; removes an earlier sweep's run folders (those
/// its `sweep.csv` names), so that the folder never mixes two sweeps.
pub(super) fn clear_earlier_sweep(out: &Path) -> Result<(), RunError> {
    if !crate::output::folder::is_empty(out) && !out.join("sweep.toml").is_file() {
        return Err(InputError::new(
            "--out",
            &out.display().to_string(),
            "is not empty and holds no sweep; name a new or empty folder, or an earlier sweep's",
        )
        .into());
    }
    for stale in ["trends.json", "trends.md", crate::report::page::FILE] {
        let path = out.join(stale);
        if path.is_file() {
            std::fs::remove_file(&path).map_err(|e| OutputError::new(&path, e))?;
        }
    }
    let table = out.join("sweep.csv");
    let Ok(mut reader) = csv::Reader::from_path(&table) else {
        return Ok(());
    };
    for record in reader.records().flatten() {
        let Some(folder) = record
            .iter()
            .next_back()
            .filter(|f| !f.is_empty() && !f.contains(".."))
        else {
            continue;
        };
        let path = out.join(folder);
        if path.join("scene.toml").is_file() {
            std::fs::remove_dir_all(&path).map_err(|e| OutputError::new(&path, e))?;
        }
    }
    Ok(())
}

pub(super) fn write_definition(definition: &Definition, out: &Path) -> Result<(), OutputError> {
    let path = out.join("sweep.toml");
    let text = toml::to_string(definition).expect("a sweep definition serializes");
    std::fs::write(&path, text).map_err(|e| OutputError::new(&path, e))
}
