//! `dem2d report`: a folder's one-page HTML report ([`dem2d::report::page`]).

use std::path::PathBuf;

use super::Failure;

#[derive(clap::Args)]
pub(super) struct Report {
    /// A run, sweep, trade-off or comparison folder.
    dir: PathBuf,
}

impl Report {
    pub(super) fn execute(self) -> Result<(), Failure> {
        let path = dem2d::report::page::write(&self.dir)?;
        tell!("wrote {}", path.display());
        Ok(())
    }
}
