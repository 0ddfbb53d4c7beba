//! The observers of a run folder, and the folder as one composition of them:
//!
//! | observer | writes | when |
//! |---|---|---|
//! | [`SceneFile`] | `scene.toml`, the resolved scene | at the start |
//! | [`CsvRecorder`] | `timeseries.csv` | a row per recording interval, flushed |
//! | [`Progress`] | a progress bar on a terminal | every 64 steps |
//! | [`PairRecorder`] | `pairs.csv`, `pair-I-J.svg` for `record.pairs` | every step, figures at the end |
//! | [`ForceChains`] | `forces.svg` with `record.force_chains` | at the end |
//! | [`VtkFrames`] | `vtk/{elements,contacts,box}_NNNNN.vtp`, `run.pvd` with `record.vtk_interval` | every interval |
//! | [`Dumps`] | `dumps/{elements,contacts}_NNNNN.csv`, `dumps/index.csv` with `record.dump_interval` | every interval |
//! | [`SvgFigures`] | `deformation.svg`, `energies.svg` | at the end, stopped or not |
//! | [`SummaryFile`] | `summary.json` | at the end |
//! | [`PngCopies`] | `NAME.png` beside each `NAME.svg` with `record.png` | at the end |
//!
//! Beside them the loop writes `checkpoint.bin` ([`crate::run::checkpoint`]) at the end, on
//! interruption and every `run.checkpoint_interval`; [`resume_folder`] continues from it.
//!
//! With `record.pairs = "auto"` the scene runs once first, to find the pair (see
//! [`super::pair_history`]); the resolved `scene.toml` names it.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};

use super::chains::ForceChains;
use super::checkpoints::{self, CheckpointFile};
use super::dumps::{Csv, Dumps};
use super::folder;
use super::pair_history::{choose_pairs, PairRecorder};
use super::record::{read_rows, CsvRecorder, Row};
use super::vtk::{Vtk, VtkFrames};
use super::wave::Wave;
use crate::contact::laws::LawName;
use crate::engine::ledger::{columns, Extra};
use crate::engine::Core;
use crate::report::plots::{self, Series};
use crate::run::checkpoint::{decode, encode, Checkpoint};
use crate::run::interrupt::Cancel;
use crate::run::{run_from, Context, Observer, OutputError, RunError, Summary};
use crate::scene::{setting_key, InputError, PackingKind, PairSelection, Resolved, Scene};

/// Runs `resolved` into the run folder `out` (with a progress bar if `show_progress` and
/// stderr is a terminal), then tells `extra` observers too; the run stops early, interrupted,
/// when `cancel` is set. The folder is checked first and an earlier run's outputs in it are
/// replaced whole ([`folder`]).
pub fn run_folder(
    resolved: &Resolved,
    out: &Path,
    show_progress: bool,
    extra: &mut [&mut dyn Observer],
    cancel: &Cancel,
) -> Result<Summary, RunError> {
    folder::check(resolved, out)?;
    let _held = folder::lock(out, "--out")?;
    // Again, now that no other writer can change the folder.
    folder::check(resolved, out)?;
    let resolved = &choose_pairs(resolved)?;
    in_folder(resolved, out, show_progress, extra, None, cancel)
}

/// The keys `dem2d resume` may change.
pub const RESUME_KEYS: [&str; 3] = ["run.t_end", "run.checkpoint_interval", "run.threads"];

/// Continues the run in folder `dir` from its checkpoint (`checkpoint.bin`), with `overrides`
/// of [`RESUME_KEYS`] applied to its `scene.toml`: the rows and the summary come out as those
/// of the run that was never stopped (with Rapier's every-step pipeline, `neighbour_rebuilds`
/// aside: the rebuilt world's broad phase lists its candidates afresh). `cancel` interrupts it
/// as it does [`run_folder`].
pub fn resume_folder(
    dir: &Path,
    overrides: &[String],
    show_progress: bool,
    cancel: &Cancel,
) -> Result<Summary, RunError> {
    for setting in overrides {
        let key = setting_key(setting);
        if !RESUME_KEYS.contains(&key) {
            return Err(InputError::new(
                "--set",
                key,
                format!("a resumed run may change only {}", RESUME_KEYS.join(", ")),
            )
            .into());
        }
    }
    let _held = folder::lock_existing(dir)?;
    let (scene, path) = Scene::load(&dir.join("scene.toml").display().to_string(), overrides)?;
    // The folder's scene.toml is resolved already: the checkpoint is read against it, and gives
    // the packing.
    let from = checkpoints::read(&dir.join(checkpoints::FILE), &scene)?;
    let centres = from.run.initial_centres.clone();
    let radii = from.run.initial_radii.clone();
    let mut resolved = Resolved::with_centres(&scene, &path, centres, radii)?;
    // The centres are settled already; what the settle came to is the checkpoint's.
    resolved.settled.clone_from(&from.run.settled);
    in_folder(&resolved, dir, show_progress, &mut [], Some(from), cancel).map_err(|e| match e {
        // A file the checkpoint continues that is gone is the folder's fault, not the disk's.
        RunError::Output(e) if e.source.kind() == std::io::ErrorKind::NotFound => InputError::new(
            dir.display().to_string(),
            &e.path.display().to_string(),
            "is missing: the checkpoint continues it; rerun the scene",
        )
        .into(),
        e => e,
    })
}

/// The run folder's observers, then `extra`, on `resolved` from the start or from a checkpoint.
fn in_folder(
    resolved: &Resolved,
    out: &Path,
    show_progress: bool,
    extra: &mut [&mut dyn Observer],
    from: Option<Checkpoint>,
    cancel: &Cancel,
) -> Result<Summary, RunError> {
    let mut scene = SceneFile::new(out);
    let mut csv = CsvRecorder::new(out);
    let mut progress = Progress::new(show_progress);
    let mut figures = SvgFigures::new(out);
    let mut summary = SummaryFile::new(out);
    let mut chains = ForceChains::new(out);
    let listed = match &resolved.scene.record.pairs {
        PairSelection::Listed(pairs) => pairs.clone(),
        PairSelection::Auto => Vec::new(),
    };
    let record = &resolved.scene.record;
    let every = (record.pair_interval / resolved.dt).round() as u64;
    let mut pairs = PairRecorder::new(out, &listed, every, record.pair_figures);
    let mut observers: Vec<&mut dyn Observer> =
        vec![&mut scene, &mut csv, &mut progress, &mut pairs];
    if resolved.scene.record.force_chains {
        observers.push(&mut chains);
    }
    let record = &resolved.scene.record;
    let vtk_format = Vtk {
        width: resolved.scene.packing.width,
        format: record.vtk_format,
    };
    let mut vtk = VtkFrames::new(out, "vtk", record.vtk_interval, resolved.dt, vtk_format);
    let mut dumps = Dumps::new(out, "dumps", record.dump_interval, resolved.dt, Csv);
    if record.dump_interval > 0.0 {
        observers.push(&mut dumps);
    }
    if resolved.scene.record.vtk_interval > 0.0 {
        observers.push(&mut vtk);
    }
    observers.extend([&mut figures as &mut dyn Observer, &mut summary]);
    let mut png = PngCopies::new(out);
    if resolved.scene.record.png {
        observers.push(&mut png);
    }
    let mut wave = Wave::new(out);
    if resolved.scene.packing.kind == PackingKind::Column {
        observers.push(&mut wave);
    }
    let mut report = ReportPage::new(out);
    if resolved.scene.record.report {
        observers.push(&mut report);
    }
    observers.extend(extra.iter_mut().map(|o| &mut **o as &mut dyn Observer));
    let mut checkpoints = CheckpointFile::new(out, resolved.checkpoint_every());
    run_from(
        resolved,
        &mut observers,
        Some(&mut checkpoints),
        from,
        cancel,
    )
}

/// Writes the resolved scene to `scene.toml`, creating the folder.
pub struct SceneFile {
    dir: PathBuf,
}

impl SceneFile {
    /// The scene file of folder `dir`.
    pub fn new(dir: &Path) -> Self {
        SceneFile {
            dir: dir.to_path_buf(),
        }
    }
}

impl Observer for SceneFile {
    fn start(&mut self, run: &Context) -> Result<(), OutputError> {
        folder::prepare(&self.dir)?;
        self.resume(run, &[])
    }

    /// The scene as resumed: its `run.t_end` may have changed.
    fn resume(&mut self, run: &Context, _saved: &[u8]) -> Result<(), OutputError> {
        folder::write_atomically(&self.dir.join("scene.toml"), run.resolved.scene.to_toml())
    }
}

/// Writes `summary.json`.
pub struct SummaryFile {
    path: PathBuf,
}

impl SummaryFile {
    /// The summary of folder `dir`.
    pub fn new(dir: &Path) -> Self {
        SummaryFile {
            path: dir.join("summary.json"),
        }
    }
}

/// A resumed run keeps the summary of its last stop until it ends and replaces it whole: a
/// resume that fails (a full disk) leaves the summary it found.
impl Observer for SummaryFile {
    fn finish(&mut self, _run: &Context, summary: &Summary) -> Result<(), OutputError> {
        let text = serde_json::to_string_pretty(summary).expect("a summary serializes");
        folder::write_atomically(&self.path, &(text + "\n"))
    }
}

/// A progress bar on stderr, when it is a terminal.
pub struct Progress {
    wanted: bool,
    bar: ProgressBar,
}

impl Progress {
    /// A bar, shown only if `wanted` and stderr is a terminal.
    pub fn new(wanted: bool) -> Self {
        Progress {
            wanted,
            bar: ProgressBar::hidden(),
        }
    }
}

impl Observer for Progress {
    fn start(&mut self, run: &Context) -> Result<(), OutputError> {
        if self.wanted && std::io::stderr().is_terminal() {
            self.bar = ProgressBar::new(run.total_steps).with_style(
                ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} steps, {elapsed} elapsed, {eta} left",
                )
                .expect("a valid template"),
            );
        }
        Ok(())
    }

    fn resume(&mut self, run: &Context, _saved: &[u8]) -> Result<(), OutputError> {
        self.start(run)?;
        self.bar.set_position(run.from_step);
        Ok(())
    }

    fn step(&mut self, core: &Core) -> Result<(), OutputError> {
        if core.steps().is_multiple_of(64) {
            self.bar.set_position(core.steps());
        }
        Ok(())
    }

    fn finish(&mut self, _run: &Context, _summary: &Summary) -> Result<(), OutputError> {
        self.bar.finish_and_clear();
        Ok(())
    }
}

/// Renders the folder's SVG figures to PNG ([`crate::report::png`]) once they are all drawn.
pub struct PngCopies {
    dir: PathBuf,
}

impl PngCopies {
    /// The PNG copies of folder `dir`'s figures.
    pub fn new(dir: &Path) -> Self {
        PngCopies {
            dir: dir.to_path_buf(),
        }
    }
}

impl Observer for PngCopies {
    fn finish(&mut self, _run: &Context, _summary: &Summary) -> Result<(), OutputError> {
        crate::report::png::render_folder(&self.dir)
            .map(drop)
            .map_err(|e| OutputError::new(Path::new(&e.path), std::io::Error::other(e.message)))
    }
}

/// Writes `report.html` ([`crate::report::page`]) once the summary and figures are written.
pub struct ReportPage {
    dir: PathBuf,
}

impl ReportPage {
    /// The report of folder `dir`.
    pub fn new(dir: &Path) -> Self {
        ReportPage {
            dir: dir.to_path_buf(),
        }
    }
}

impl Observer for ReportPage {
    fn finish(&mut self, _run: &Context, _summary: &Summary) -> Result<(), OutputError> {
        crate::report::page::write_output(&self.dir).map(drop)
    }
}

/// Draws `deformation.svg` (the paper's Fig. 1) and `energies.svg` (Fig. 2) from the rows.
pub struct SvgFigures {
    dir: PathBuf,
    rows: Vec<Row>,
}

impl SvgFigures {
    /// The figures of folder `dir`.
    pub fn new(dir: &Path) -> Self {
        SvgFigures {
            dir: dir.to_path_buf(),
            rows: Vec::new(),
        }
    }
}

/// Colours of the energy plot, by ledger column.
const ENERGY_COLOURS: [(&str, [u8; 3]); 10] = [
    ("W_ext", [190, 190, 190]),
    ("E_total", [0, 0, 0]),
    ("E_k", [31, 119, 180]),
    ("E_r", [255, 127, 14]),
    ("E_p", [44, 160, 44]),
    ("E_pl", [214, 39, 40]),
    ("E_d", [148, 103, 189]),
    ("E_visc", [23, 190, 207]),
    ("E_pis", [140, 86, 75]),
    ("E_g", [188, 189, 34]),
];

/// The points of a ledger column by its name, if the run has it.
pub type ColumnPoints<'a> = dyn Fn(&str) -> Option<Vec<(f64, f64)>> + 'a;

/// The lines of an energy plot against time (ms), W_ext first and wide, E total over it (where
/// the balance holds only E total shows), then every other column; `points` gives a column's
/// points by its name, `None` for a column the run does not have (`E_visc` under a law without
/// a dashpot).
pub fn energy_lines(points: &ColumnPoints) -> Vec<Series> {
    ENERGY_COLOURS
        .iter()
        .enumerate()
        .filter_map(|(k, &(name, colour))| {
            let column = columns(Extra::ALL)
                .into_iter()
                .find(|c| c.name == name)
                .expect("a ledger column");
            Some(Series {
                label: format!("{} {}", column.name, column.meaning),
                colour,
                width: if k == 0 { 6 } else { 2 },
                points: points(name)?,
            })
        })
        .collect()
}

impl Observer for SvgFigures {
    fn row(&mut self, row: &Row, _core: &Core) -> Result<(), OutputError> {
        self.rows.push(*row);
        Ok(())
    }

    fn save(&mut self) -> Result<Vec<u8>, OutputError> {
        Ok(encode(&(self.rows.len() as u64)))
    }

    /// Reads the rows back from the folder's `timeseries.csv`.
    fn resume(&mut self, _run: &Context, saved: &[u8]) -> Result<(), OutputError> {
        let path = self.dir.join("timeseries.csv");
        let count: u64 = decode(saved, &path)?;
        self.rows = read_rows(&path, count as usize)?;
        Ok(())
    }

    fn finish(&mut self, run: &Context, summary: &Summary) -> Result<(), OutputError> {
        let scene = &run.resolved.scene;
        // The paper's law is named by its P_pl; another law by its name.
        let name = run.resolved.law().name();
        let law = if name == LawName::DanylenkoMykulyak.name() {
            format!("P_pl = {:e} Pa", scene.contact.p_pl)
        } else {
            format!("law {name}")
        };
        let title = format!(
            "{}: {} elements, E = {:e} Pa, {law}, {} engine",
            scene.label(),
            summary.elements,
            scene.material.youngs_modulus,
            summary.engine
        );
        let rows = &self.rows;
        let mpa = |f: fn(&Row) -> (f64, f64)| {
            rows.iter()
                .map(|r| {
                    let (strain, pressure) = f(r);
                    (strain, pressure * 1e-6)
                })
                .collect()
        };
        let deformation = [
            Series {
                label: "P: elements on the piston".into(),
                colour: [174, 199, 232],
                width: 1,
                points: mpa(|r| (r.strain, r.pressure)),
            },
            Series {
                label: "P averaged over run.pressure_window".into(),
                colour: [31, 119, 180],
                width: 3,
                points: mpa(|r| (r.strain_avg, r.pressure_avg)),
            },
            Series {
                label: "applied f(t)/(W·2r)".into(),
                colour: [214, 39, 40],
                width: 2,
                points: mpa(|r| (r.strain, r.applied_pressure)),
            },
        ];
        let extra = rows
            .first()
            .map(|r| Extra::of(&r.ledger))
            .unwrap_or_default();
        let energies = energy_lines(&|name| {
            let column = columns(extra).into_iter().find(|c| c.name == name)?;
            Some(
                rows.iter()
                    .map(|r| (r.t * 1e3, (column.value)(&r.ledger)))
                    .collect(),
            )
        });
        let figures = [
            (
                "deformation.svg",
                "strain ε",
                "pressure (MPa)",
                &deformation[..],
            ),
            ("energies.svg", "time (ms)", "energy (J)", &energies[..]),
        ];
        for (file, x_label, y_label, series) in figures {
            let path = self.dir.join(file);
            plots::line_chart(&path, &title, x_label, y_label, series, &[])
                .map_err(|e| OutputError::new(&path, std::io::Error::other(e.message)))?;
        }
        Ok(())
    }
}
