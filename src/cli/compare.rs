//! `dem2d compare`: both engines on the same scene and seed, and their agreement.

use dem2d::output::folder::default_folder;
use dem2d::scene::{Resolved, Scene};
use dem2d::studies::compare::compare;

use super::{print_outcome, Failure, RunOptions};
use dem2d::run::interrupt::Cancel;

#[derive(clap::Args)]
pub(super) struct Compare {
    /// A named experiment (see `dem2d list`) or a path to a scene file.
    #[arg(default_value = "small")]
    scene: String,
    #[command(flatten)]
    options: RunOptions,
}

impl Compare {
    pub(super) fn execute(self, cancel: &Cancel) -> Result<(), Failure> {
        let RunOptions { set, out, quiet } = self.options;
        let (loaded, path) = Scene::load(&self.scene, &set)?;
        let out = out.unwrap_or_else(|| default_folder(&path, "-compare"));
        let resolved = Resolved::new(&loaded, &path)?;
        let comparison = compare(&resolved, &out, !quiet, cancel)?;
        let stopped: Vec<String> = [
            ("reference", &comparison.reference),
            ("rapier", &comparison.rapier),
        ]
        .iter()
        .filter(|(_, run)| !run.stop_reason.completed())
        .map(|(engine, run)| format!("the {engine} engine stopped: {}", run.stop_reason))
        .collect();
        print_outcome(
            &comparison,
            comparison.completed(),
            &stopped.join("; "),
            &out,
        )
    }
}
