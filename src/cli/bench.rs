//! `dem2d bench`: the speed of an engine on the elastic frictional piston scene.

use dem2d::engine::EngineKind;
use dem2d::studies::bench::bench;

use super::{emit_json, Failure};

#[derive(clap::Args)]
pub(super) struct Bench {
    /// The engine.
    #[arg(long, value_enum, default_value = "rapier")]
    engine: EngineKind,
    /// Number of elements.
    #[arg(long, default_value_t = 10_500, value_parser = clap::value_parser!(u64).range(2..=10_000_000))]
    count: u64,
    /// Steps to time.
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u64).range(1..=100_000_000))]
    steps: u64,
    /// Threads of the force pass (same as --set run.threads=N; default: the cores).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    threads: Option<u32>,
    /// Override a scene key, e.g. packing.kind="lattice" (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

impl Bench {
    pub(super) fn execute(self) -> Result<(), Failure> {
        let report = bench(&dem2d::studies::bench::Bench {
            engine: self.engine,
            count: self.count as usize,
            steps: self.steps,
            threads: self.threads,
            overrides: self.set,
        })?;
        let printed = emit_json(&report);
        if !report.stop_reason.completed() {
            return Err(Failure::Unstable(report.stop_reason.to_string()));
        }
        printed
    }
}
