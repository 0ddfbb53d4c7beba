//! Scenes: the experiment files `experiments/NAME.toml` (docs/design.md §5), their defaults, `--set`
//! overrides and validation.
//!
//! Every default is the paper's value where the paper gives one; where it is silent the choice
//! is documented on the field. A scene is read into a TOML table, the `--set KEY=VALUE` overrides
//! are applied to that table, and the result is deserialized with unknown keys refused, then
//! validated: an error names the file, the key and the allowed range.
//!
//! * this module: the [`Scene`] and how it is loaded;
//! * `contact.rs`: `[contact]`, the law a scene selects and its constants;
//! * `tables.rs`: the other tables, `[material]` to `[sweep]`;
//! * `overrides.rs`: `--set KEY=VALUE`; `validate.rs`: the ranges; `experiments.rs`: the named
//!   experiments; `error.rs`: [`InputError`];
//! * [`packing`]: the initial packings; `resolve.rs`: the [`Resolved`] scene a run takes.

mod contact;
mod error;
mod experiments;
mod overrides;
pub mod packing;
mod resolve;
pub mod settle;
mod tables;
mod validate;
pub use validate::MAX_SEEDS;

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

pub use overrides::{apply_override, engine_setting, setting_key};
pub use resolve::Resolved;

use self::contact::check_contact_keys;
pub use self::contact::Contact;
pub use self::error::InputError;
pub use self::experiments::{experiment_dirs, experiments};
use self::experiments::{experiment_path, one_line};
pub use self::tables::{
    DerivedFrom, DriveKind, Material, Packing, PackingKind, PairSelection, Piston, Profile,
    RadiusDistribution, Record, Run, Setting, Settle, Shape, SweepSpec, Top, VtkFormat, Walls,
};

use crate::contact::laws::{Builtin, Elements};
use crate::contact::tangential::Tangential;
use crate::engine::rapier::Options;
use crate::engine::{Choice, EngineKind, Inertia, Law, Settings};

/// A scene: everything a run needs, all defaults resolved.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// File format version; must be 1.
    pub version: u32,
    /// One line saying what the scene is for.
    #[serde(default)]
    pub description: String,
    /// The acceleration of gravity `[g_x, g_y]` (m/s², e.g. `[0, -9.81]`) on the elements and
    /// the piston; none by default (the paper's experiment has none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity: Option<[f64; 2]>,
    /// A settling phase under gravity before the load; none by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settle: Option<Settle>,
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
    /// What the scene was made from; [`Scene::load`] fills it in.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub derived_from: Option<DerivedFrom>,
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            version: 1,
            description: String::new(),
            gravity: None,
            settle: None,
            material: Material::default(),
            contact: Contact::default(),
            walls: Walls::default(),
            piston: Piston::default(),
            packing: Packing::default(),
            run: Run::default(),
            record: Record::default(),
            sweep: None,
            derived_from: None,
        }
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

    /// Loads a named experiment (`experiments/NAME.toml`) or a path to a TOML file, and records
    /// in `derived_from` where from and with which overrides (added to those of a scene that
    /// was itself derived, a run folder's: [`DerivedFrom::record`]).
    pub fn load(name_or_path: &str, overrides: &[String]) -> Result<(Self, PathBuf), InputError> {
        let path = experiment_path(name_or_path);
        let text = std::fs::read_to_string(&path).map_err(|e| InputError {
            origin: path.display().to_string(),
            message: format!("cannot read the scene: {e}"),
        })?;
        let mut scene = Self::from_toml(&text, &path.display().to_string(), overrides)?;
        scene
            .derived_from
            .get_or_insert_with(|| DerivedFrom {
                scene: name_or_path.to_string(),
                set: Vec::new(),
            })
            .record(overrides);
        Ok((scene, path))
    }

    /// This scene with `overrides` applied and validated as `--set` applies them (errors
    /// name `--set`), recorded in `derived_from` when the scene has one.
    pub fn with_settings(&self, overrides: &[String]) -> Result<Self, InputError> {
        let mut scene = Self::from_toml(&self.to_toml(), "--set", overrides)?;
        if let Some(derived) = &mut scene.derived_from {
            derived.record(overrides);
        }
        Ok(scene)
    }

    /// The scene's name and overrides for a figure's title ([`DerivedFrom::label`]), or
    /// `(in memory)` for a scene built in code.
    pub fn label(&self) -> String {
        self.derived_from
            .as_ref()
            .map_or_else(|| "(in memory)".to_string(), DerivedFrom::label)
    }

    /// The contact law this scene's constants define, compiled for the engines, between
    /// elements of `material.radius`.
    pub fn contact_law(&self) -> Law {
        self.contact_law_of(None)
    }

    /// [`Scene::contact_law`] between elements of the `sizes` given, or of `material.radius`.
    pub fn contact_law_of(&self, sizes: Option<std::sync::Arc<crate::engine::Sizes>>) -> Law {
        Law::builtin(
            self.normal_law(),
            self.material.radius,
            self.tangential(),
            sizes,
        )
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
            local_damping: 0.0,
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
        self.inertia_of(self.material.radius)
    }

    /// Mass and moment of inertia of an element of the material of radius `r` (m): a disc's
    /// thickness is the material's whatever its radius (`auto`: the diameter of
    /// `material.radius`).
    pub fn inertia_of(&self, r: f64) -> Inertia {
        let m = &self.material;
        match m.shape {
            Shape::Sphere => {
                let mass = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3) * m.density;
                Inertia {
                    mass,
                    moment: 0.4 * mass * r * r,
                }
            }
            Shape::Disc => {
                let thickness = m.thickness.or(2.0 * m.radius);
                let mass = std::f64::consts::PI * r * r * m.density * thickness;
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

    /// The keys [`Scene::hash`] leaves out: how many threads step a run and how often it is
    /// checkpointed, which change no bit of its results (tests/threads.rs, tests/resume.rs), and
    /// what the scene was made from, which names it and changes nothing it computes.
    pub const UNHASHED: [&'static str; 3] =
        ["run.threads", "run.checkpoint_interval", "derived_from"];

    /// `sha256:` and the SHA-256 digest (hexadecimal) of the scene as TOML without the keys
    /// that change no bit of a run's results, [`Scene::UNHASHED`]: two runs of one hash are
    /// the same experiment, on however many threads and with whatever checkpoints.
    pub fn hash(&self) -> String {
        use sha2::{Digest, Sha256};
        let mut table = toml::Table::try_from(self).expect("a scene serializes to a table");
        for key in Self::UNHASHED {
            match key.split_once('.') {
                Some((section, name)) => {
                    if let Some(toml::Value::Table(section)) = table.get_mut(section) {
                        section.remove(name);
                    }
                }
                None => {
                    table.remove(key);
                }
            }
        }
        let text = toml::to_string(&table).expect("a table serializes to TOML");
        let digest = Sha256::digest(text.as_bytes());
        let hex: String = digest.iter().map(|byte| format!("{byte:02x}")).collect();
        format!("sha256:{hex}")
    }
}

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
    fn a_loaded_scene_is_named_by_where_it_came_from() {
        let set = ["contact.p_pl=1e9".to_string(), "record.png=true".into()];
        let (scene, _) = Scene::load("small", &set).unwrap();
        let derived = scene.derived_from.clone().unwrap();
        assert_eq!(derived.scene, "small");
        assert_eq!(derived.set, set);
        // The title leaves out what changes nothing computed; the hash leaves out the origin.
        assert_eq!(scene.label(), "small [contact.p_pl=1e9]");
        let mut elsewhere = scene.clone();
        elsewhere.derived_from = None;
        assert_eq!(scene.hash(), elsewhere.hash());
        assert_eq!(elsewhere.label(), "(in memory)");
        let path = DerivedFrom {
            scene: "/data/my-scene.toml".into(),
            set: vec![
                "run.threads=2".into(),
                "material.youngs_modulus=\"2e10\"".into(),
            ],
        };
        assert_eq!(path.label(), "my-scene [material.youngs_modulus=2e10]");
        let twice = [
            "contact.p_pl=1e9".into(),
            "run.t_end=1e-3".into(),
            "contact.p_pl=2e9".into(),
        ];
        let (scene, _) = Scene::load("small", &twice).unwrap();
        assert_eq!(
            scene.derived_from.unwrap().set,
            ["run.t_end=1e-3", "contact.p_pl=2e9"]
        );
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
