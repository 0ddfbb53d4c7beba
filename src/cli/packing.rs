//! `dem2d packing`: a scene's initial packing written as a CSV of centres (and radii, for a
//! polydisperse one), and drawn as its discs.

use std::path::PathBuf;

use dem2d::scene::packing::write_file;
use dem2d::scene::{Resolved, Scene};

use super::Failure;

#[derive(clap::Args)]
pub(super) struct Packing {
    /// A named experiment (see `dem2d list`) or a path to a scene file.
    #[arg(default_value = "paper-steel")]
    scene: String,
    /// Override a scene key, e.g. packing.seed=7 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// The CSV file to write.
    #[arg(long)]
    out: PathBuf,
    /// Also draw the packing's discs into this SVG file.
    #[arg(long)]
    svg: Option<PathBuf>,
}

impl Packing {
    pub(super) fn execute(self) -> Result<(), Failure> {
        let (loaded, path) = Scene::load(&self.scene, &self.set)?;
        let resolved = Resolved::new(&loaded, &path)?;
        let out = &self.out;
        write_file(out, &resolved.centres, &resolved.radii)
            .map_err(|e| Failure::Output(format!("cannot write {}: {e}", out.display())))?;
        if let Some(svg) = &self.svg {
            let width = resolved.scene.packing.width;
            let drawing =
                dem2d::output::packing::svg(&resolved.centres, resolved.radii(), width, 800.0);
            std::fs::write(svg, drawing)
                .map_err(|e| Failure::Output(format!("cannot write {}: {e}", svg.display())))?;
            tell!("drew the packing into {}", svg.display());
        }
        tell!(
            "wrote {} centres to {}",
            resolved.centres.len(),
            out.display()
        );
        Ok(())
    }
}
