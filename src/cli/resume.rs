//! `dem2d resume`: a stopped run continued from the checkpoint in its folder.

use std::path::PathBuf;

use dem2d::output::observers::resume_folder;

use super::run::run_outcome;
use super::Failure;
use dem2d::run::interrupt::Cancel;

#[derive(clap::Args)]
pub(super) struct Resume {
    /// The run folder.
    dir: PathBuf,
    /// Change run.t_end, run.checkpoint_interval or run.threads, e.g. run.t_end=5e-3.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

impl Resume {
    pub(super) fn execute(self, cancel: &Cancel) -> Result<(), Failure> {
        let summary = resume_folder(&self.dir, &self.set, !self.quiet, cancel)?;
        run_outcome(&summary, &self.dir)
    }
}
