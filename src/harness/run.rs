//! `dem2d run`: the piston experiment end to end (MODEL §5–7).
//!
//! The scene is resolved (packing generated and checked, every `auto` replaced by its value),
//! the run folder receives `scene.toml` first — rerunning it reproduces the run — then the
//! engine is stepped to `t_end` with the piston driven by eq. (10). Every step updates the
//! figures of P(ε); every recording interval appends a row to `timeseries.csv`. The run stops
//! early, with its reason in `summary.json` and every row so far intact, when the engine faults
//! (a non-finite state, an overlap past `run.max_approach_over_r`) or the energy error exceeds
//! `run.max_energy_error` (checked from 5 % of t_max on, once the drive has done work).
//! At the end, stopped or not, it draws `deformation.svg` and `energies.svg` from the rows and
//! writes `summary.json`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;

use super::figures::Figures;
use super::ledger::Ledger;
use super::piston::{pressure, strain, Drive};
use super::record::{Recorder, Row};
use super::timestep;
use crate::engine::{build, Boundaries, Engine, EngineKind, Placement};
use crate::report::plots;
use crate::scene::packing::{generate, top_of};
use crate::scene::{InputError, Scene, Setting};

type PlotFn = fn(&[Row], &Path, &str) -> Result<(), plots::PlotError>;

/// A scene made ready to run: its packing and all values resolved.
pub struct Prepared {
    /// The scene with every `auto` replaced by the value used.
    pub scene: Scene,
    /// Initial centres (m).
    pub centres: Vec<[f64; 2]>,
    /// The scene's file, for messages.
    pub origin: String,
}

/// Generates the packing and resolves the automatic values; checks the time step.
/// `scene_file` names the scene in errors and resolves a relative packing file.
pub fn prepare(scene: &Scene, scene_file: &Path) -> Result<Prepared, InputError> {
    let centres = generate(scene, scene_file)?;
    let origin = scene_file.display().to_string();
    let mut scene = scene.clone();
    if let Some(file) = &scene.packing.file {
        // The resolved scene lives in the run folder: its packing file must not move with it.
        let dir = scene_file.parent().unwrap_or(Path::new("."));
        let absolute = std::path::absolute(dir.join(file)).unwrap_or_else(|_| dir.join(file));
        scene.packing.file = Some(absolute);
    }
    let (law, inertia) = (scene.contact_law(), scene.inertia());
    if scene.piston.mass == Setting::Auto {
        let per_row = (scene.packing.width / (2.0 * law.radius)).floor().max(1.0);
        scene.piston.mass = Setting::Value(per_row * inertia.mass);
    }
    let load = scene.piston.f0;
    let piston = timestep::Piston {
        mass: scene.piston.mass.or(f64::NAN),
        contacts: (scene.packing.width / (2.0 * law.radius)).floor().max(1.0),
    };
    let limit =
        timestep::stability_limit(&law, &inertia, load).min(piston.stability_limit(&law, load));
    match scene.run.dt {
        Setting::Auto => {
            let dt = timestep::automatic(limit, scene.run.t_end);
            scene.run.dt = Setting::Value(dt);
        }
        Setting::Value(dt) if dt > limit => {
            return Err(InputError::new(
                origin,
                "run.dt",
                format!(
                    "{dt:e} s is above the stability estimate {limit:e} s of velocity Verlet for \
                     this scene (2/ω_max at contact force f0 = {load} N); use at most that, or \
                     \"auto\""
                ),
            ));
        }
        Setting::Value(_) => {}
    }
    if scene.run.record_interval == Setting::Auto {
        scene.run.record_interval = Setting::Value(scene.run.t_end / 1000.0);
    }
    Ok(Prepared {
        scene,
        centres,
        origin,
    })
}

/// What a run reports in `summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// Engine used.
    pub engine: EngineKind,
    /// Number of elements.
    pub elements: usize,
    /// Steps taken.
    pub steps: u64,
    /// Time step (s).
    pub dt: f64,
    /// Simulated time reached (s).
    pub time: f64,
    /// Wall-clock time of the stepping (s); machine-dependent.
    pub wall_seconds: f64,
    /// elements × steps / wall_seconds; machine-dependent.
    pub particle_steps_per_second: f64,
    /// Figures of P(ε).
    #[serde(flatten)]
    pub figures: Figures,
    /// `residual_strain` (see [`Figures::residual_strain`]).
    pub residual_strain: f64,
    /// The ledger at the end.
    #[serde(rename = "energies")]
    pub ledger: Ledger,
    /// `E_total` at the end (J).
    #[serde(rename = "E_total")]
    pub total: f64,
    /// Largest |W_ext − E_total + E_0| over the recorded rows divided by the largest W_ext of
    /// the run.
    pub max_energy_error: f64,
    /// Pairs that ever touched.
    pub touched_pairs: usize,
    /// Pairs that ever went past δ_pl.
    pub plastic_pairs: usize,
    /// plastic_pairs / touched_pairs (0 when none touched).
    pub plastic_pair_fraction: f64,
    /// Largest δ/r of any pair.
    pub max_approach_over_r: f64,
    /// Yield force F_pl = (2π r P_pl)³/C² (N), for comparison with f0 (MODEL §8).
    pub yield_force: f64,
    /// Reference: neighbour-list builds; Rapier: times the element pair list changed; the
    /// first list included in both.
    pub neighbour_rebuilds: u64,
    /// Wall-clock seconds inside Rapier's own `step()` (Rapier engine only).
    pub rapier_step_seconds: Option<f64>,
    /// "completed", or why the run stopped.
    pub stop_reason: String,
}

impl Summary {
    /// True when the run reached `t_end`.
    pub fn completed(&self) -> bool {
        self.stop_reason == "completed"
    }
}

/// A run could not start or could not write its files.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// Bad input.
    #[error(transparent)]
    Input(#[from] InputError),
    /// An output file could not be written.
    #[error("cannot write {path}: {source}")]
    Output {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

fn output(path: &Path) -> impl FnOnce(std::io::Error) -> RunError + '_ {
    move |source| RunError::Output {
        path: path.to_path_buf(),
        source,
    }
}

/// Runs the prepared scene into `out`; the summary says whether it completed.
pub fn run(prepared: &Prepared, out: &Path, show_progress: bool) -> Result<Summary, RunError> {
    run_with_snapshots(prepared, out, show_progress, &[]).map(|(summary, _)| summary)
}

/// Every element's centre (m) at one moment.
pub type Snapshot = Vec<[f64; 2]>;

/// [`run`], also returning every element's position after each step count in `snapshot_steps`
/// (ascending; those the run does not reach are left out).
pub fn run_with_snapshots(
    prepared: &Prepared,
    out: &Path,
    show_progress: bool,
    snapshot_steps: &[u64],
) -> Result<(Summary, Vec<Snapshot>), RunError> {
    let scene = &prepared.scene;
    std::fs::create_dir_all(out).map_err(output(out))?;
    let scene_path = out.join("scene.toml");
    std::fs::write(&scene_path, scene.to_toml()).map_err(output(&scene_path))?;

    let (law, inertia) = (scene.contact_law(), scene.inertia());
    let dt = scene.run.dt.or(f64::NAN);
    let width = scene.packing.width;
    let initial_piston_y = top_of(&prepared.centres) + law.radius;
    let drive = Drive {
        amplitude: scene.piston.f0,
        duration: scene.piston.t_max,
    };
    let placements: Vec<Placement> = prepared
        .centres
        .iter()
        .map(|&position| Placement {
            position,
            velocity: [0.0, 0.0],
            spin: 0.0,
        })
        .collect();
    let settings = scene.engine_settings(dt);
    let boundaries = Boundaries {
        width,
        piston_y: initial_piston_y,
        piston_mass: scene.piston.mass.or(f64::NAN),
        drive,
    };
    let timeseries = out.join("timeseries.csv");
    let mut recorder = Recorder::create(&timeseries).map_err(output(&timeseries))?;

    let total_steps = (scene.run.t_end / dt).round() as u64;
    let record_every = ((scene.run.record_interval.or(dt) / dt).round() as u64).max(1);
    let progress = if show_progress && std::io::stderr().is_terminal() {
        ProgressBar::new(total_steps).with_style(
            ProgressStyle::with_template(
                "{bar:40} {pos}/{len} steps, {elapsed} elapsed, {eta} left",
            )
            .expect("a valid template"),
        )
    } else {
        ProgressBar::hidden()
    };

    let started = Instant::now();
    let mut figures = Figures::default();
    let mut max_imbalance = 0.0f64;
    let mut max_work = 0.0f64;
    let mut stop_reason = String::from("completed");
    let mut snapshots = Vec::new();
    let mut rows = Vec::new();
    let engine = build(
        scene.run.engine,
        law,
        inertia,
        settings,
        &placements,
        Some(boundaries),
    );
    let mut engine = match engine {
        Ok(engine) => engine,
        Err(fault) => {
            return Err(InputError::new(
                prepared.origin.as_str(),
                "packing",
                format!("the initial state is unusable: {fault}"),
            )
            .into())
        }
    };
    let initial_energy = engine.core().ledger().total();
    // A row of the time series and the energy not accounted for, E_0 + W_ext − E_total.
    let row = |engine: &dyn Engine, max_work: f64| -> (Row, f64) {
        let (contacts, plastic_contacts) = engine.core().contacts();
        let engine = engine.core();
        let ledger = engine.ledger();
        let (piston_y, piston_velocity) = engine.piston();
        let time = engine.time();
        let total = ledger.total();
        let imbalance = ledger.imbalance(initial_energy);
        let row = Row {
            t: time,
            strain: strain(initial_piston_y, piston_y),
            pressure: pressure(engine.piston_reaction(), width, law.radius),
            applied_pressure: pressure(drive.force(time), width, law.radius),
            piston_y,
            piston_velocity,
            kinetic: ledger.kinetic,
            rotational: ledger.rotational,
            potential: ledger.potential,
            plastic: ledger.plastic,
            friction: ledger.friction,
            piston: ledger.piston,
            total,
            external_work: ledger.external_work,
            energy_error: if max_work > 0.0 {
                imbalance / max_work
            } else {
                0.0
            },
            contacts,
            plastic_contacts,
            max_approach_over_r: engine.max_approach() / law.radius,
        };
        (row, imbalance)
    };
    let (first, _) = row(engine.as_ref(), max_work);
    recorder.write(&first).map_err(output(&timeseries))?;
    rows.push(first);
    while engine.core().steps() < total_steps {
        if let Err(fault) = engine.step() {
            stop_reason = format!("unstable: {fault}");
            break;
        }
        let core = engine.core();
        let (piston_y, _) = core.piston();
        let time = core.time();
        let steps = core.steps();
        if snapshot_steps.contains(&steps) {
            snapshots.push((0..core.len()).map(|k| core.position(k)).collect());
        }
        figures.observe(
            time,
            strain(initial_piston_y, piston_y),
            pressure(core.piston_reaction(), width, law.radius),
        );
        if steps % record_every == 0 || steps == total_steps {
            max_work = max_work.max(core.external_work);
            let (row, imbalance) = row(engine.as_ref(), max_work);
            recorder.write(&row).map_err(output(&timeseries))?;
            rows.push(row);
            max_imbalance = max_imbalance.max(imbalance.abs());
            // Written so that a NaN energy stops the run too.
            let balanced = row.energy_error.abs() <= scene.run.max_energy_error;
            if !row.total.is_finite()
                || (time >= 0.05 * drive.duration && max_work > 0.0 && !balanced)
            {
                stop_reason = format!(
                    "unstable: energy error {:.3e} exceeds run.max_energy_error = {} at t = {time:e} s",
                    row.energy_error, scene.run.max_energy_error
                );
                break;
            }
        }
        if steps % 64 == 0 {
            progress.set_position(steps);
        }
    }
    progress.finish_and_clear();
    let wall_seconds = started.elapsed().as_secs_f64();

    let rebuilds = engine.neighbour_rebuilds();
    let rapier_step_seconds = engine.backend_seconds();
    let engine = engine.core();
    let ledger = engine.ledger();
    let (touched, yielded) = engine.pair_counts();
    let summary = Summary {
        engine: scene.run.engine,
        elements: engine.len(),
        steps: engine.steps(),
        dt,
        time: engine.time(),
        wall_seconds,
        particle_steps_per_second: engine.len() as f64 * engine.steps() as f64 / wall_seconds,
        figures,
        residual_strain: figures.residual_strain(),
        ledger,
        total: ledger.total(),
        max_energy_error: if max_work > 0.0 {
            max_imbalance / max_work
        } else {
            0.0
        },
        touched_pairs: touched,
        plastic_pairs: yielded,
        plastic_pair_fraction: if touched > 0 {
            yielded as f64 / touched as f64
        } else {
            0.0
        },
        max_approach_over_r: engine.max_approach() / law.radius,
        yield_force: law.yield_force(),
        neighbour_rebuilds: rebuilds,
        rapier_step_seconds,
        stop_reason,
    };
    let title = format!(
        "{} elements, E = {:e} Pa, P_pl = {:e} Pa, {} engine",
        engine.len(),
        scene.material.youngs_modulus,
        scene.contact.p_pl,
        serde_json::to_value(scene.run.engine)
            .ok()
            .and_then(|v| v.as_str().map(String::from))
            .unwrap_or_default()
    );
    for (file, draw) in [
        ("deformation.svg", plots::deformation_diagram as PlotFn),
        ("energies.svg", plots::energies),
    ] {
        let path = out.join(file);
        draw(&rows, &path, &title).map_err(|e| RunError::Output {
            path: path.clone(),
            source: std::io::Error::other(e.message),
        })?;
    }
    let summary_path = out.join("summary.json");
    let text = serde_json::to_string_pretty(&summary).expect("a summary serializes");
    std::fs::write(&summary_path, text + "\n").map_err(output(&summary_path))?;
    Ok((summary, snapshots))
}
