//! `dem2d tradeoff`: a scene at several multiples of its automatic time step on each engine.

use dem2d::engine::EngineKind;
use dem2d::scene::Scene;
use dem2d::studies::tradeoff::{tradeoff, Plan};

use super::{emit_json, execution, Failure, RunOptions};
use dem2d::run::interrupt::Cancel;

#[derive(clap::Args)]
pub(super) struct Tradeoff {
    /// A named experiment (see `dem2d list`) or a path to a scene file.
    #[arg(default_value = "small")]
    scene: String,
    /// Multiples of the automatic step, comma-separated; the finest is the reference.
    #[arg(long, value_delimiter = ',', required = true)]
    dt_factors: Vec<f64>,
    /// An engine (repeatable; default both).
    #[arg(long, value_enum)]
    engine: Vec<EngineKind>,
    /// Packings per factor.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    seeds: u32,
    /// Runs at a time (default: the number of cores).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    jobs: Option<u32>,
    #[command(flatten)]
    options: RunOptions,
}

impl Tradeoff {
    pub(super) fn execute(self, cancel: &Cancel) -> Result<(), Failure> {
        let RunOptions { set, out, quiet } = self.options;
        let (_, path) = Scene::load(&self.scene, &set)?;
        let engines = if self.engine.is_empty() {
            Plan::ENGINES.to_vec()
        } else {
            self.engine
        };
        let plan = Plan {
            scene: path,
            overrides: set,
            engines,
            factors: self.dt_factors,
            seeds: self.seeds,
        };
        let out = out.unwrap_or_else(|| plan.default_out());
        let (_, convergence, failed) = tradeoff(&plan, &out, &execution(self.jobs, quiet, cancel))?;
        let printed = emit_json(&convergence);
        if failed > 0 {
            return Err(Failure::Unstable(format!(
                "{failed} runs did not complete; their rows in the engines' sweep.csv under {} \
                 say why, and they are left out of tradeoff.csv",
                out.display()
            )));
        }
        printed?;
        tell!("wrote {}", out.join("tradeoff.csv").display());
        Ok(())
    }
}
