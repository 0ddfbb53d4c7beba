//! `dem2d sweep`: one scene key over a list of values, each on one or more packings (seeds), the
//! runs in parallel, and the table of their figures.
//!
//! Every member of the sweep (value × seed) is resolved before the first run starts, so a bad
//! value is refused with nothing written. Each member runs into its own folder of the sweep
//! folder with the observers of a run folder; `sweep.csv` gets one row per member in the sweep's
//! order (values as given, then seeds), whatever order the runs finished in:
//!
//! `KEY, packing.seed, stop_reason, peak_pressure, strain_at_peak, max_strain,
//! residual_strain, E_k, E_r, E_p, E_pl, E_d, E_visc, E_pis, W_ext, plastic_pair_fraction,
//! max_energy_error, wall_seconds, particle_steps_per_second, folder`.
//!
//! A granular run is chaotic, so a single run is one sample: with several seeds
//! `sweep-mean.csv` gives, per value, the mean and the sample standard deviation of every figure
//! over the completed runs. A run that stops keeps its row, with its reason. A shard (`K/N`) runs
//! the members whose position in the sweep is K − 1 modulo N; [`merge`] joins shards into the
//! table the whole sweep would have written (timing columns aside, which measure the machine).
//! `sweep.toml` records what was swept, so that only shards of one sweep are joined, and so that
//! [`resume`] can complete an interrupted or killed sweep. `sweep.csv` is rewritten as each
//! member finishes; an interrupted sweep's rows, figures and `trends.md` say that it was.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};

use super::trends::{markdown, trends};
use super::Execution;
use crate::engine::ledger::{columns, Ledger};
use crate::engine::Core;
use crate::output::folder::default_folder;
use crate::output::observers::{energy_lines, resume_folder, run_folder};
use crate::output::record::read_columns_where_present;
use crate::report::plots::{grid, line_chart, Panel, PlotError, Series, PALETTE};
use crate::run::{Context, Observer, OutputError, RunError, Summary};
use crate::scene::{setting_key, InputError, Resolved, Scene};

/// A figure of a run, a column of `sweep.csv` and `sweep-mean.csv`: its name and where a
/// summary holds it.
#[derive(Clone, Copy)]
pub struct Figure {
    /// The column's name.
    pub name: &'static str,
    of: Source,
}

/// Where a [`Figure`] is read.
#[derive(Clone, Copy)]
enum Source {
    Summary(fn(&Summary) -> f64),
    Ledger(fn(&Ledger) -> f64),
}

impl Figure {
    /// The figure of the run `summary` reports.
    pub fn of(&self, summary: &Summary) -> f64 {
        match self.of {
            Source::Summary(of) => of(summary),
            Source::Ledger(of) => of(&summary.ledger),
        }
    }
}

/// The figures of a row after the key, the seed and the stop reason, in the order of
/// `sweep.csv`: those of P(ε), the ledger's columns but `E_total` (whose balance
/// `max_energy_error` reports) with `E_visc` (0 under a law without a dashpot, so that a sweep
/// over `contact.law` has one table), the share of plastic pairs and the energy error.
pub fn figures() -> Vec<Figure> {
    let summary = |name, of| Figure {
        name,
        of: Source::Summary(of),
    };
    let mut all = vec![
        summary("peak_pressure", |s| s.figures.peak_pressure),
        summary("strain_at_peak", |s| s.figures.strain_at_peak),
        summary("max_strain", |s| s.figures.max_strain),
        summary("residual_strain", |s| s.residual_strain),
    ];
    all.extend(
        columns(true)
            .into_iter()
            .filter(|c| c.name != "E_total")
            .map(|c| Figure {
                name: c.name,
                of: Source::Ledger(c.value),
            }),
    );
    all.extend([
        summary("plastic_pair_fraction", |s| s.plastic_pair_fraction),
        summary("max_energy_error", |s| s.max_energy_error),
    ]);
    all
}

/// The position of the figure `name` among [`figures`].
pub fn figure_index(name: &str) -> Option<usize> {
    figures().iter().position(|f| f.name == name)
}

/// What a sweep runs: recorded in `sweep.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Definition {
    /// The scene file.
    pub scene: PathBuf,
    /// The `--set` overrides applied to every member.
    pub overrides: Vec<String>,
    /// The swept key.
    pub key: String,
    /// Its values, as `--set` takes them.
    pub values: Vec<String>,
    /// Packings per value.
    pub seeds: u32,
    /// The slice of the sweep this folder runs (`K/N`), if not the whole.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<String>,
}

impl Definition {
    /// The sweep of the scene file `scene` (`loaded`, with `overrides`) that a command asks
    /// for: `key` over `values` if it names a key (one packing unless `seeds` says more), else
    /// the scene's `[sweep]` table (its seeds unless `seeds` says otherwise); `shard` the slice
    /// to run.
    pub fn asked(
        scene: &Path,
        loaded: &Scene,
        overrides: Vec<String>,
        key: Option<String>,
        values: Vec<String>,
        seeds: Option<u32>,
        shard: Shard,
    ) -> Result<Self, InputError> {
        let (key, values, scene_seeds) =
            match (key, &loaded.sweep) {
                (Some(key), _) => (key, values, 1),
                (None, Some(spec)) if values.is_empty() => {
                    (spec.key.clone(), spec.value_texts(), spec.seeds)
                }
                (None, _) => return Err(InputError::new(
                    scene.display().to_string(),
                    "--key",
                    "name the key and its values (--key contact.p_pl --values inf,1e9), or give \
                     the scene a [sweep] table",
                )),
            };
        Ok(Definition {
            scene: scene.to_path_buf(),
            overrides,
            key,
            values,
            seeds: seeds.unwrap_or(scene_seeds),
            shard: (shard != Shard::WHOLE).then(|| format!("{}/{}", shard.index, shard.count)),
        })
    }

    /// Where the sweep writes unless told: `runs/NAME-sweep`, or `runs/NAME-sweep-shard-K-of-N`
    /// for a shard, NAME the scene file's stem.
    pub fn default_out(&self, shard: Shard) -> PathBuf {
        let suffix = if shard == Shard::WHOLE {
            "-sweep".to_string()
        } else {
            format!("-sweep-shard-{}-of-{}", shard.index, shard.count)
        };
        default_folder(&self.scene, &suffix)
    }
}

/// One run of the sweep.
pub struct Member {
    /// Position in the sweep.
    pub index: usize,
    /// The value of the key.
    pub value: String,
    /// The packing's seed.
    pub seed: u64,
    /// The scene, resolved.
    pub resolved: Resolved,
    /// Its folder, relative to the sweep folder.
    pub folder: String,
}

/// Which slice of a sweep to run: the K-th of N (1 ≤ K ≤ N).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// K.
    pub index: usize,
    /// N.
    pub count: usize,
}

impl Shard {
    /// The whole sweep.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Reads `K/N`.
    pub fn parse(text: &str) -> Result<Self, InputError> {
        let bad = || {
            InputError::new(
                "command line",
                "--shard",
                format!("expected K/N with 1 ≤ K ≤ N, found \"{text}\""),
            )
        };
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    fn takes(&self, position: usize) -> bool {
        position % self.count == self.index - 1
    }
}

/// Where an error of the swept key or value comes from.
const SWEPT: &str = "the swept key (--key and --values, or [sweep])";

/// The members of `definition`, every one resolved (so that every value is checked) before any
/// runs.
pub fn members(definition: &Definition) -> Result<Vec<Member>, InputError> {
    if definition.key == "packing.seed" {
        return Err(InputError::new(
            "command line",
            "--key",
            "packing.seed is swept with --seeds N (seeds packing.seed, packing.seed + 1, …)",
        ));
    }
    if definition
        .overrides
        .iter()
        .any(|o| setting_key(o) == definition.key)
    {
        return Err(InputError::new(
            "command line",
            &definition.key,
            "is the swept key and is also set (by --set, or --engine for run.engine): sweep it \
             or set it, not both",
        ));
    }
    // The same value written two ways (1e9 and 1000000000) is the same run.
    let same = |a: &str, b: &str| match (a.trim().parse::<f64>(), b.trim().parse::<f64>()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a.trim() == b.trim(),
    };
    if let Some(twice) = definition
        .values
        .iter()
        .enumerate()
        .find(|(k, v)| definition.values[..*k].iter().any(|w| same(w, v)))
    {
        return Err(InputError::new(
            "command line",
            "--values",
            format!("{} is given twice; give each value once", twice.1),
        ));
    }
    if definition.values.is_empty() {
        return Err(InputError::new(
            "command line",
            "--values",
            "give at least one value",
        ));
    }
    let scene_text = definition.scene.display().to_string();
    let (base, _) = Scene::load(&scene_text, &definition.overrides)?;
    let mut members = Vec::new();
    for value in &definition.values {
        for offset in 0..u64::from(definition.seeds) {
            let seed = base.packing.seed + offset;
            let mut settings = definition.overrides.clone();
            settings.push(format!("{}={value}", definition.key));
            settings.push(format!("packing.seed={seed}"));
            // The base scene loaded: what fails now is the swept key or its value.
            let (mut scene, path) =
                Scene::load(&scene_text, &settings).map_err(|e| InputError {
                    origin: SWEPT.into(),
                    message: format!("{} (the sweep's value {value})", e.message),
                })?;
            scene.sweep = None;
            let resolved = Resolved::new(&scene, &path)?;
            let leaf = definition.key.rsplit('.').next().unwrap_or(&definition.key);
            members.push(Member {
                index: members.len(),
                value: value.clone(),
                seed,
                resolved,
                folder: folder_name(&format!("{leaf}={value}-seed{seed}")),
            });
        }
    }
    Ok(members)
}

/// A folder name made of the characters that are safe everywhere.
fn folder_name(text: &str) -> String {
    text.chars()
        .filter(|c| *c != '"')
        .map(|c| {
            if c.is_ascii_alphanumeric() || "._=+-".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// One row of `sweep.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The swept key's value, as the sweep gives it.
    pub value: String,
    /// The packing's seed.
    pub seed: u64,
    /// Why the run stopped: its `stop_reason`, `error: …` for a run that could not start,
    /// [`NOT_RUN`] for one the sweep never started.
    pub stop_reason: String,
    /// What it measured; `None` for a run that could not start or never started.
    pub measured: Option<Measured>,
    /// The run's folder, relative to the sweep folder; `None` for a run never started.
    pub folder: Option<String>,
}

/// What a run of a sweep measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Measured {
    /// Its [`figures`], in their order.
    pub figures: Vec<f64>,
    /// Wall-clock seconds of its stepping.
    pub wall_seconds: f64,
    /// Its elements × steps per wall-clock second.
    pub particle_steps_per_second: f64,
}

impl Row {
    fn of(member: &Member, outcome: &Result<Summary, RunError>) -> Self {
        let (stop_reason, measured) = match outcome {
            Ok(s) => (
                s.stop_reason.to_string(),
                Some(Measured {
                    figures: figures().iter().map(|f| f.of(s)).collect(),
                    wall_seconds: s.wall_seconds,
                    particle_steps_per_second: s.particle_steps_per_second,
                }),
            ),
            Err(e) => (format!("error: {e}"), None),
        };
        Row {
            value: member.value.clone(),
            seed: member.seed,
            stop_reason,
            measured,
            folder: Some(member.folder.clone()),
        }
    }

    /// The row of a member that never started (the sweep was interrupted first).
    fn not_run(member: &Member) -> Self {
        Row {
            value: member.value.clone(),
            seed: member.seed,
            stop_reason: NOT_RUN.into(),
            measured: None,
            folder: None,
        }
    }

    /// The row of a member that completed in its folder, made of its `summary.json` as
    /// [`Row::of`] makes it of the summary in memory (serde_json reads every f64 back to its
    /// bits); `None` unless the summary is there, readable and says "completed".
    fn completed_in(member: &Member, folder: &Path) -> Option<Self> {
        let summary = Summary::read(&folder.join("summary.json")).ok()?;
        summary
            .stop_reason
            .completed()
            .then(|| Row::of(member, &Ok(summary)))
    }

    /// The row as the fields of `sweep.csv` ([`header`]): an empty field where it has nothing.
    pub fn fields(&self) -> Vec<String> {
        let mut fields = vec![
            self.value.clone(),
            self.seed.to_string(),
            self.stop_reason.clone(),
        ];
        match &self.measured {
            Some(m) => {
                fields.extend(m.figures.iter().map(f64::to_string));
                fields.push(m.wall_seconds.to_string());
                fields.push(m.particle_steps_per_second.to_string());
            }
            None => fields.extend((0..figures().len() + 2).map(|_| String::new())),
        }
        fields.push(self.folder.clone().unwrap_or_default());
        fields
    }

    /// The row [`Row::fields`] wrote; why not, when `fields` is not such a row.
    pub fn parse(fields: &[&str]) -> Result<Self, String> {
        let count = figures().len();
        if fields.len() != count + 6 {
            return Err(format!(
                "has {} fields where a row of sweep.csv has {}",
                fields.len(),
                count + 6
            ));
        }
        let number = |text: &str| {
            text.parse::<f64>()
                .map_err(|_| format!("has {text:?} where a number belongs"))
        };
        let measured = if fields[3].is_empty() {
            None
        } else {
            Some(Measured {
                figures: fields[3..3 + count]
                    .iter()
                    .map(|t| number(t))
                    .collect::<Result<_, _>>()?,
                wall_seconds: number(fields[3 + count])?,
                particle_steps_per_second: number(fields[4 + count])?,
            })
        };
        Ok(Row {
            value: fields[0].to_string(),
            seed: fields[1]
                .parse()
                .map_err(|_| format!("has the seed {:?}", fields[1]))?,
            stop_reason: fields[2].to_string(),
            measured,
            folder: (!fields[5 + count].is_empty()).then(|| fields[5 + count].to_string()),
        })
    }

    /// True when the run was stopped by a signal, or never started because of one.
    pub fn interrupted(&self) -> bool {
        self.stop_reason == "interrupted" || self.stop_reason == NOT_RUN
    }

    /// True when the run reached its end.
    pub fn completed(&self) -> bool {
        self.stop_reason == "completed"
    }

    /// Figure `k` of [`figures`], if the run produced it.
    pub fn figure(&self, k: usize) -> Option<f64> {
        self.measured.as_ref().map(|m| m.figures[k])
    }

    /// The run's folder, relative to the sweep folder; empty for a run never started.
    pub fn folder(&self) -> &str {
        self.folder.as_deref().unwrap_or("")
    }
}

/// The stop reason of a member that never started.
pub const NOT_RUN: &str = "not run (interrupted)";

/// The header of `sweep.csv` for `key`.
pub fn header(key: &str) -> Vec<String> {
    let mut header = vec![key.to_string(), "packing.seed".into(), "stop_reason".into()];
    header.extend(figures().iter().map(|f| f.name.to_string()));
    header.extend(["wall_seconds", "particle_steps_per_second", "folder"].map(String::from));
    header
}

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
    draw_figures(definition, &rows, out)?;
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
fn stopped_by_signal(folder: &Path) -> bool {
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

/// `fig1-deformation.svg`: the averaged P(ε) of every value overlaid, with the applied
/// pressure; `fig2-energies.svg`: one panel per value, on the same axes, with every ledger
/// column. Each value is drawn from its first packing that ran.
fn draw_figures(definition: &Definition, rows: &[Row], out: &Path) -> Result<(), OutputError> {
    let mut deformation = Vec::new();
    let mut applied = None;
    let mut energies = Vec::new();
    let mut names = vec![
        "t",
        "strain",
        "strain_avg",
        "pressure_avg",
        "applied_pressure",
    ];
    names.extend(columns(true).iter().map(|c| c.name));
    for (k, value) in definition.values.iter().enumerate() {
        let readable = rows.iter().filter(|r| &r.value == value).find_map(|r| {
            // A member under a law without a dashpot has no E_visc: an empty column.
            let path = out.join(r.folder()).join("timeseries.csv");
            read_columns_where_present(&path, &names).ok()
        });
        let Some(columns) = readable else {
            continue;
        };
        let pairs = |x: usize, y: usize, scale: f64| -> Vec<(f64, f64)> {
            columns[x]
                .iter()
                .zip(&columns[y])
                .map(|(&a, &b)| (a * scale, b * 1e-6))
                .collect()
        };
        let label = format!("{} = {value}", definition.key);
        deformation.push(Series {
            label: label.clone(),
            colour: PALETTE[k % PALETTE.len()],
            width: 2,
            points: pairs(2, 3, 1.0),
        });
        applied.get_or_insert_with(|| Series {
            label: "applied f(t)/(W·2r)".into(),
            colour: [120, 120, 120],
            width: 1,
            points: pairs(1, 4, 1.0),
        });
        let lines = energy_lines(&|name| {
            let y = names.iter().position(|n| *n == name)?;
            // An empty column is one the member's law does not have.
            (!columns[y].is_empty()).then(|| {
                columns[0]
                    .iter()
                    .zip(&columns[y])
                    .map(|(&t, &e)| (t * 1e3, e))
                    .collect()
            })
        });
        energies.push(Panel {
            caption: label,
            x_label: "time (ms)".into(),
            y_label: "energy (J)".into(),
            lines,
        });
    }
    deformation.extend(applied);
    let name = definition
        .scene
        .file_stem()
        .map_or(String::new(), |n| n.to_string_lossy().into_owned());
    let interrupted = rows.iter().filter(|r| r.interrupted()).count();
    let title = match interrupted {
        0 => format!("{name}: sweep of {}", definition.key),
        n => format!(
            "{name}: sweep of {} (interrupted: {n} of {} runs unfinished)",
            definition.key,
            rows.len()
        ),
    };
    let path = out.join("fig1-deformation.svg");
    let fail = |path: &Path| {
        let path = path.to_path_buf();
        move |e: PlotError| OutputError::new(&path, std::io::Error::other(e.message))
    };
    line_chart(
        &path,
        &format!("{title}, P(ε) averaged over run.pressure_window"),
        "strain ε (averaged)",
        "pressure (MPa)",
        &deformation,
    )
    .map_err(fail(&path))?;
    let path = out.join("fig2-energies.svg");
    grid(&path, &title, &energies, true).map_err(fail(&path))
}

/// Refuses a folder that holds files but no sweep; removes an earlier sweep's run folders (those
/// its `sweep.csv` names), so that the folder never mixes two sweeps.
fn clear_earlier_sweep(out: &Path) -> Result<(), RunError> {
    if !crate::output::folder::is_empty(out) && !out.join("sweep.toml").is_file() {
        return Err(InputError::new(
            "--out",
            &out.display().to_string(),
            "is not empty and holds no sweep; name a new or empty folder, or an earlier sweep's",
        )
        .into());
    }
    for stale in ["trends.json", "trends.md"] {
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

fn write_definition(definition: &Definition, out: &Path) -> Result<(), OutputError> {
    let path = out.join("sweep.toml");
    let text = toml::to_string(definition).expect("a sweep definition serializes");
    std::fs::write(&path, text).map_err(|e| OutputError::new(&path, e))
}

fn csv_error(path: &Path) -> impl Fn(csv::Error) -> OutputError + '_ {
    move |e| OutputError::new(path, std::io::Error::other(e))
}

/// Writes `sweep.csv` and `sweep-mean.csv`, and for a sweep of `contact.p_pl` the paper's
/// trends (`trends.json`, `trends.md`, see [`super::trends`]).
fn write_tables(definition: &Definition, rows: &[Row], out: &Path) -> Result<(), OutputError> {
    write_rows(definition, rows, out)?;

    let path = out.join("sweep-mean.csv");
    let mut writer = csv::Writer::from_path(&path).map_err(csv_error(&path))?;
    let mut header = vec![definition.key.clone(), "runs".into(), "completed".into()];
    for figure in figures() {
        header.push(format!("{}_mean", figure.name));
        header.push(format!("{}_std", figure.name));
    }
    writer.write_record(&header).map_err(csv_error(&path))?;
    for value in &definition.values {
        let of_value: Vec<&Row> = rows.iter().filter(|r| &r.value == value).collect();
        if of_value.is_empty() {
            continue;
        }
        let completed: Vec<&Row> = of_value.iter().copied().filter(|r| r.completed()).collect();
        let mut record = vec![
            value.clone(),
            of_value.len().to_string(),
            completed.len().to_string(),
        ];
        for k in 0..figures().len() {
            let samples: Vec<f64> = completed.iter().filter_map(|r| r.figure(k)).collect();
            let (mean, std) = mean_and_std(&samples);
            record.push(mean.map_or(String::new(), |m| m.to_string()));
            record.push(std.map_or(String::new(), |s| s.to_string()));
        }
        writer.write_record(&record).map_err(csv_error(&path))?;
    }
    writer.flush().map_err(|e| OutputError::new(&path, e))?;
    let interrupted = rows.iter().filter(|r| r.interrupted()).count();
    if definition.key == "contact.p_pl" && interrupted > 0 {
        let path = out.join("trends.json");
        if path.is_file() {
            std::fs::remove_file(&path).map_err(|e| OutputError::new(&path, e))?;
        }
        let path = out.join("trends.md");
        let text = format!(
            "# The paper's trends as P_pl falls\n\nNot read: the sweep was interrupted, {interrupted} \
             of its {} runs did not finish. `dem2d sweep --resume DIR` completes it and reads \
             them.\n",
            rows.len()
        );
        std::fs::write(&path, text).map_err(|e| OutputError::new(&path, e))?;
    } else if definition.key == "contact.p_pl" {
        if let Some(trends) = trends(&definition.values, rows) {
            let path = out.join("trends.json");
            let text = serde_json::to_string_pretty(&trends).expect("trends serialize");
            std::fs::write(&path, text + "\n").map_err(|e| OutputError::new(&path, e))?;
            let path = out.join("trends.md");
            std::fs::write(&path, markdown(&trends)).map_err(|e| OutputError::new(&path, e))?;
        }
    }
    Ok(())
}

/// Writes `sweep.csv` with `rows`, whole or not at all.
fn write_rows(definition: &Definition, rows: &[Row], out: &Path) -> Result<(), OutputError> {
    let path = out.join("sweep.csv");
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer
        .write_record(header(&definition.key))
        .map_err(csv_error(&path))?;
    for row in rows {
        writer
            .write_record(row.fields())
            .map_err(csv_error(&path))?;
    }
    let bytes = writer
        .into_inner()
        .map_err(|e| OutputError::new(&path, std::io::Error::other(e.to_string())))?;
    crate::output::folder::write_atomically(&path, bytes)
}

/// Mean and sample standard deviation (n − 1) of `samples`: no mean of none, and no spread of
/// fewer than two.
pub fn mean_and_std(samples: &[f64]) -> (Option<f64>, Option<f64>) {
    let n = samples.len() as f64;
    if samples.is_empty() {
        return (None, None);
    }
    let mean = samples.iter().sum::<f64>() / n;
    if samples.len() == 1 {
        return (Some(mean), None);
    }
    let squares: f64 = samples.iter().map(|x| (x - mean) * (x - mean)).sum();
    (Some(mean), Some((squares / (n - 1.0)).sqrt()))
}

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
    draw_figures(&definition, &rows, out)?;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_row_reads_back_from_its_fields_to_the_bits() {
        let count = figures().len();
        let rows = [
            Row {
                value: "1e9".into(),
                seed: 3,
                stop_reason: "completed".into(),
                measured: Some(Measured {
                    figures: (0..count).map(|k| 0.1 + k as f64 / 3.0).collect(),
                    wall_seconds: 1.0 / 7.0,
                    particle_steps_per_second: f64::INFINITY,
                }),
                folder: Some("p_pl=1e9-seed3".into()),
            },
            Row {
                value: "inf".into(),
                seed: 1,
                stop_reason: "error: no".into(),
                measured: None,
                folder: Some("p_pl=inf-seed1".into()),
            },
        ];
        for row in rows {
            let fields = row.fields();
            assert_eq!(fields.len(), header("contact.p_pl").len());
            let texts: Vec<&str> = fields.iter().map(String::as_str).collect();
            assert_eq!(Row::parse(&texts).unwrap(), row);
        }
        assert!(Row::parse(&["1e9", "1"]).is_err());
    }
}
