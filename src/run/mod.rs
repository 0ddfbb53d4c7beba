//! The piston experiment as a library, the run loop (docs/model.md §5–7, docs/design.md §1),
//! with what the loop itself needs: the drive of eq. (10) ([`drive`]), the trailing means
//! ([`average`]), the figures of P(ε) ([`figures`]), checkpoints ([`checkpoint`]) and
//! interruption ([`interrupt`]). The loop itself is [`steps::step_loop`], which the piston
//! experiment here and the binary collision ([`crate::studies::collide`]) both run. The run
//! folder's files are [`crate::output`]; the studies built on runs, [`crate::studies`].
//!
//! [`run`] steps the engine a [`Resolved`] scene names to `t_end`, the piston driven by eq. (10),
//! and returns the [`Summary`]. It writes nothing itself: every output is an [`Observer`], told
//! when the run starts, after every step, at every recorded row and when it ends. `dem2d run`
//! hands it the observers of a run folder ([`crate::output::observers::run_folder`]); a sweep or a
//! script may hand it none.
//!
//! Every step updates the figures of P(ε); every recording interval makes a [`Row`]. The run
//! stops early, with its [`StopReason`] in the summary, when the engine faults (a non-finite
//! state, an overlap past `run.max_approach_over_r`, a step too long for Rapier's candidates) or
//! the energy error exceeds `run.max_energy_error` (checked from 5 % of t_max on, once the drive
//! has done work, at every row and, between sparse rows, every [`ENERGY_CHECK_STEPS`] steps).
//! The observers are told of the end either way.
//!
//! ```
//! use dem2d::run::run;
//! use dem2d::scene::{Resolved, Scene};
//!
//! let scene = Scene::from_toml(
//!     r#"
//!     version = 1
//!     [material]
//!     youngs_modulus = 2.0e11
//!     [contact]
//!     p_pl = 1.0e9
//!     [packing]
//!     count = 60
//!     width = 0.2
//!     [run]
//!     engine = "reference"
//!     t_end = 2.0e-5
//!     "#,
//!     "in memory",
//!     &[],
//! )?;
//! let resolved = Resolved::new(&scene, "in-memory.toml".as_ref())?;
//! let summary = run(&resolved, &mut [])?;
//! assert!(summary.stop_reason.completed());
//! assert_eq!(summary.elements, 60);
//! assert!(summary.max_energy_error < 1e-3);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod average;
pub mod checkpoint;
pub mod drive;
pub mod figures;
pub mod interrupt;
pub mod row;
pub mod steps;

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use self::average::TrailingMean;
use self::checkpoint::{Checkpoint, RunState};
use self::drive::{pressure, strain, Drive, Press};
use self::figures::Figures;
use self::interrupt::Cancel;
use self::row::Row;
use self::steps::{step_loop, Experiment};
use crate::engine::ledger::Ledger;
use crate::engine::phases::Phases;
use crate::engine::{build, short, Boundaries, Core, Engine, EngineKind, Fault, PistonDrive};
use crate::scene::{DriveKind, InputError, Resolved};

/// What an observer learns when a run starts and ends.
pub struct Context<'a> {
    /// The scene being run.
    pub resolved: &'a Resolved,
    /// Steps to `t_end`.
    pub total_steps: u64,
    /// The step the run starts from: 0, or that of the checkpoint it resumes.
    pub from_step: u64,
}

/// Something that watches a run: a file it writes, a progress bar, a recorder in memory.
/// Every method has a default that does nothing.
pub trait Observer {
    /// Before the first step, once the engine is built.
    fn start(&mut self, _run: &Context) -> Result<(), OutputError> {
        Ok(())
    }
    /// After every step.
    fn step(&mut self, _core: &Core) -> Result<(), OutputError> {
        Ok(())
    }
    /// At every recorded row, the initial state's first, with the state it was read from.
    fn row(&mut self, _row: &Row, _core: &Core) -> Result<(), OutputError> {
        Ok(())
    }
    /// After every row has been told to every observer: why this observer asks the run to
    /// stop there, if it does (a target reached, a user's callback said so). The run then ends
    /// as [`StopReason::Requested`], its files finished as for any other end.
    fn stop(&mut self) -> Option<String> {
        None
    }
    /// When the run ends, completed or stopped.
    fn finish(&mut self, _run: &Context, _summary: &Summary) -> Result<(), OutputError> {
        Ok(())
    }
    /// At a checkpoint: what the observer needs to carry on (the length of a file it appends
    /// to, what it keeps in memory), in [`checkpoint::encode`]'s encoding, its files flushed.
    fn save(&mut self) -> Result<Vec<u8>, OutputError> {
        Ok(Vec::new())
    }
    /// Instead of `start` when the run resumes from a checkpoint: takes back what `save` gave
    /// and drops whatever the observer wrote after it.
    fn resume(&mut self, _run: &Context, _saved: &[u8]) -> Result<(), OutputError> {
        Ok(())
    }
}

/// An output that could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct OutputError {
    /// The file.
    pub path: PathBuf,
    /// Why.
    pub source: std::io::Error,
}

impl OutputError {
    /// The failure `source` to write `path`.
    pub fn new(path: &Path, source: std::io::Error) -> Self {
        OutputError {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// A run could not start or could not write its outputs.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// Bad input.
    #[error(transparent)]
    Input(#[from] InputError),
    /// An output could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// Why a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum StopReason {
    /// It reached `t_end`.
    Completed,
    /// The engine could not go on.
    Fault(Fault),
    /// SIGINT or SIGTERM asked the run to stop ([`self::interrupt`]).
    Interrupted,
    /// An observer asked the run to stop ([`Observer::stop`]), for this reason.
    Requested(String),
    /// An instability as `summary.json` records it, read back ([`Summary::read`]): the sentence
    /// after `unstable: `.
    Unstable(String),
    /// The energy balance failed past `run.max_energy_error`.
    EnergyError {
        /// `energy_error` of the row or the check that failed.
        error: f64,
        /// `run.max_energy_error`.
        limit: f64,
        /// Simulated time (s).
        time: f64,
    },
}

impl StopReason {
    /// True when the run reached `t_end`.
    pub fn completed(&self) -> bool {
        *self == StopReason::Completed
    }
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StopReason::Completed => f.write_str("completed"),
            StopReason::Interrupted => f.write_str("interrupted"),
            StopReason::Requested(why) => write!(f, "stopped: {why}"),
            StopReason::Fault(fault) => write!(f, "unstable: {fault}"),
            StopReason::Unstable(sentence) => write!(f, "unstable: {sentence}"),
            StopReason::EnergyError { error, limit, time } => write!(
                f,
                "unstable: energy error {error:.3e} exceeds run.max_energy_error = {} at t = {} s",
                short(*limit),
                short(*time)
            ),
        }
    }
}

impl Serialize for StopReason {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for StopReason {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let sentence = String::deserialize(deserializer)?;
        match sentence.as_str() {
            "completed" => Ok(StopReason::Completed),
            "interrupted" => Ok(StopReason::Interrupted),
            other => match (
                other.strip_prefix("unstable: "),
                other.strip_prefix("stopped: "),
            ) {
                (Some(why), _) => Ok(StopReason::Unstable(why.to_string())),
                (_, Some(why)) => Ok(StopReason::Requested(why.to_string())),
                _ => Err(serde::de::Error::custom(format!(
                    "not a stop reason: {other:?} (completed, interrupted, stopped: …, or \
                     unstable: …)"
                ))),
            },
        }
    }
}

/// The program's version.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The git commit the program was built from, with `-dirty` when its work tree differed;
/// `None` when it was built from a packaged source or without git (`build.rs`).
pub const COMMIT: Option<&str> = option_env!("DEM2D_COMMIT");

/// What a run reports (`summary.json`); read back by [`Summary::read`].
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Summary {
    /// The program's version ([`VERSION`]).
    #[serde(default)]
    pub version: String,
    /// The git commit it was built from ([`COMMIT`]); `null` when unknown.
    #[serde(default)]
    pub commit: Option<String>,
    /// The resolved scene's digest ([`crate::scene::Scene::hash`]), the same for every run of
    /// the same experiment.
    #[serde(default)]
    pub scene_hash: String,
    /// Engine used.
    pub engine: EngineKind,
    /// Number of elements.
    pub elements: usize,
    /// Steps taken.
    pub steps: u64,
    /// Time step (s).
    pub dt: f64,
    /// Why the time step is what it is (`run.dt`, or `run.accuracy` under the estimate).
    pub dt_reason: String,
    /// Simulated time reached (s).
    pub time: f64,
    /// Wall-clock time of the stepping (s); machine-dependent.
    pub wall_seconds: f64,
    /// elements × steps / wall_seconds; machine-dependent.
    pub particle_steps_per_second: f64,
    /// Figures of P(ε), of the raw pressure.
    #[serde(flatten)]
    pub figures: Figures,
    /// Largest averaged pressure (`pressure_avg`, Pa).
    pub peak_pressure_avg: f64,
    /// `strain_avg` at that moment.
    pub strain_at_peak_avg: f64,
    /// `strain_avg` where the averaged pressure first returns to 0 after its peak (the piston
    /// off the packing for a whole window), else at the end (see [`Figures::residual_strain`]).
    pub residual_strain: f64,
    /// The massif's own strain at the end, of its top layer (the elements within 2r of the
    /// highest at t = 0): `(h(0) − h)/h(0)`, h the layer's mean height; the strain at rest when
    /// `at_rest`.
    #[serde(default)]
    pub rest_strain: f64,
    /// The elements' kinetic energy E_k + E_r at the end over the largest W_ext.
    #[serde(default)]
    pub rest_kinetic_fraction: f64,
    /// Whether that is below `run.rest_energy`: the medium at rest.
    #[serde(default)]
    pub at_rest: bool,
    /// The ledger at the end, under the names of [`crate::engine::ledger::COLUMNS`].
    #[serde(rename = "energies")]
    pub ledger: Ledger,
    /// `E_total` at the end (J).
    #[serde(rename = "E_total")]
    pub total: f64,
    /// Largest |W_ext − E_total + E_0| over the recorded rows and the checks between them
    /// (every [`ENERGY_CHECK_STEPS`] steps) divided by the largest W_ext of the run.
    pub max_energy_error: f64,
    /// Pairs that ever touched (F_n > 0).
    pub touched_pairs: usize,
    /// Pairs that ever carried a real load (F_n > 10⁻⁶·f0).
    pub loaded_pairs: usize,
    /// Pairs that ever went past δ_pl.
    pub plastic_pairs: usize,
    /// plastic_pairs / loaded_pairs (0 when none was loaded).
    pub plastic_pair_fraction: f64,
    /// Where the pairs first yielded: of the plastic pairs, how many first yielded in each tenth
    /// of the massif's initial height, from the piston down (depth (y_p(0) − y)/y_p(0) in
    /// [0, 0.1), [0.1, 0.2), …, [0.9, 1]).
    pub yield_depths: [usize; 10],
    /// Largest δ/r of any pair.
    pub max_approach_over_r: f64,
    /// Yield force F_pl = (2π r P_pl)³/C² (N), for comparison with f0 (docs/model.md §8);
    /// `"inf"` for the elastic law.
    #[serde(
        serialize_with = "number_or_inf",
        deserialize_with = "read_number_or_inf"
    )]
    pub yield_force: f64,
    /// Reference: neighbour-list builds; Rapier: times the element pair list changed; the
    /// first list included in both.
    pub neighbour_rebuilds: u64,
    /// Wall-clock seconds inside Rapier's own `step()` (Rapier engine only).
    pub rapier_step_seconds: Option<f64>,
    /// Wall-clock seconds of each phase of the steps; machine-dependent.
    pub phase_seconds: Phases,
    /// Why the run ended.
    pub stop_reason: StopReason,
    /// What the run did not keep of its scene's promises (`run.accuracy = "fast"` past its
    /// energy error); left out of `summary.json` when there is none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
    /// The sizes of a polydisperse packing; left out for a packing of one size.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub packing: Option<PackingSizes>,
    /// What the settling phase came to (`[settle]`); left out without one, and in a resumed
    /// run, whose packing the checkpoint gives settled.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settle: Option<crate::scene::settle::Settled>,
}

/// The sizes of a polydisperse packing and how densely it starts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PackingSizes {
    /// The smallest radius (m).
    pub radius_min: f64,
    /// The mean radius (m).
    pub radius_mean: f64,
    /// The largest radius (m).
    pub radius_max: f64,
    /// The initial area fraction of the bulk ([`crate::scene::packing::bulk_fraction`]).
    pub bulk_fraction: f64,
}

impl Summary {
    /// The summary a run wrote to `path` (`summary.json`), every number to its bits.
    pub fn read(path: &Path) -> Result<Summary, InputError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| InputError::new(origin.as_str(), "summary.json", e))?;
        serde_json::from_str(&text)
            .map_err(|e| InputError::new(origin.as_str(), "summary.json", e.to_string()))
    }
}

/// A finite number as itself, an infinite one as the string `"inf"` (JSON has no infinity).
fn number_or_inf<S: Serializer>(value: &f64, serializer: S) -> Result<S::Ok, S::Error> {
    if value.is_finite() {
        serializer.serialize_f64(*value)
    } else {
        serializer.serialize_str(if *value > 0.0 { "inf" } else { "-inf" })
    }
}

/// [`number_or_inf`] read back.
fn read_number_or_inf<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum NumberOrInf {
        Number(f64),
        Text(String),
    }
    match NumberOrInf::deserialize(deserializer)? {
        NumberOrInf::Number(value) => Ok(value),
        NumberOrInf::Text(text) if text == "inf" => Ok(f64::INFINITY),
        NumberOrInf::Text(text) if text == "-inf" => Ok(f64::NEG_INFINITY),
        NumberOrInf::Text(text) => Err(serde::de::Error::custom(format!("not a number: {text:?}"))),
    }
}

/// The elements whose centre among `centres` lies within 2r of the highest: the massif's top
/// layer, whose mean height gives the strain at rest.
fn top_layer(centres: &[[f64; 2]], radius: f64) -> Vec<usize> {
    let highest = centres
        .iter()
        .map(|c| c[1])
        .fold(f64::NEG_INFINITY, f64::max);
    (0..centres.len())
        .filter(|&k| centres[k][1] >= highest - 2.0 * radius)
        .collect()
}

/// The mean height (m) of the tops `y + r` of the elements `layer` among `centres`.
fn mean_top(centres: &[[f64; 2]], layer: &[usize], radius: f64) -> f64 {
    let sum: f64 = layer.iter().map(|&k| centres[k][1]).sum();
    sum / layer.len().max(1) as f64 + radius
}

/// How many of `heights` (m) lie in each tenth of the depth below `top` (m).
fn depth_histogram(heights: &[f64], top: f64) -> [usize; 10] {
    let mut bins = [0; 10];
    for &y in heights {
        let depth = ((top - y) / top).clamp(0.0, 1.0);
        bins[((depth * 10.0) as usize).min(9)] += 1;
    }
    bins
}

/// What the rows are read against as the run goes: the averages and the energy bookkeeping,
/// which a checkpoint keeps.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Readings {
    /// Trailing mean of the pressure.
    pub pressure_avg: TrailingMean,
    /// Trailing mean of the strain.
    pub strain_avg: TrailingMean,
    /// `E_total` at t = 0 (J).
    pub initial_energy: f64,
    /// Largest `W_ext` over the rows and the checks between them (J).
    pub max_work: f64,
    /// Largest |imbalance| over the rows and the checks between them (J).
    pub max_imbalance: f64,
    /// `E_k + E_r + E_pis` at t = 0 (J): a run launched with motion, a striker's, measures its
    /// energy error against it where it is larger than the work ([`Readings::energy_scale`]).
    #[serde(default)]
    pub initial_motion: f64,
    /// `E_g` at t = 0 (J), in a scene with gravity.
    #[serde(default)]
    pub initial_gravity: Option<f64>,
    /// The most potential energy the weight has released so far, `E_g(0) − E_g` (J): what a
    /// piston dropped through its gap, or a column falling, puts into motion.
    #[serde(default)]
    pub max_release: f64,
}

impl Readings {
    /// The energy the balance is measured against: the largest work so far, or the motion the
    /// run started with, or the most the weight has released, whichever is largest; 0 for a
    /// run at rest before any work.
    fn energy_scale(&self) -> f64 {
        self.max_work.max(self.initial_motion).max(self.max_release)
    }
}

/// Steps between two bookings of the energy balance when no row falls between them: a run
/// whose rows are sparse still stops within this many steps of passing `run.max_energy_error`.
/// A booking is one pass over the pairs for the stored energy (measured: +0.19 % instructions
/// on `small` with one row at each end, 63 bookings in 6333 steps).
pub const ENERGY_CHECK_STEPS: u64 = 100;

/// Turns the engine's state into rows.
struct Gauge {
    /// The drive's duration `t_max` (s).
    duration: f64,
    /// The packing's top at t = 0 (m), the strain's reference height.
    initial_piston_y: f64,
    width: f64,
    radius: f64,
    readings: Readings,
    /// The massif's top layer: the elements whose centre lay within 2r of the highest at t = 0.
    top_layer: Vec<usize>,
    /// Its mean height at t = 0 (m).
    initial_top: f64,
}

impl Gauge {
    /// The mean height (m) of the top layer's tops, `y + r`.
    fn massif_top(&self, core: &Core) -> f64 {
        let centres: Vec<[f64; 2]> = self.top_layer.iter().map(|&k| core.position(k)).collect();
        let all: Vec<usize> = (0..centres.len()).collect();
        mean_top(&centres, &all, self.radius)
    }

    /// The massif's own strain, of its top layer: `(h(0) − h)/h(0)`, h the mean height of the
    /// layer's tops over the floor.
    fn massif_strain(&self, core: &Core) -> f64 {
        (self.initial_top - self.massif_top(core)) / self.initial_top
    }

    fn strain(&self, core: &Core) -> f64 {
        strain(self.initial_piston_y, core.piston().0)
    }

    fn pressure(&self, force: f64) -> f64 {
        pressure(force, self.width, self.radius)
    }

    /// Takes the pressure and strain of a step into the averages; returns them averaged.
    fn average(&mut self, core: &Core) -> (f64, f64) {
        let pressure = self.pressure(core.piston_reaction());
        let strain = self.strain(core);
        (
            self.readings.pressure_avg.push(pressure),
            self.readings.strain_avg.push(strain),
        )
    }

    /// Books the largest work, release of the weight and imbalance with `ledger`'s; returns its
    /// energy error, the imbalance over [`Readings::energy_scale`] (0 while that is 0).
    fn book(&mut self, ledger: &Ledger) -> f64 {
        self.readings.max_work = self.readings.max_work.max(ledger.external_work);
        if let (Some(initial), Some(now)) = (self.readings.initial_gravity, ledger.gravity) {
            self.readings.max_release = self.readings.max_release.max(initial - now);
        }
        let imbalance = ledger.imbalance(self.readings.initial_energy);
        self.readings.max_imbalance = self.readings.max_imbalance.max(imbalance.abs());
        let scale = self.readings.energy_scale();
        if scale > 0.0 {
            imbalance / scale
        } else {
            0.0
        }
    }

    /// The row of the current state; books the work and the imbalance.
    fn row(&mut self, core: &Core) -> Row {
        let (ledger, (contacts, plastic_contacts)) = core.ledger_and_contacts();
        let energy_error = self.book(&ledger);
        let (piston_y, piston_velocity) = core.piston();
        let time = core.time();
        Row {
            t: time,
            strain: self.strain(core),
            pressure: self.pressure(core.piston_reaction()),
            applied_pressure: self.pressure(core.load(time)),
            pressure_avg: self.readings.pressure_avg.mean(),
            strain_avg: self.readings.strain_avg.mean(),
            piston_y,
            piston_velocity,
            ledger,
            energy_error,
            contacts,
            plastic_contacts,
            max_approach_over_r: core.max_approach() / core.smallest_radius(),
            micro: core.micromechanics().unwrap_or_default(),
        }
    }

    /// The elements' kinetic energy `E_k + E_r` in `ledger` over [`Readings::energy_scale`] (0
    /// while that is 0).
    fn kinetic_fraction(&self, ledger: &Ledger) -> f64 {
        let kinetic = ledger.kinetic + ledger.rotational;
        let work = self.readings.energy_scale().max(ledger.external_work);
        if work > 0.0 {
            kinetic / work
        } else {
            0.0
        }
    }

    /// Largest imbalance over the rows and checks over [`Readings::energy_scale`], 0 before
    /// any work in a run started at rest.
    fn max_energy_error(&self) -> f64 {
        let scale = self.readings.energy_scale();
        if scale > 0.0 {
            self.readings.max_imbalance / scale
        } else {
            0.0
        }
    }
}

/// Where a run's checkpoints go: the loop hands each checkpoint to its sink as it hands rows to
/// its observers, and writes no file itself ([`crate::output::checkpoints`] keeps them in the
/// run folder).
pub trait CheckpointSink {
    /// Steps between checkpoints; `None`: only at the end and when interrupted.
    fn every(&self) -> Option<u64>;
    /// Keeps `checkpoint`, the state to resume from until the next one.
    fn keep(&mut self, checkpoint: &Checkpoint) -> Result<(), OutputError>;
    /// Where the checkpoints go, for messages (a file's path).
    fn name(&self) -> String;
}

/// The piston experiment as the loop runs it ([`steps::Experiment`]): after each step the P(ε)
/// figures, the observers, a checkpoint when one is due, a row when one is due, and the energy
/// balance.
struct PistonRun<'r, 'o, 'p, 'c> {
    resolved: &'r Resolved,
    context: &'r Context<'r>,
    observers: &'o mut [&'p mut dyn Observer],
    checkpoints: Option<&'c mut dyn CheckpointSink>,
    gauge: Gauge,
    figures: Figures,
    averaged: Figures,
    record_every: u64,
    earlier_seconds: f64,
    started: Instant,
    step: (String, bool),
    /// The step after which the run relaxes, and the kinetic energy (of the largest W_ext)
    /// below which the relaxation ends the run (`run.relax`, `run.rest_energy`).
    relax_from: u64,
    rest_energy: f64,
}

impl PistonRun<'_, '_, '_, '_> {
    /// After a step (or, `!stepped`, at the step a resumed run's checkpoint was taken in):
    /// why the run stops here, if it does.
    fn look(
        &mut self,
        engine: &dyn Engine,
        stepped: bool,
        interrupted: bool,
    ) -> Result<Option<StopReason>, RunError> {
        let scene = &self.resolved.scene;
        if stepped {
            let core = engine.core();
            let time = core.time();
            self.figures.observe(
                time,
                self.gauge.strain(core),
                self.gauge.pressure(core.piston_reaction()),
            );
            let (pressure_avg, strain_avg) = self.gauge.average(core);
            self.averaged.observe(time, strain_avg, pressure_avg);
            for observer in self.observers.iter_mut() {
                observer.step(core)?;
            }
        }
        let (time, steps) = (engine.core().time(), engine.core().steps());
        let total_steps = self.context.total_steps;
        let recorded = steps % self.record_every == 0 || steps == total_steps || interrupted;
        // At rest the relaxation ends as planned, with its checkpoint and its row.
        let at_rest = recorded
            && steps > self.relax_from
            && self.gauge.kinetic_fraction(&engine.core().ledger()) < self.rest_energy;
        // A checkpoint is of the state before this step's row, and is kept only once the
        // row's balance holds: an unstable state is never saved to be resumed.
        let mut pending = None;
        if let Some(checkpoints) = &self.checkpoints {
            let due = checkpoints.every().is_some_and(|every| steps % every == 0)
                || steps == total_steps
                || interrupted
                || at_rest;
            if due && stepped {
                let run = RunState {
                    readings: self.gauge.readings.clone(),
                    figures: (&self.figures).into(),
                    averaged: (&self.averaged).into(),
                    wall_seconds: self.earlier_seconds + self.started.elapsed().as_secs_f64(),
                    dt_reason: self.step.0.clone(),
                    dt_automatic: self.step.1,
                    initial_centres: self.resolved.centres.clone(),
                    initial_radii: self.resolved.radii.clone(),
                    settled: self.resolved.settled.clone(),
                };
                let mut saved = Vec::with_capacity(self.observers.len());
                for observer in self.observers.iter_mut() {
                    saved.push(observer.save()?);
                }
                pending = Some(Checkpoint {
                    scene: scene.to_toml(),
                    engine: engine.save(),
                    run,
                    observers: saved,
                });
            }
        }
        let core = engine.core();
        let mut requested = None;
        let balance = if recorded {
            let row = self.gauge.row(core);
            for observer in self.observers.iter_mut() {
                observer.row(&row, core)?;
            }
            requested = self.observers.iter_mut().find_map(|o| o.stop());
            Some((row.energy_error, row.ledger.total()))
        } else if steps % ENERGY_CHECK_STEPS == 0 {
            let ledger = core.ledger();
            Some((self.gauge.book(&ledger), ledger.total()))
        } else {
            None
        };
        if let Some((error, total)) = balance {
            // Written so that a NaN energy stops the run too.
            let balanced = error.abs() <= scene.run.max_energy_error;
            let checked =
                time >= 0.05 * self.gauge.duration && self.gauge.readings.energy_scale() > 0.0;
            if !total.is_finite() || (checked && !balanced) {
                return Ok(Some(StopReason::EnergyError {
                    error,
                    limit: scene.run.max_energy_error,
                    time,
                }));
            }
        }
        if let (Some(checkpoint), Some(checkpoints)) = (pending, self.checkpoints.as_deref_mut()) {
            checkpoints.keep(&checkpoint)?;
        }
        if interrupted {
            return Ok(Some(StopReason::Interrupted));
        }
        if let Some(why) = requested {
            return Ok(Some(StopReason::Requested(why)));
        }
        // The relaxation ends as planned once the medium is at rest.
        Ok(at_rest.then_some(StopReason::Completed))
    }
}

impl Experiment for PistonRun<'_, '_, '_, '_> {
    type End = Result<StopReason, RunError>;

    fn before_step(&mut self, engine: &dyn Engine, _interrupted: bool) -> Option<Self::End> {
        (engine.core().steps() >= self.context.total_steps).then_some(Ok(StopReason::Completed))
    }

    fn after_step(
        &mut self,
        engine: &dyn Engine,
        stepped: bool,
        interrupted: bool,
    ) -> ControlFlow<Self::End> {
        match self.look(engine, stepped, interrupted) {
            Ok(None) => ControlFlow::Continue(()),
            Ok(Some(reason)) => ControlFlow::Break(Ok(reason)),
            Err(e) => ControlFlow::Break(Err(e)),
        }
    }

    fn fault(&mut self, fault: Fault) -> Self::End {
        Ok(StopReason::Fault(fault))
    }
}

/// Runs `resolved` to its end, telling `observers` (in their order) what happens.
pub fn run(resolved: &Resolved, observers: &mut [&mut dyn Observer]) -> Result<Summary, RunError> {
    run_from(resolved, observers, None, None, &Cancel::new())
}

/// [`run`], handing checkpoints to `checkpoints` if given (at its interval, at the end and when
/// interrupted), continuing from the checkpoint `from` if given, and stopping early when
/// `cancel` is set ([`StopReason::Interrupted`]). `from` is a checkpoint of this scene
/// ([`crate::output::checkpoints::read`]) taken with the same observers in the same order (extra
/// ones after them), which are then resumed instead of started. The resumed run's rows and
/// summary are those of the run that was never stopped (see
/// [`crate::output::observers::resume_folder`] for the one exception).
pub fn run_from(
    resolved: &Resolved,
    observers: &mut [&mut dyn Observer],
    checkpoints: Option<&mut dyn CheckpointSink>,
    from: Option<Checkpoint>,
    cancel: &Cancel,
) -> Result<Summary, RunError> {
    let scene = &resolved.scene;
    let law = resolved.law();
    let p = &scene.piston;
    let drive = match p.drive {
        DriveKind::Velocity => PistonDrive::Stroke(Arc::new(Press {
            speed: p.speed.expect("a resolved velocity drive states its speed"),
            duration: p.t_max,
            profile: p.profile.unwrap_or_default(),
        })),
        DriveKind::Force => PistonDrive::Load(Arc::new(Drive {
            amplitude: p.f0,
            duration: p.t_max,
        })),
    };
    let boundaries = Boundaries {
        width: scene.packing.width,
        piston_y: resolved.piston_start_y(),
        piston_velocity: p.velocity,
        piston_mass: resolved.piston_mass,
        drive,
        gravity: scene.gravity,
    };
    let context = Context {
        resolved,
        total_steps: resolved.total_steps(),
        from_step: from.as_ref().map_or(0, |c| c.engine.core.steps()),
    };
    let mut engine = build(
        resolved.engine(),
        law.clone(),
        resolved.inertia(),
        resolved.engine_settings(),
        &resolved.placements(),
        Some(boundaries),
    )
    .map_err(|fault| {
        // The packing passed its own checks (inside the box, no overlap): an overlap now is one
        // the limit calls unsafe.
        let key = match fault {
            Fault::Overlap { .. } => "run.max_approach_over_r",
            _ => "packing",
        };
        InputError::new(
            resolved.origin.as_str(),
            key,
            format!("the initial state is unusable: {fault}"),
        )
    })?;
    if let (Some(contacts), None) = (&resolved.settled_contacts, &from) {
        engine
            .start_contacts(contacts, &resolved.placements())
            .map_err(|fault| {
                InputError::new(
                    resolved.origin.as_str(),
                    "settle",
                    format!("the settled packing is unusable: {fault}"),
                )
            })?;
    }
    let top_layer = top_layer(&resolved.centres, law.radius());
    let start = engine.core().ledger();
    let gauge = Gauge {
        duration: p.t_max,
        initial_piston_y: resolved.initial_piston_y(),
        width: scene.packing.width,
        radius: law.radius(),
        readings: Readings {
            pressure_avg: TrailingMean::new(resolved.window_steps()),
            strain_avg: TrailingMean::new(resolved.window_steps()),
            initial_energy: start.total(),
            max_work: 0.0,
            max_imbalance: 0.0,
            initial_motion: start.kinetic + start.rotational + start.piston,
            initial_gravity: start.gravity,
            max_release: 0.0,
        },
        initial_top: mean_top(&resolved.centres, &top_layer, law.radius()),
        top_layer,
    };
    let mut piston = PistonRun {
        resolved,
        context: &context,
        observers,
        checkpoints,
        gauge,
        figures: Figures::default(),
        averaged: Figures::default(),
        record_every: resolved.record_every(),
        earlier_seconds: 0.0,
        started: Instant::now(),
        // The step's reason and whether it is automatic, as the run first resolved them.
        step: (resolved.dt_reason.clone(), resolved.dt_automatic),
        relax_from: resolved.relax_from_step(),
        rest_energy: scene.run.rest_energy,
    };
    // A resumed run first finishes the step its checkpoint was taken in: its row and checks.
    let resumed = from.is_some();
    match from {
        None => {
            for observer in piston.observers.iter_mut() {
                observer.start(&context)?;
            }
            piston.gauge.average(engine.core());
            let first = piston.gauge.row(engine.core());
            for observer in piston.observers.iter_mut() {
                observer.row(&first, engine.core())?;
            }
        }
        Some(checkpoint) => {
            let origin = piston
                .checkpoints
                .as_ref()
                .map_or("checkpoint".into(), |c| c.name());
            let refuse = |message: String| InputError::new(origin.as_str(), "checkpoint", message);
            if context.from_step > context.total_steps {
                return Err(InputError::new(
                    origin.as_str(),
                    "run.t_end",
                    format!(
                        "the checkpoint is at t = {} s, after run.t_end = {} s: resume with a \
                         later run.t_end",
                        short(context.from_step as f64 * resolved.dt),
                        short(scene.run.t_end)
                    ),
                )
                .into());
            }
            engine
                .restore(checkpoint.engine)
                .map_err(|m| refuse(format!("does not fit the scene: {m}")))?;
            let state = checkpoint.run;
            piston.gauge.readings = state.readings;
            (piston.figures, piston.averaged) = (state.figures.into(), state.averaged.into());
            piston.earlier_seconds = state.wall_seconds;
            piston.step = (state.dt_reason, state.dt_automatic);
            // Observers added after the run's own (a sweep's progress bar) saved nothing.
            for (k, observer) in piston.observers.iter_mut().enumerate() {
                let saved = checkpoint
                    .observers
                    .get(k)
                    .map_or(&[][..], |s| s.as_slice());
                observer.resume(&context, saved)?;
            }
        }
    }
    piston.started = Instant::now();
    let stop_reason = step_loop(engine.as_mut(), &mut piston, cancel, resumed)?;
    let PistonRun {
        observers,
        gauge,
        figures,
        averaged,
        earlier_seconds,
        started,
        step,
        ..
    } = piston;
    let wall_seconds = earlier_seconds + started.elapsed().as_secs_f64();

    let core = engine.core();
    let ledger = core.ledger();
    let (touched, yielded) = core.pair_counts();
    let mut summary = Summary {
        version: VERSION.into(),
        commit: COMMIT.map(String::from),
        scene_hash: scene.hash(),
        engine: scene.run.engine,
        elements: core.len(),
        steps: core.steps(),
        dt: resolved.dt,
        dt_reason: step.0,
        time: core.time(),
        wall_seconds,
        particle_steps_per_second: core.len() as f64 * core.steps() as f64 / wall_seconds,
        figures,
        peak_pressure_avg: averaged.peak_pressure,
        strain_at_peak_avg: averaged.strain_at_peak,
        residual_strain: averaged.residual_strain(),
        rest_strain: gauge.massif_strain(core),
        rest_kinetic_fraction: gauge.kinetic_fraction(&ledger),
        at_rest: gauge.kinetic_fraction(&ledger) < scene.run.rest_energy,
        ledger,
        total: ledger.total(),
        max_energy_error: gauge.max_energy_error(),
        touched_pairs: touched,
        loaded_pairs: core.loaded_pairs(),
        plastic_pairs: yielded,
        plastic_pair_fraction: if core.loaded_pairs() > 0 {
            yielded as f64 / core.loaded_pairs() as f64
        } else {
            0.0
        },
        settle: resolved.settled.clone(),
        packing: (!resolved.radii.is_empty()).then(|| {
            let radii = resolved.radii();
            PackingSizes {
                radius_min: radii.smallest(),
                radius_mean: resolved.radii.iter().sum::<f64>() / resolved.radii.len() as f64,
                radius_max: radii.largest(),
                bulk_fraction: crate::scene::packing::bulk_fraction(
                    &resolved.centres,
                    radii,
                    scene.packing.width,
                ),
            }
        }),
        yield_depths: depth_histogram(core.first_yield_heights(), gauge.initial_piston_y),
        max_approach_over_r: core.max_approach() / core.smallest_radius(),
        yield_force: law.yield_force(),
        neighbour_rebuilds: engine.neighbour_rebuilds(),
        rapier_step_seconds: engine.backend_seconds(),
        phase_seconds: core.phases(),
        stop_reason,
        warnings: Vec::new(),
    };
    let promise = scene.run.accuracy.promised_energy_error();
    if let Some(promise) = promise.filter(|&p| step.1 && summary.max_energy_error > p) {
        summary.warnings.push(format!(
            "run.accuracy = \"{}\" promises max_energy_error below {promise:e}; this run \
             reached {:.3e}: \"default\", an eighth of the step, gives about a fiftieth of it",
            scene.run.accuracy.name(),
            summary.max_energy_error
        ));
    }
    if let (Some(settled), Some(settle)) = (&resolved.settled, &scene.settle) {
        if !settled.settled {
            summary.warnings.push(format!(
                "the packing did not settle within settle.time = {:e} s: its mean unbalanced \
                 force was still {:.3e} of its weight (settle.tolerance = {:e}); a packing of \
                 low friction compacts and flows for long before it rests (docs/model.md §17)",
                settle.time, settled.unbalanced_ratio, settle.tolerance
            ));
        }
    }
    for observer in observers.iter_mut() {
        observer.finish(&context, &summary)?;
    }
    Ok(summary)
}
