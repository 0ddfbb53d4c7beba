//! Checkpoints: `checkpoint.bin` in a run folder, the complete state of a run, from which
//! `dem2d resume` continues as if the run had never stopped (docs/design.md §7).
//!
//! A checkpoint holds the engine's whole state ([`EngineState`]: every element's position,
//! velocity, angle, spin and force, the piston, every pair's memory, the dormant ones and the
//! springs included, the ledger's accumulators, the step count and the engine's own candidate
//! lists and skin), the run loop's running figures and averages, the packing's initial centres
//! (so that a resume needs neither the deposition nor the packing file), and what each observer
//! needs to carry on (the lengths of the files it appends to, what it keeps in memory). It is taken
//! after a step's state is complete and before that step's row, so a resumed run begins by
//! recording the row of the step it was taken in, exactly as the uninterrupted run did. The
//! Rapier engine rebuilds its world from the scene and moves the bodies to the saved state.
//!
//! The file starts with a header (a magic string, the format number [`FORMAT`] and the program's
//! version); a checkpoint of another format or another program version is refused, as is one of
//! another scene (only `run.t_end`, `run.checkpoint_interval` and `run.threads` may change on
//! resume). The body
//! is `postcard` (serde, binary, f64 stored as its eight bytes: exact, and 16–40 bytes per
//! element and pair where JSON would take a hundred). The file ends with the CRC-32 (IEEE) of
//! everything before it, four bytes little-endian: a flipped bit, a torn or a spliced file is
//! refused as damaged, where postcard alone would read most such bodies as another valid state
//! (a flipped bit of an f64 is another f64). CRC-32 detects every error of one burst up to 32
//! bits long, and misses other damage with probability 2⁻³². This module is the format; the file
//! a run folder keeps, written whole or not at all, is [`crate::output::checkpoints`].

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::figures::SavedFigures;
use super::{OutputError, Readings};
use crate::engine::EngineState;
use crate::scene::{InputError, Scene};

/// The format of the checkpoint's body; raised whenever what it holds changes.
pub const FORMAT: u32 = 5;
/// The first field of every checkpoint.
const MAGIC: &str = "dem2d checkpoint";
/// Bytes of the checksum that ends the file.
const CHECKSUM_BYTES: usize = 4;

#[derive(Serialize, Deserialize)]
struct Header {
    magic: String,
    format: u32,
    program: String,
}

/// The run loop's running figures: the averages, the energy bookkeeping and the P(ε) figures.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunState {
    /// The averages and the energy bookkeeping.
    pub readings: Readings,
    /// Figures of the raw pressure.
    pub figures: SavedFigures,
    /// Figures of the averaged pressure.
    pub averaged: SavedFigures,
    /// Wall-clock seconds of stepping so far.
    pub wall_seconds: f64,
    /// The step's reason as the run first resolved it (a resumed run's `scene.toml` gives the
    /// step as a value).
    pub dt_reason: String,
    /// Whether that step was the automatic one.
    pub dt_automatic: bool,
    /// The packing's centres at t = 0 (m): the initial piston height and the strain are read
    /// against them, and a resumed run needs no packing file.
    pub initial_centres: Vec<[f64; 2]>,
    /// The elements' radii of a polydisperse packing (m); empty for one size.
    pub initial_radii: Vec<f64>,
    /// What the settling phase came to, when the scene had one.
    pub settled: Option<crate::scene::settle::Settled>,
}

/// The complete state of a run.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Checkpoint {
    /// The resolved scene's TOML.
    pub scene: String,
    /// The engine's state.
    pub engine: EngineState,
    /// The run loop's.
    pub run: RunState,
    /// Each observer's, in the order of the run's observers.
    pub observers: Vec<Vec<u8>>,
}

/// `value` in the checkpoint's encoding.
pub fn encode<T: Serialize>(value: &T) -> Vec<u8> {
    postcard::to_stdvec(value).expect("a checkpoint's state serializes")
}

/// A value [`encode`] gave; `path` names the checkpoint in the error.
pub fn decode<T: DeserializeOwned>(bytes: &[u8], path: &Path) -> Result<T, OutputError> {
    postcard::from_bytes(bytes).map_err(|e| {
        OutputError::new(
            path,
            std::io::Error::other(format!("a damaged checkpoint: {e}")),
        )
    })
}

/// `checkpoint` as the bytes of a checkpoint file: the header, the body and the checksum.
pub fn to_bytes(checkpoint: &Checkpoint) -> Vec<u8> {
    let mut bytes = encode(&Header {
        magic: MAGIC.into(),
        format: FORMAT,
        program: env!("CARGO_PKG_VERSION").into(),
    });
    bytes.extend(encode(checkpoint));
    let checksum = crc32fast::hash(&bytes);
    bytes.extend(checksum.to_le_bytes());
    bytes
}

/// The checkpoint in `bytes` ([`to_bytes`]), read from `origin`, checked to belong to this
/// program and to `scene` (up to `run.t_end`, `run.checkpoint_interval` and `run.threads`).
pub fn from_bytes(bytes: &[u8], origin: &str, scene: &Scene) -> Result<Checkpoint, InputError> {
    let refuse = |message: String| InputError::new(origin, "checkpoint", message);
    let (header, body) = postcard::take_from_bytes::<Header>(bytes)
        .ok()
        .filter(|(h, _)| h.magic == MAGIC)
        .ok_or_else(|| refuse("is not a dem2d checkpoint".into()))?;
    if header.format != FORMAT || header.program != env!("CARGO_PKG_VERSION") {
        return Err(refuse(format!(
            "was written in format {} by dem2d {}; this is format {FORMAT}, dem2d {}: rerun the \
             scene with this version",
            header.format,
            header.program,
            env!("CARGO_PKG_VERSION")
        )));
    }
    let damaged = |what: &str| refuse(format!("is damaged: {what}; rerun the scene"));
    let Some(split) = bytes.len().checked_sub(CHECKSUM_BYTES) else {
        return Err(damaged("it is shorter than its checksum"));
    };
    let (content, checksum) = bytes.split_at(split);
    let checksum = u32::from_le_bytes(checksum.try_into().expect("four bytes"));
    if crc32fast::hash(content) != checksum {
        return Err(damaged(
            "its checksum does not match its content (a changed or missing byte)",
        ));
    }
    let body = content
        .get(bytes.len() - body.len()..)
        .ok_or_else(|| damaged("its header runs into its checksum"))?;
    let checkpoint: Checkpoint = postcard::from_bytes(body).map_err(|e| damaged(&e.to_string()))?;
    let mut saved = Scene::from_toml(&checkpoint.scene, origin, &[])?;
    saved.run.t_end = scene.run.t_end;
    saved.run.checkpoint_interval = scene.run.checkpoint_interval;
    saved.run.threads = scene.run.threads;
    // Where the scene came from names it and changes nothing computed (a resume's overrides
    // add to it).
    saved.derived_from = scene.derived_from.clone();
    let (theirs, ours) = (settings(&saved), settings(scene));
    let keys: BTreeSet<&String> = theirs.keys().chain(ours.keys()).collect();
    let none = String::from("nothing");
    let differences: Vec<String> = keys
        .into_iter()
        .filter(|key| theirs.get(*key) != ours.get(*key))
        .map(|key| {
            let (was, is) = (
                theirs.get(key).unwrap_or(&none),
                ours.get(key).unwrap_or(&none),
            );
            format!("{key} is {was} there, {is} here")
        })
        .collect();
    if !differences.is_empty() {
        let shown = differences.len().min(3);
        let more = match differences.len() - shown {
            0 => String::new(),
            n => format!(" and {n} more"),
        };
        return Err(refuse(format!(
            "belongs to another scene: {}{more}; only run.t_end, run.checkpoint_interval and \
             run.threads may \
             change on resume",
            differences[..shown].join(", ")
        )));
    }
    Ok(checkpoint)
}

/// Every key of `scene`, as `section.key`, with its value.
fn settings(scene: &Scene) -> BTreeMap<String, String> {
    let table = toml::Table::try_from(scene).expect("a scene serializes to a table");
    let mut settings = BTreeMap::new();
    for (section, value) in &table {
        match value {
            toml::Value::Table(keys) => settings.extend(
                keys.iter()
                    .map(|(key, v)| (format!("{section}.{key}"), v.to_string())),
            ),
            other => {
                settings.insert(section.clone(), other.to_string());
            }
        }
    }
    settings
}
