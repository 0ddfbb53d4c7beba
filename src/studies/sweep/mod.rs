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
//! max_energy_error, peak_pressure_avg, strain_at_peak_avg, wall_seconds,
//! particle_steps_per_second, version, commit, scene_hash, folder`.
//!
//! A granular run is chaotic, so a single run is one sample: with several seeds
//! `sweep-mean.csv` gives, per value, the mean and the sample standard deviation of every figure
//! over the completed runs. A run that stops keeps its row, with its reason. A shard (`K/N`) runs
//! the members whose position in the sweep is K − 1 modulo N; [`merge`] joins shards into the
//! table the whole sweep would have written (timing columns aside, which measure the machine).
//! `sweep.toml` records what was swept, so that only shards of one sweep are joined, and so that
//! [`resume`] can complete an interrupted or killed sweep. `sweep.csv` is rewritten as each
//! member finishes; an interrupted sweep's rows, figures and `trends.md` say that it was.
//!
//! * [`row`]: a row of `sweep.csv` and the figures it holds;
//! * [`run`]: the members on their threads, and the completion of an interrupted sweep;
//! * [`tables`]: `sweep.csv`, `sweep-mean.csv` and the trends;
//! * [`figures`]: the overlaid P(ε) and the energy panels;
//! * [`merge`]: shards joined.

mod figures;
mod merge;
mod row;
mod run;
mod tables;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::output::folder::default_folder;
use crate::scene::{setting_key, InputError, Resolved, Scene};

pub use self::merge::{merge, MergeError};
pub use self::row::{figure_index, figures, header, Figure, Measured, Provenance, Row, NOT_RUN};
pub use self::run::{resume, sweep, Outcome};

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
