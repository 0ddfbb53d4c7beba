//! The scene's other tables: `[material]`, `[walls]`, `[piston]`, `[packing]`, `[run]`,
//! `[record]` and `[sweep]`, each key with its unit, its default and why.

use std::path::PathBuf;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::engine::rapier::{Pipeline, Response};
use crate::engine::timestep::Accuracy;
use crate::engine::EngineKind;

/// `[record]`: what a run records beyond its time series.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Record {
    /// `forces.svg`: the force chains at the peak of the averaged pressure.
    pub force_chains: bool,
    /// Pairs whose history goes to `pairs.csv` and `pair-I-J.svg`: a list of `[i, j]`, or
    /// `"auto"`: the pair that went plastic in the most separate contacts, found by a first run.
    pub pairs: PairSelection,
    /// Time between the rows of `pairs.csv` in s; 0: every step.
    pub pair_interval: f64,
    /// `pair-I-J.svg` for each recorded pair (a history of many pairs may want its CSV only).
    pub pair_figures: bool,
    /// Time between VTK frames (`vtk/elements_NNNNN.vtp`, `contacts_…`, `box_…`, indexed by
    /// `run.pvd`) in s; 0: none.
    pub vtk_interval: f64,
    /// How the frames' arrays are written: zlib-compressed binary, or text.
    pub vtk_format: VtkFormat,
    /// Time between CSV dumps of every element and pressing pair (`dumps/`) in s; 0: none.
    pub dump_interval: f64,
    /// A PNG beside each SVG figure (`NAME.png`, twice the SVG's size), for slides and papers.
    pub png: bool,
    /// `report.html`: the run on one page (its scene, summary, figures and how it ended),
    /// written at its end; a sweep's and a trade-off's page too.
    pub report: bool,
}

impl Default for Record {
    fn default() -> Self {
        Record {
            force_chains: false,
            pairs: PairSelection::default(),
            pair_interval: 0.0,
            pair_figures: true,
            vtk_interval: 0.0,
            vtk_format: VtkFormat::default(),
            dump_interval: 0.0,
            png: false,
            report: false,
        }
    }
}

/// `record.vtk_format`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum VtkFormat {
    /// Appended raw binary, each array zlib-compressed: a third of the text's size.
    #[default]
    Binary,
    /// Text, as a person reads it.
    Ascii,
}

/// `record.pairs`.
#[derive(Clone, Debug, PartialEq)]
pub enum PairSelection {
    /// These pairs (element indices).
    Listed(Vec<[u32; 2]>),
    /// The pair that went plastic in the most separate contacts.
    Auto,
}

impl Default for PairSelection {
    fn default() -> Self {
        PairSelection::Listed(Vec::new())
    }
}

impl Serialize for PairSelection {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            PairSelection::Auto => serializer.serialize_str("auto"),
            PairSelection::Listed(pairs) => pairs.serialize(serializer),
        }
    }
}

impl<'de> Deserialize<'de> for PairSelection {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Text {
            Pairs(Vec<[u32; 2]>),
            Word(String),
        }
        match Text::deserialize(deserializer)? {
            Text::Pairs(pairs) => Ok(PairSelection::Listed(pairs)),
            Text::Word(w) if w == "auto" => Ok(PairSelection::Auto),
            Text::Word(w) => Err(serde::de::Error::custom(format!(
                "expected a list of [i, j] or \"auto\", found \"{w}\""
            ))),
        }
    }
}

/// `derived_from`: the scene a run's resolved `scene.toml` was made from, as the command gave
/// it, and the `--set` overrides applied to it. It names a run in its figures' titles and
/// changes nothing it computes ([`super::Scene::UNHASHED`]).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DerivedFrom {
    /// The named experiment (`paper-steel`) or the scene file's path.
    pub scene: String,
    /// The overrides, in the order applied, each `KEY=VALUE`.
    #[serde(default)]
    pub set: Vec<String>,
}

impl DerivedFrom {
    /// Adds `overrides` to those recorded; a key set again keeps its last value, in the place
    /// it was last set.
    pub fn record(&mut self, overrides: &[String]) {
        for setting in overrides {
            let key = super::setting_key(setting);
            self.set
                .retain(|earlier| super::setting_key(earlier) != key);
            self.set.push(setting.clone());
        }
    }

    /// The scene's name (a path's file stem) and its overrides in brackets, quotes left out,
    /// but those of keys that change nothing a run computes (`record.*` and
    /// [`super::Scene::UNHASHED`]): `paper-steel [contact.p_pl=1e9]`.
    pub fn label(&self) -> String {
        let path = std::path::Path::new(&self.scene);
        let name = match path.extension() {
            Some(e) if e == "toml" => path
                .file_stem()
                .map_or(self.scene.clone(), |n| n.to_string_lossy().into_owned()),
            _ => self.scene.clone(),
        };
        let set: Vec<String> = self
            .set
            .iter()
            .filter(|o| {
                let key = super::setting_key(o);
                !key.starts_with("record.") && !super::Scene::UNHASHED.contains(&key)
            })
            .map(|o| o.replace('"', ""))
            .collect();
        match set.len() {
            0 => name,
            _ => format!("{name} [{}]", set.join(", ")),
        }
    }
}

/// `[sweep]`: a scene key, its values and the seeds of each.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// The dotted scene key, e.g. `"contact.p_pl"`.
    pub key: String,
    /// Its values, each as `--set` would take it.
    pub values: Vec<toml::Value>,
    /// Packings per value: seeds `packing.seed`, `packing.seed + 1`, …
    #[serde(default = "one")]
    pub seeds: u32,
}

fn one() -> u32 {
    1
}

impl SweepSpec {
    /// The values as `--set` takes them: a TOML string by its text (`"4e9"`, `"lattice"`), any
    /// other value as TOML writes it (`inf`, `0.5`, `true`).
    pub fn value_texts(&self) -> Vec<String> {
        self.values
            .iter()
            .map(|value| match value {
                toml::Value::String(text) => text.clone(),
                other => other.to_string(),
            })
            .collect()
    }
}

/// Shape of an element (docs/model.md §1, note D).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Shape {
    /// `m = 4/3·π r³ ρ`, `I = 2/5·m r²` (default: the Hertz law and ρ in kg/m³ are 3D).
    Sphere,
    /// `m = π r² ρ·thickness`, `I = m r²/2`.
    Disc,
}

/// `[material]`: the elements (paper's constants).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Material {
    /// Young's modulus E (Pa): 2.0e10 as printed; 2.0e11 is steel, which ρ and ν point to.
    pub youngs_modulus: f64,
    /// Poisson ratio ν, in (−1, 0.5).
    pub poisson_ratio: f64,
    /// Density ρ (kg/m³).
    pub density: f64,
    /// Radius r (m).
    pub radius: f64,
    /// Sphere (default) or disc.
    pub shape: Shape,
    /// Disc thickness (m), for `shape = "disc"` only; `"auto"` is one diameter.
    pub thickness: Setting,
}

impl Default for Material {
    fn default() -> Self {
        Material {
            youngs_modulus: 2.0e10,
            poisson_ratio: 0.29,
            density: 7.8e3,
            radius: 0.01,
            shape: Shape::Sphere,
            thickness: Setting::Auto,
        }
    }
}

/// `[walls]`: the box.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Walls {
    /// Friction coefficient of walls and piston; 0 (default): frictionless elastic walls.
    pub friction: f64,
}

/// `[piston]`: the piston, its start and its drive: the load of eq. (10), or a prescribed
/// velocity (docs/model.md §5).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Piston {
    /// Amplitude f_0 (N) of the force drive. Under the velocity drive it is no load but the
    /// contact force the time step is made for (docs/model.md §6): the largest expected.
    pub f0: f64,
    /// Load duration t_max (s): of the force pulse, or of the velocity profile.
    pub t_max: f64,
    /// Piston mass M (kg); the paper does not give it. `"auto"`: one row of elements across
    /// the box, `floor(W/2r)·m`.
    pub mass: Setting,
    /// `"force"` (the paper's eq. 10, the piston free under `f(t)`) or `"velocity"` (the
    /// piston moved at a prescribed velocity, `piston.speed` and `piston.profile`).
    pub drive: DriveKind,
    /// Peak speed v_0 (m/s, downwards) of the velocity drive; it, or `piston.stroke`, is
    /// required by that drive and refused without.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed: Option<f64>,
    /// The velocity drive's whole descent over t_max (m), instead of `piston.speed`: the
    /// resolved scene states the speed it gives, `2·stroke/t_max` for `"sin2"`, `stroke/t_max`
    /// for `"constant"`. A sweep over `piston.t_max` at one stroke is a sweep of strain rates.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stroke: Option<f64>,
    /// Shape of the velocity drive's profile over t_max (default `"sin2"`); velocity drive only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub profile: Option<Profile>,
    /// Initial velocity of the piston (m/s, the y component: negative moves it down, into the
    /// packing): a striker launched at a speed, with f0 = 0. Force drive only.
    pub velocity: f64,
    /// Gap (m) between the piston's face and the top of the highest element at t = 0.
    pub start_gap: f64,
}

impl Default for Piston {
    fn default() -> Self {
        Piston {
            f0: 2.0e5,
            t_max: 2.2e-3,
            mass: Setting::Auto,
            drive: DriveKind::Force,
            speed: None,
            stroke: None,
            profile: None,
            velocity: 0.0,
            start_gap: 0.0,
        }
    }
}

/// `piston.drive`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DriveKind {
    /// The force `f(t) = f_0 sin²(πt/t_max)` of eq. (10) on a free piston.
    #[default]
    Force,
    /// The piston's velocity prescribed, `piston.profile` scaled by `piston.speed`.
    Velocity,
}

/// `piston.profile`: the velocity drive's downward speed over `0 ≤ t ≤ t_max`; 0 after, the
/// piston held where it stopped.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Profile {
    /// `v(t) = v_0 sin²(πt/t_max)`, eq. (10)'s shape: starts and stops smoothly.
    #[default]
    Sin2,
    /// `v(t) = v_0`: a constant strain rate, started and stopped at once.
    Constant,
}

/// How the initial positions are made.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PackingKind {
    /// Random dense packing by rolling deposition (Visscher–Bolsterli), fraction near 0.8.
    Deposition,
    /// Random loose packing at `packing.fraction`.
    Loose,
    /// Hexagonal lattice with random jitter `packing.jitter`·r.
    Lattice,
    /// Centres read from the CSV `packing.file` (header with at least `x` and `y`).
    File,
    /// A single column of touching elements up the middle of the box, `(W/2, r + 2rk)`: a
    /// chain, whose wave the run follows (`wave.csv`).
    Column,
}

/// The top surface of a generated packing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Top {
    /// As the generator leaves it: the piston starts on the single highest element.
    #[default]
    Rough,
    /// Cut level: the generator makes three more rows and the `count` lowest elements are kept,
    /// so that the piston starts within a fraction of r of the whole top layer.
    Flat,
}

/// `[settle]`: a settling phase under gravity before the load (docs/model.md §17).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Settle {
    /// The most time the packing may take to settle (s).
    pub time: f64,
    /// Cundall's local damping `α` during the settle, in (0, 1).
    pub damping: f64,
    /// The packing has settled when the elements' mean unbalanced force is below this fraction
    /// of their mean weight, in (0, 1).
    pub tolerance: f64,
}

impl Default for Settle {
    fn default() -> Self {
        Settle {
            time: 0.05,
            damping: 0.7,
            tolerance: 1e-3,
        }
    }
}

/// The elements' radii (`packing.radius_distribution`), drawn by the deposition from its seed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum RadiusDistribution {
    /// Every element of `material.radius` (the default).
    #[default]
    Mono,
    /// Uniform over `[r_min, r_max]` (m).
    Uniform([f64; 2]),
    /// Log-normal: `ln r` normal about `ln median` (m) with standard deviation `sigma`.
    Lognormal {
        /// The median radius (m).
        median: f64,
        /// The standard deviation of `ln r`.
        sigma: f64,
    },
}

impl RadiusDistribution {
    /// True for [`RadiusDistribution::Mono`].
    pub fn is_mono(&self) -> bool {
        *self == RadiusDistribution::Mono
    }
}

/// `[packing]`: the initial positions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Packing {
    /// Generator.
    pub kind: PackingKind,
    /// Number of elements (the paper: 10 500).
    pub count: usize,
    /// Box width W (m); the paper does not give it. 2 m holds 10 500 elements of r = 0.01 m at a
    /// packing fraction near 0.8 in a square-ish box about 2 m tall.
    pub width: f64,
    /// Seed of the generator's PRNG (PCG64).
    pub seed: u64,
    /// Area fraction of the loose packing, in (0, 0.5] (random sequential addition jams
    /// near 0.547).
    pub fraction: f64,
    /// Jitter of the lattice, as a fraction of r, in [0, 0.5).
    pub jitter: f64,
    /// Height of the box (m): the packing must fit under it. `"auto"`: open at the top; the
    /// piston starts resting on the highest element either way.
    pub height: Setting,
    /// The top surface: `"rough"` (default) or `"flat"` (see [`Top`]); not for `kind = "file"`.
    pub top: Top,
    /// Packing file, relative to the scene file, for `kind = "file"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<PathBuf>,
    /// The elements' radii, for `kind = "deposition"`.
    #[serde(skip_serializing_if = "RadiusDistribution::is_mono")]
    pub radius_distribution: RadiusDistribution,
}

impl Default for Packing {
    fn default() -> Self {
        Packing {
            kind: PackingKind::Deposition,
            count: 10_500,
            width: 2.0,
            seed: 1,
            fraction: 0.45,
            jitter: 0.1,
            height: Setting::Auto,
            top: Top::Rough,
            file: None,
            radius_distribution: RadiusDistribution::Mono,
        }
    }
}

/// `[run]`: integration and stopping.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Run {
    /// The engine: `"rapier"` (default) or `"reference"`.
    pub engine: EngineKind,
    /// How the Rapier engine switches Rapier's contact response off: `"sensors"` (default,
    /// measured fastest), `"solver_groups"` or `"hook"` (a contact hook); the results are
    /// identical.
    pub rapier_response: Response,
    /// Who integrates with the Rapier engine: `"skin"` (default: our velocity Verlet, Rapier's
    /// collision detection when the Verlet skin is used up) or `"every_step"` (Rapier's own
    /// step and narrow phase every step). The skin pipeline gives the reference engine's bits,
    /// the every-step one agrees with them to round-off (`tests/golden.rs` keeps each).
    pub rapier_pipeline: Pipeline,
    /// Time step (s); `"auto"`: 1/20 of the velocity-Verlet stability estimate, at most
    /// t_end/100 and t_max/200 (see `engine::timestep`).
    pub dt: Setting,
    /// How far under the stability estimate `"auto"` keeps the step: `"fast"` (0.4 of it),
    /// `"default"` (1/20) or `"fine"` (1/40); see `engine::timestep::Accuracy`.
    pub accuracy: Accuracy,
    /// End time (s); the paper's load lasts 2.2 ms, 3 ms shows the unloading.
    pub t_end: f64,
    /// Time (s) the run may go on after `t_end`, the load over, to let the medium come to rest
    /// (`run.rest_energy`): it stops at rest or once this has passed; 0 (default): at `t_end`.
    pub relax: f64,
    /// The medium is at rest once its elements' kinetic energy E_k + E_r is below this fraction
    /// of the largest W_ext, in (0, 1); read at every recorded row of the relaxation.
    pub rest_energy: f64,
    /// Stop when some δ/r exceeds this (centres nearly crossing beyond it), in (0, 1).
    pub max_approach_over_r: f64,
    /// Stop when |W_ext − E_total|/max W_ext exceeds this, in (0, 1].
    pub max_energy_error: f64,
    /// Time between rows of `timeseries.csv` (s); `"auto"`: t_end/1000.
    pub record_interval: Setting,
    /// Window (s) of the averaged pressure and strain (`pressure_avg`, `strain_avg`), the trailing
    /// mean over the steps of the last window; `"auto"`: t_max/20 (110 µs for the paper's load),
    /// several periods of the piston's bouncing on the top of the packing.
    pub pressure_window: Setting,
    /// Time between checkpoints (s) in `checkpoint.bin`; 0 (default): a checkpoint only at the
    /// end and when the run is interrupted. `dem2d resume` continues from the last one.
    pub checkpoint_interval: f64,
    /// Threads of the force pass: a whole number in [1, 1024], or `"auto"` (default): the
    /// machine's cores. The output is the same to the last bit for any number.
    pub threads: Setting,
}

impl Default for Run {
    fn default() -> Self {
        Run {
            engine: EngineKind::Rapier,
            rapier_response: Response::default(),
            rapier_pipeline: Pipeline::default(),
            dt: Setting::Auto,
            accuracy: Accuracy::Default,
            t_end: 3.0e-3,
            relax: 0.0,
            rest_energy: 1e-3,
            max_approach_over_r: 0.5,
            max_energy_error: 0.05,
            record_interval: Setting::Auto,
            pressure_window: Setting::Auto,
            checkpoint_interval: 0.0,
            threads: Setting::Auto,
        }
    }
}

/// A number or `"auto"`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Setting {
    /// Chosen by the program; the resolved value is written into the run's `scene.toml`.
    Auto,
    /// Given.
    Value(f64),
}

impl Setting {
    /// The given value, or `auto` when not given.
    pub fn or(self, auto: f64) -> f64 {
        match self {
            Setting::Auto => auto,
            Setting::Value(v) => v,
        }
    }
}

impl Serialize for Setting {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            Setting::Auto => serializer.serialize_str("auto"),
            Setting::Value(v) => serializer.serialize_f64(*v),
        }
    }
}

#[derive(Deserialize)]
#[serde(untagged)]
pub(super) enum SettingText {
    Number(f64),
    Word(String),
}

impl<'de> Deserialize<'de> for Setting {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        match SettingText::deserialize(deserializer)? {
            SettingText::Number(v) => Ok(Setting::Value(v)),
            SettingText::Word(w) if w == "auto" => Ok(Setting::Auto),
            SettingText::Word(w) => Err(serde::de::Error::custom(format!(
                "expected a number or \"auto\", found \"{w}\""
            ))),
        }
    }
}
