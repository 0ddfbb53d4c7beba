//! `checkpoint.bin` in a run folder: the run loop's [`CheckpointSink`] that keeps the last
//! checkpoint in a file, written whole or not at all, and its reading back for a resume. The
//! format is [`crate::run::checkpoint`].

use std::path::{Path, PathBuf};

use crate::report::whole::write_whole;
use crate::run::checkpoint::{from_bytes, to_bytes, Checkpoint};
use crate::run::{CheckpointSink, OutputError};
use crate::scene::{InputError, Scene};

/// The checkpoint's name in a run folder.
pub const FILE: &str = "checkpoint.bin";

/// The checkpoint file of a run folder.
pub struct CheckpointFile {
    path: PathBuf,
    every: Option<u64>,
}

impl CheckpointFile {
    /// `checkpoint.bin` in folder `dir`, a checkpoint every `every` steps (`None`: only at the
    /// end and when interrupted).
    pub fn new(dir: &Path, every: Option<u64>) -> Self {
        CheckpointFile {
            path: dir.join(FILE),
            every,
        }
    }
}

impl CheckpointSink for CheckpointFile {
    fn every(&self) -> Option<u64> {
        self.every
    }

    fn keep(&mut self, checkpoint: &Checkpoint) -> Result<(), OutputError> {
        write_whole(&self.path, &to_bytes(checkpoint))
            .map_err(|(path, e)| OutputError::new(&path, e))
    }

    fn name(&self) -> String {
        self.path.display().to_string()
    }
}

/// Reads the checkpoint at `path` and checks that it belongs to this program and to `scene`.
pub fn read(path: &Path, scene: &Scene) -> Result<Checkpoint, InputError> {
    let origin = path.display().to_string();
    let bytes = std::fs::read(path)
        .map_err(|e| InputError::new(&origin, "checkpoint", format!("cannot be read: {e}")))?;
    from_bytes(&bytes, &origin, scene)
}
