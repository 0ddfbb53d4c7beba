//! Frames of the whole state at a fixed interval of simulated time, each a few files in a
//! folder of the run: the VTK frames ([`super::vtk`]) and the CSV dumps ([`super::dumps`]) are
//! two [`Snapshot`] formats under one cadence. Frame 0 is the initial state; frame k is written
//! after the steps that make k intervals; a resumed run takes back the frames its checkpoint
//! knew and removes the ones written after it.

use std::path::{Path, PathBuf};

use crate::engine::Core;
use crate::run::checkpoint::{decode, encode};
use crate::run::row::Row;
use crate::run::{Context, Observer, OutputError, Summary};

/// A format of frames: the files of one frame, and the index of them all.
pub trait Snapshot {
    /// The files of a frame, each `PART_NNNNN.EXTENSION`.
    const PARTS: &'static [&'static str];
    /// Their extension.
    const EXTENSION: &'static str;
    /// The bytes of each part of the frame of `core`, in the order of [`Self::PARTS`].
    fn files(&self, core: &Core) -> Vec<Vec<u8>>;
    /// Writes the index of the frames at `times` (the collection, the table of files).
    fn index(&self, run_dir: &Path, times: &[f64]) -> Result<(), OutputError>;
}

/// `PART_NNNNN.EXTENSION`.
pub fn file_name<S: Snapshot>(part: &str, index: usize) -> String {
    format!("{part}_{index:05}.{}", S::EXTENSION)
}

/// Writes the frames of format `S` into `dir/folder/` every `every` steps.
pub struct Snapshots<S> {
    run_dir: PathBuf,
    folder: PathBuf,
    every: u64,
    format: S,
    times: Vec<f64>,
}

impl<S: Snapshot> Snapshots<S> {
    /// Frames in `format` into `dir/folder/` every `interval` (s) at step `dt`, at least every
    /// step.
    pub fn new(dir: &Path, folder: &str, interval: f64, dt: f64, format: S) -> Self {
        Snapshots {
            run_dir: dir.to_path_buf(),
            folder: dir.join(folder),
            every: ((interval / dt).round() as u64).max(1),
            format,
            times: Vec::new(),
        }
    }

    fn write(&mut self, core: &Core) -> Result<(), OutputError> {
        if self.times.is_empty() {
            std::fs::create_dir_all(&self.folder).map_err(|e| OutputError::new(&self.folder, e))?;
        }
        let index = self.times.len();
        for (part, bytes) in S::PARTS.iter().zip(self.format.files(core)) {
            let path = self.folder.join(file_name::<S>(part, index));
            std::fs::write(&path, bytes).map_err(|e| OutputError::new(&path, e))?;
        }
        self.times.push(core.time());
        Ok(())
    }
}

impl<S: Snapshot> Observer for Snapshots<S> {
    fn row(&mut self, row: &Row, core: &Core) -> Result<(), OutputError> {
        // The first row is the initial state: frame 0.
        if self.times.is_empty() && row.t == 0.0 {
            self.write(core)?;
        }
        Ok(())
    }

    fn step(&mut self, core: &Core) -> Result<(), OutputError> {
        if core.steps().is_multiple_of(self.every) {
            self.write(core)?;
        }
        Ok(())
    }

    fn save(&mut self) -> Result<Vec<u8>, OutputError> {
        Ok(encode(&self.times))
    }

    /// Takes back the frames written before the checkpoint and removes those written after.
    fn resume(&mut self, _run: &Context, saved: &[u8]) -> Result<(), OutputError> {
        self.times = decode(saved, &self.folder)?;
        let Ok(entries) = std::fs::read_dir(&self.folder) else {
            return Ok(());
        };
        let suffix = format!(".{}", S::EXTENSION);
        for entry in entries.flatten() {
            let later = entry
                .file_name()
                .to_str()
                .and_then(|name| {
                    let (part, rest) = name.split_once('_')?;
                    let index: usize = rest.strip_suffix(suffix.as_str())?.parse().ok()?;
                    S::PARTS.contains(&part).then_some(index)
                })
                .is_some_and(|index| index >= self.times.len());
            if later {
                std::fs::remove_file(entry.path())
                    .map_err(|e| OutputError::new(&entry.path(), e))?;
            }
        }
        Ok(())
    }

    fn finish(&mut self, _run: &Context, _summary: &Summary) -> Result<(), OutputError> {
        self.format.index(&self.run_dir, &self.times)
    }
}
