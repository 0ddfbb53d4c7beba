//! `dem2d run`: the piston experiment on a scene, into a run folder.

use std::path::Path;

use dem2d::engine::EngineKind;
use dem2d::output::folder::default_folder;
use dem2d::output::observers::run_folder;
use dem2d::run::{StopReason, Summary};
use dem2d::scene::{engine_setting, Resolved, Scene};

use super::{print_outcome, Failure, RunOptions};
use dem2d::run::interrupt::Cancel;

#[derive(clap::Args)]
pub(super) struct Run {
    /// A named experiment (see `dem2d list`) or a path to a scene file.
    #[arg(default_value = "paper-steel")]
    scene: String,
    /// The engine (same as --set run.engine=...).
    #[arg(long, value_enum)]
    engine: Option<EngineKind>,
    #[command(flatten)]
    options: RunOptions,
}

impl Run {
    pub(super) fn execute(self, cancel: &Cancel) -> Result<(), Failure> {
        let RunOptions {
            mut set,
            out,
            quiet,
        } = self.options;
        set.extend(self.engine.map(engine_setting));
        let (loaded, path) = Scene::load(&self.scene, &set)?;
        let out = out.unwrap_or_else(|| default_folder(&path, ""));
        let resolved = Resolved::new(&loaded, &path)?;
        let summary = run_folder(&resolved, &out, !quiet, &mut [], cancel)?;
        run_outcome(&summary, &out)
    }
}

/// Prints a run's summary; the run's own stop reason decides the failure.
pub(super) fn run_outcome(summary: &Summary, out: &Path) -> Result<(), Failure> {
    let stop = &summary.stop_reason;
    for warning in &summary.warnings {
        tell!("warning: {warning}");
    }
    match print_outcome(summary, stop.completed(), &stop.to_string(), out) {
        Err(Failure::Unstable(message)) if *stop != StopReason::Interrupted => {
            Err(Failure::UnstableRun(message))
        }
        printed => printed,
    }
}
