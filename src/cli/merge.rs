//! `dem2d merge`: the folders of sweep shards joined into one sweep folder.

use std::path::PathBuf;

use dem2d::studies::sweep::{merge, MergeError};

use super::sweep::sweep_outcome;
use super::Failure;

#[derive(clap::Args)]
pub(super) struct Merge {
    /// The shard folders.
    #[arg(required = true)]
    shards: Vec<PathBuf>,
    /// The folder of the joined sweep.
    #[arg(long)]
    out: PathBuf,
}

impl Merge {
    pub(super) fn execute(self) -> Result<(), Failure> {
        let outcome = merge(&self.shards, &self.out).map_err(|e| match e {
            MergeError::Input(e) => Failure::Input(e),
            MergeError::Output(e) => Failure::Output(e.to_string()),
        })?;
        sweep_outcome(&outcome, &self.out)
    }
}
