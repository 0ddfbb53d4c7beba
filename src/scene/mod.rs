//! Scenes: the experiment files `experiments/NAME.toml` (docs/design.md §5), their defaults, `--set`
//! overrides and validation.
//!
//! Every default is the paper's value where the paper gives one; where it is silent the choice
//! is documented on the field. A scene is read into a TOML table, the `--set KEY=VALUE` overrides
//! are applied to that table, and the result is deserialized with unknown keys refused, then
//! validated: an error names the file, the key and the allowed range.

mod overrides;
pub mod packing;
mod resolve;
mod validate;
pub use validate::MAX_SEEDS;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Deserializer, Serialize, Serializer};

pub use overrides::{apply_override, engine_setting, setting_key};
pub use resolve::Resolved;

use crate::contact::laws::danylenko_mykulyak::DanylenkoMykulyak;
use crate::contact::laws::{Builtin, Elements, LawName, Tables};
use crate::contact::tangential::Tangential;
use crate::contact::HertzConstant;
use crate::engine::rapier::{Options, Pipeline, Response};
use crate::engine::timestep::Accuracy;
use crate::engine::{Choice, EngineKind, Inertia, Law, Settings};

/// A bad input: which file (or command line), which key, what is allowed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{origin}: {message}")]
pub struct InputError {
    /// The file or the command-line flag the input came from.
    pub origin: String,
    /// The key (or line) and the allowed range, on one line.
    pub message: String,
}

impl InputError {
    /// An error of `source` about `key`.
    pub fn new(source: impl Into<String>, key: &str, message: impl std::fmt::Display) -> Self {
        InputError {
            origin: source.into(),
            message: format!("{key}: {message}"),
        }
    }
}

/// A scene: everything a run needs, all defaults resolved.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// File format version; must be 1.
    pub version: u32,
    /// One line saying what the scene is for.
    #[serde(default)]
    pub description: String,
    /// The elements.
    #[serde(default)]
    pub material: Material,
    /// The contact law.
    #[serde(default)]
    pub contact: Contact,
    /// The box walls.
    #[serde(default)]
    pub walls: Walls,
    /// The piston and its load.
    #[serde(default)]
    pub piston: Piston,
    /// How the elements are placed.
    #[serde(default)]
    pub packing: Packing,
    /// Integration and stopping.
    #[serde(default)]
    pub run: Run,
    /// What a run records beyond its time series.
    #[serde(default)]
    pub record: Record,
    /// The sweep `dem2d sweep` runs when no `--key` is given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sweep: Option<SweepSpec>,
}

/// `[record]`: what a run records beyond its time series.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Record {
    /// `forces.svg`: the force chains at the peak of the averaged pressure.
    pub force_chains: bool,
    /// Pairs whose history goes to `pairs.csv` and `pair-I-J.svg`: a list of `[i, j]`, or
    /// `"auto"`: the pair that went plastic in the most separate contacts, found by a first run.
    pub pairs: PairSelection,
    /// Time between VTK frames (`vtk/frame_NNNNN.vtp`, indexed by `run.pvd`) in s; 0: none.
    pub vtk_interval: f64,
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

impl Default for Scene {
    fn default() -> Self {
        Scene {
            version: 1,
            description: String::new(),
            material: Material::default(),
            contact: Contact::default(),
            walls: Walls::default(),
            piston: Piston::default(),
            packing: Packing::default(),
            run: Run::default(),
            record: Record::default(),
            sweep: None,
        }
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

/// `[contact]`: the law between elements: which law, the paper's constants, the other laws'
/// tables, and the tangential spring every law shares. (Its unknown keys are refused by
/// [`check_contact_keys`]: serde cannot deny them beside the flattened tables.)
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Contact {
    /// The normal law (docs/model.md §3, §10–12; [`crate::contact::laws`]).
    pub law: LawName,
    /// Plasticity limit P_pl (Pa) of the paper's law; `inf` (or `"inf"`) is the elastic law.
    #[serde(deserialize_with = "plastic_limit")]
    pub p_pl: f64,
    /// `"paper"` (C as printed, on the half overlap) or `"textbook"` (2√2·C).
    pub hertz_constant: HertzConstant,
    /// Tangential stiffness C_s (N/m).
    pub shear_stiffness: f64,
    /// Friction coefficient C_k between elements; 0 is frictionless (no tangential springs).
    pub friction: f64,
    /// Whether pairs remember their plastic flat across separation (eq. 6).
    pub memory: bool,
    /// `[contact.NAME]`: the constants of the laws besides the paper's.
    #[serde(flatten)]
    pub tables: Tables,
}

/// The keys `[contact]` takes besides the laws' tables.
const CONTACT_KEYS: [&str; 6] = [
    "law",
    "p_pl",
    "hertz_constant",
    "shear_stiffness",
    "friction",
    "memory",
];

/// Refuses a key of `[contact]` that is neither one of [`CONTACT_KEYS`] nor a law's table, and
/// a law's table that does not read.
fn check_contact_keys(table: &toml::Table) -> Result<(), (String, String)> {
    let Some(contact) = table.get("contact").and_then(|c| c.as_table()) else {
        return Ok(());
    };
    Tables::read_each(contact)?;
    for key in contact.keys() {
        let known = CONTACT_KEYS.contains(&key.as_str())
            || LawName::ALL
                .iter()
                .any(|n| n.name() == key && *n != LawName::DanylenkoMykulyak);
        if !known {
            let tables: Vec<String> = LawName::ALL[1..]
                .iter()
                .map(|n| format!("[contact.{}]", n.name()))
                .collect();
            return Err((
                format!("contact.{key}"),
                format!(
                    "unknown key; [contact] takes {} and the tables {}",
                    CONTACT_KEYS.join(", "),
                    tables.join(", ")
                ),
            ));
        }
    }
    Ok(())
}

impl Contact {
    /// The paper's law with these constants and elements of `material`.
    pub fn paper_law(&self, material: &Material) -> DanylenkoMykulyak {
        let m = material;
        DanylenkoMykulyak {
            radius: m.radius,
            hertz: self
                .hertz_constant
                .value(m.youngs_modulus, m.poisson_ratio, m.radius),
            plastic_limit: self.p_pl,
            memory: self.memory,
        }
    }
}

impl Default for Contact {
    fn default() -> Self {
        Contact {
            law: LawName::DanylenkoMykulyak,
            p_pl: f64::INFINITY,
            hertz_constant: HertzConstant::Paper,
            shear_stiffness: 2.7e6,
            friction: 0.1,
            memory: true,
            tables: Tables::default(),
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

/// `[piston]`: the load of eq. (10).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Piston {
    /// Amplitude f_0 (N).
    pub f0: f64,
    /// Load duration t_max (s).
    pub t_max: f64,
    /// Piston mass M (kg); the paper does not give it. `"auto"`: one row of elements across
    /// the box, `floor(W/2r)·m`.
    pub mass: Setting,
}

impl Default for Piston {
    fn default() -> Self {
        Piston {
            f0: 2.0e5,
            t_max: 2.2e-3,
            mass: Setting::Auto,
        }
    }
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
enum SettingText {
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

/// `p_pl`: a number, TOML's `inf`, or the string `"inf"`.
fn plastic_limit<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    match SettingText::deserialize(deserializer)? {
        SettingText::Number(v) => Ok(v),
        SettingText::Word(w) if w == "inf" || w == "infinity" => Ok(f64::INFINITY),
        SettingText::Word(w) => Err(serde::de::Error::custom(format!(
            "expected a pressure in Pa or \"inf\", found \"{w}\""
        ))),
    }
}

impl Scene {
    /// Reads a scene from TOML text, applies the overrides and validates it. `source` names the
    /// text in errors. Keys left out take their defaults (the paper's constants):
    ///
    /// ```
    /// use dem2d::scene::Scene;
    ///
    /// let text = "version = 1\n[contact]\np_pl = 3.0e9\n[packing]\ncount = 200\n";
    /// let scene = Scene::from_toml(text, "inline", &["contact.friction=0".into()])?;
    /// assert_eq!(scene.contact.p_pl, 3.0e9);
    /// assert_eq!(scene.contact.friction, 0.0);
    /// assert_eq!(scene.material.youngs_modulus, 2.0e10);
    ///
    /// let bad = Scene::from_toml("version = 1\n[material]\npoisson_ratio = 0.7\n", "inline", &[]);
    /// let message = bad.unwrap_err().to_string();
    /// assert!(message.starts_with("inline: material.poisson_ratio"), "{message}");
    /// # Ok::<(), dem2d::scene::InputError>(())
    /// ```
    pub fn from_toml(text: &str, source: &str, overrides: &[String]) -> Result<Self, InputError> {
        let mut table: toml::Table = toml::from_str(text)
            .map_err(|e| InputError::new(source, "syntax", one_line(&e.to_string())))?;
        Self::from_table(&mut table, source, overrides)
    }

    /// The default scene (the paper's printed constants) with the overrides applied.
    pub fn with_overrides(overrides: &[String]) -> Result<Self, InputError> {
        let mut table = toml::Table::try_from(Scene::default())
            .expect("the default scene serializes to a table");
        Self::from_table(&mut table, "--set", overrides)
    }

    fn from_table(
        table: &mut toml::Table,
        source: &str,
        overrides: &[String],
    ) -> Result<Self, InputError> {
        for setting in overrides {
            apply_override(table, setting)?;
        }
        check_contact_keys(table).map_err(|(key, message)| {
            let overridden = overrides
                .iter()
                .any(|o| overrides::setting_key(o).starts_with(&key));
            InputError::new(if overridden { "--set" } else { source }, &key, message)
        })?;
        let scene: Scene = table.clone().try_into().map_err(|e: toml::de::Error| {
            let message = one_line(&e.to_string());
            // The parser names the key as "in `section.key`": add what it allows.
            let allowed = message
                .rsplit_once("in `")
                .and_then(|(_, rest)| rest.split_once('`'))
                .and_then(|(key, _)| validate::allowed(key));
            // A key or value that came from the command line is the command line's fault; the
            // keys the parser lists as expected say nothing of where the fault is.
            let subject = match message.split_once(", expected one of ") {
                Some((head, list)) => {
                    let place = list.rfind(" in `").map_or("", |at| &list[at..]);
                    format!("{head}{place}")
                }
                None => message.clone(),
            };
            let from_command_line = overrides.iter().any(|o| {
                o.split_once('=').is_some_and(|(key, _)| {
                    let key = key.trim();
                    let last = key.rsplit('.').next().unwrap_or(key);
                    subject.contains(&format!("`{key}`")) || subject.contains(&format!("`{last}`"))
                })
            });
            InputError {
                origin: if from_command_line { "--set" } else { source }.to_string(),
                message: match allowed {
                    Some(allowed) => format!("{message}; allowed: {allowed}"),
                    None => message,
                },
            }
        })?;
        // A value out of range that came from the command line is the command line's fault.
        scene.validate(source).map_err(|e| {
            let key = e.message.split(':').next().unwrap_or("");
            let overridden = overrides.iter().any(|o| overrides::setting_key(o) == key);
            if overridden {
                InputError {
                    origin: "--set".into(),
                    ..e
                }
            } else {
                e
            }
        })?;
        Ok(scene)
    }

    /// Checks every key's range; `source` names the scene in the error. Scenes read from TOML
    /// are checked as they are read, scenes built in code when they are resolved.
    pub fn validate(&self, source: &str) -> Result<(), InputError> {
        validate::check(self).map_err(|(key, range)| InputError::new(source, key, range))
    }

    /// Loads a named experiment (`experiments/NAME.toml`) or a path to a TOML file.
    pub fn load(name_or_path: &str, overrides: &[String]) -> Result<(Self, PathBuf), InputError> {
        let path = resolve(name_or_path);
        let text = std::fs::read_to_string(&path).map_err(|e| InputError {
            origin: path.display().to_string(),
            message: format!("cannot read the scene: {e}"),
        })?;
        let scene = Self::from_toml(&text, &path.display().to_string(), overrides)?;
        Ok((scene, path))
    }

    /// The contact law this scene's constants define, compiled for the engines.
    pub fn contact_law(&self) -> Law {
        Law::builtin(self.normal_law(), self.material.radius, self.tangential())
    }

    /// The normal law `contact.law` names, with its constants.
    pub fn normal_law(&self) -> Builtin {
        let m = &self.material;
        let elements = Elements {
            youngs_modulus: m.youngs_modulus,
            poisson_ratio: m.poisson_ratio,
            radius: m.radius,
            mass: self.inertia().mass,
        };
        Builtin::of(
            self.contact.law,
            self.contact.paper_law(m),
            &self.contact.tables,
            &elements,
        )
    }

    /// The tangential springs' constants.
    pub fn tangential(&self) -> Tangential {
        Tangential {
            shear_stiffness: self.contact.shear_stiffness,
            friction: self.contact.friction,
            wall_friction: self.walls.friction,
        }
    }

    /// The engine settings for time step `dt`. The candidate margin (Verlet skin of the
    /// reference engine, prediction distance of Rapier's) is 0.2·r; a pair counts as loaded once
    /// its F_n exceeds 10⁻⁶·f0 (the deposition leaves about as many pairs touching at forces of
    /// 10⁻¹³ N as there are elements); `run.threads = "auto"` is the machine's cores.
    pub fn engine_settings(&self, dt: f64) -> Settings {
        Settings {
            dt,
            margin: 0.2 * self.material.radius,
            max_approach_over_r: self.run.max_approach_over_r,
            loaded_force: 1e-6 * self.piston.f0,
            threads: match self.run.threads {
                Setting::Value(n) => n as usize,
                Setting::Auto => std::thread::available_parallelism().map_or(1, |n| n.get()),
            },
        }
    }

    /// The engine `run.engine` names, with its own settings (`run.rapier_response`,
    /// `run.rapier_pipeline`).
    pub fn engine_choice(&self) -> Choice {
        match self.run.engine {
            EngineKind::Reference => Choice::Reference,
            EngineKind::Rapier => Choice::Rapier(Options {
                response: self.run.rapier_response,
                pipeline: self.run.rapier_pipeline,
            }),
        }
    }

    /// Mass and moment of inertia of one element (docs/model.md §1).
    pub fn inertia(&self) -> Inertia {
        let m = &self.material;
        let r = m.radius;
        match m.shape {
            Shape::Sphere => {
                let mass = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3) * m.density;
                Inertia {
                    mass,
                    moment: 0.4 * mass * r * r,
                }
            }
            Shape::Disc => {
                let mass = std::f64::consts::PI * r * r * m.density * m.thickness.or(2.0 * r);
                Inertia {
                    mass,
                    moment: 0.5 * mass * r * r,
                }
            }
        }
    }

    /// The scene as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a scene serializes to TOML")
    }
}

/// `NAME` → `experiments/NAME.toml` in the working directory if there is one, else the built-in
/// experiment of the source tree the binary was built from; a path to a TOML file as it is.
fn resolve(name_or_path: &str) -> PathBuf {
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

/// A multi-line parser message folded onto one line.
/// A parser's message on one line: its lines joined without the source excerpt's markers, each
/// cut to [`MESSAGE_LINE`] characters (a 200 KB line of a scene file is not quoted whole).
fn one_line(message: &str) -> String {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_round_trip_through_toml() {
        let scene = Scene::default();
        let again = Scene::from_toml(&scene.to_toml(), "test", &[]).unwrap();
        assert_eq!(scene, again);
        assert!(scene.to_toml().contains("p_pl = inf"));
    }

    #[test]
    fn paper_mass_matches_model_scale() {
        // docs/model.md §8: m ≈ 0.0327 kg.
        let m = Scene::default().inertia().mass;
        assert!((m / 0.0327 - 1.0).abs() < 1e-3, "{m}");
    }

    #[test]
    fn unknown_key_is_named() {
        let err = Scene::with_overrides(&["contact.frction=0.2".into()]).unwrap_err();
        assert!(err.message.contains("frction"), "{err}");
        assert!(err.message.contains("contact"), "{err}");
    }

    #[test]
    fn inf_is_accepted_as_word_and_number() {
        for text in ["inf", "\"inf\""] {
            let scene = Scene::with_overrides(&[format!("contact.p_pl={text}")]).unwrap();
            assert_eq!(scene.contact.p_pl, f64::INFINITY);
        }
    }
}
