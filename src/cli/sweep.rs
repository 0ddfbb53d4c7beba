//! `dem2d sweep`: one scene key over several values and packings, the runs in parallel; or the
//! completion of an interrupted sweep (`--resume DIR`).

use std::path::{Path, PathBuf};

use dem2d::engine::EngineKind;
use dem2d::scene::{engine_setting, Scene, MAX_SEEDS};
use dem2d::studies::sweep::{members, resume, sweep, Definition, Outcome, Shard};

use super::{execution, Failure, RunOptions};
use dem2d::run::interrupt::Cancel;

#[derive(clap::Args)]
pub(super) struct Sweep {
    /// A named experiment (see `dem2d list`) or a path to a scene file.
    #[arg(default_value = "paper-steel")]
    scene: String,
    /// The scene key to sweep, e.g. contact.p_pl (default: the scene's [sweep] table).
    #[arg(long)]
    key: Option<String>,
    /// Its values, comma-separated; inf is a value.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    values: Vec<String>,
    /// Packings per value (seeds packing.seed, packing.seed + 1, …).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_SEEDS)))]
    seeds: Option<u32>,
    /// The engine (same as --set run.engine=...).
    #[arg(long, value_enum)]
    engine: Option<EngineKind>,
    /// Runs at a time (default: the number of cores).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    jobs: Option<u32>,
    /// Run only the K-th of N slices of the sweep, e.g. 2/8; join them with dem2d merge.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Complete the interrupted or killed sweep in folder DIR (what it sweeps is read from
    /// its sweep.toml): completed runs are kept, interrupted ones resumed, the rest run.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["key", "values", "seeds", "engine", "shard", "set", "out"])]
    resume: Option<PathBuf>,
    #[command(flatten)]
    options: RunOptions,
}

impl Sweep {
    pub(super) fn execute(self, cancel: &Cancel) -> Result<(), Failure> {
        let RunOptions {
            mut set,
            out,
            quiet,
        } = self.options;
        let execution = execution(self.jobs, quiet, cancel);
        if let Some(dir) = self.resume {
            let (definition, members, shard) = resume(&dir)?;
            let outcome = sweep(&definition, &members, shard, &dir, true, &execution)?;
            return sweep_outcome(&outcome, &dir);
        }
        set.extend(self.engine.map(engine_setting));
        let (loaded, path) = Scene::load(&self.scene, &set)?;
        let shard = self
            .shard
            .as_deref()
            .map_or(Ok(Shard::WHOLE), Shard::parse)?;
        let definition = Definition::asked(
            &path,
            &loaded,
            set,
            self.key,
            self.values,
            self.seeds,
            shard,
        )?;
        let out = out.unwrap_or_else(|| definition.default_out(shard));
        let members = members(&definition)?;
        let outcome = sweep(&definition, &members, shard, &out, false, &execution)?;
        sweep_outcome(&outcome, &out)
    }
}

/// Says where a sweep went; a sweep with a run that did not complete is a failure.
pub(super) fn sweep_outcome(outcome: &Outcome, out: &Path) -> Result<(), Failure> {
    let runs = outcome.rows.len();
    if outcome.failed == 0 {
        tell!("wrote {} ({runs} runs)", out.join("sweep.csv").display());
        return Ok(());
    }
    Err(Failure::Unstable(format!(
        "{} of {runs} runs did not complete; their rows in {} say why",
        outcome.failed,
        out.join("sweep.csv").display()
    )))
}
