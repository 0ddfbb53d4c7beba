//! `dem2d bench`: the speed of an engine on the elastic frictional piston scene, phase by phase.
//!
//! The scene is `paper-steel` made elastic (`P_pl = ∞`, the Hertz law with the tangential spring
//! C_s = 2.7·10⁶ N/m and C_k = 0.1, as LAMMPS's `hertz/material` with `linear_history` computes
//! it) at dt = 5·10⁻⁷ s, the scene of `bench/lammps/`. `count` elements fill a box whose width
//! grows as √count (2 m at 10 500) so that the massif stays square, under the paper's load per
//! width. The run records no rows but the first and last and writes nothing; the report gives
//! particle-steps per second, the seconds of each phase ([`crate::engine::phases`]), and how a
//! step divides into the jobs the threads share and the part that runs on one.

use serde::Serialize;

use crate::engine::phases::Phases;
use crate::engine::EngineKind;
use crate::run::{run, RunError, StopReason};
use crate::scene::{setting_key, InputError, Resolved, Scene};

/// What to measure.
#[derive(Clone, Debug, PartialEq)]
pub struct Bench {
    /// The engine.
    pub engine: EngineKind,
    /// Number of elements.
    pub count: usize,
    /// Steps to time.
    pub steps: u64,
    /// Threads of the force pass (`run.threads`), if not the scene's.
    pub threads: Option<u32>,
    /// Further scene keys (`KEY=VALUE`), applied last.
    pub overrides: Vec<String>,
}

/// One phase of the report.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Phase {
    /// Seconds over the run.
    pub seconds: f64,
    /// Seconds per step.
    pub per_step: f64,
    /// Fraction of the summed phases.
    pub share: f64,
}

/// The report `dem2d bench` prints.
#[derive(Clone, Debug, Serialize)]
pub struct BenchReport {
    /// The engine.
    pub engine: EngineKind,
    /// Elements.
    pub elements: usize,
    /// Threads of the force pass.
    pub threads: usize,
    /// Steps timed.
    pub steps: u64,
    /// Time step (s).
    pub dt: f64,
    /// Wall-clock seconds of the stepping.
    pub wall_seconds: f64,
    /// elements × steps / wall_seconds.
    pub particle_steps_per_second: f64,
    /// wall_seconds / steps.
    pub seconds_per_step: f64,
    /// Candidate pairs, pairs (the law and the sums), walls, integration, checks.
    pub phases: std::collections::BTreeMap<&'static str, Phase>,
    /// Seconds a step in the jobs the threads share ([`Phases::shared`]; 0 on one thread).
    pub shared_per_step: f64,
    /// The rest of a step's wall time, on the calling thread alone: Amdahl's serial part
    /// (all of it on one thread).
    pub serial_per_step: f64,
    /// How the run ended.
    pub stop_reason: StopReason,
}

/// The keys the bench sets from its own flags, which `--set` may not change.
const FLAG_KEYS: [(&str, &str); 5] = [
    ("run.t_end", "--steps"),
    ("run.record_interval", "--steps"),
    ("packing.count", "--count"),
    ("run.threads", "--threads"),
    ("run.engine", "--engine"),
];

/// The bench scene for `bench`, resolved; a `--set` of a key the bench sets from its flags is
/// refused, naming the flag.
pub fn scene(bench: &Bench) -> Result<Resolved, InputError> {
    for setting in &bench.overrides {
        let key = setting_key(setting);
        if let Some((_, flag)) = FLAG_KEYS.iter().find(|(k, _)| *k == key) {
            return Err(InputError::new(
                "--set",
                key,
                format!("bench sets it from {flag}; use {flag} instead"),
            ));
        }
    }
    let width = 2.0 * (bench.count as f64 / 10_500.0).sqrt();
    let dt = 5.0e-7;
    let mut settings = vec![
        "contact.p_pl=inf".to_string(),
        format!("run.engine=\"{}\"", bench.engine),
        format!("packing.count={}", bench.count),
        format!("packing.width={width}"),
        format!("piston.f0={}", 1.0e5 * width),
        format!("run.dt={dt}"),
        format!("run.t_end={}", dt * bench.steps as f64),
        format!("run.record_interval={}", dt * bench.steps as f64),
    ];
    settings.extend(bench.threads.map(|n| format!("run.threads={n}")));
    settings.extend(bench.overrides.iter().cloned());
    let (scene, path) = Scene::load("paper-steel", &settings)?;
    Resolved::new(&scene, &path)
}

/// Runs the bench.
pub fn bench(bench: &Bench) -> Result<BenchReport, RunError> {
    let resolved = scene(bench)?;
    let summary = run(&resolved, &mut [])?;
    let p: Phases = summary.phase_seconds;
    let total = p.total().max(f64::MIN_POSITIVE);
    let steps = summary.steps.max(1) as f64;
    let phase = |seconds: f64| Phase {
        seconds,
        per_step: seconds / steps,
        share: seconds / total,
    };
    let phases = [
        ("candidates", p.candidates),
        ("pairs", p.pairs),
        ("walls", p.walls),
        ("integration", p.integration),
        ("checks", p.checks),
    ]
    .into_iter()
    .map(|(name, seconds)| (name, phase(seconds)))
    .collect();
    Ok(BenchReport {
        engine: summary.engine,
        elements: summary.elements,
        threads: resolved.engine_settings().threads,
        steps: summary.steps,
        dt: summary.dt,
        wall_seconds: summary.wall_seconds,
        particle_steps_per_second: summary.particle_steps_per_second,
        seconds_per_step: summary.wall_seconds / steps,
        phases,
        shared_per_step: p.shared / steps,
        serial_per_step: (summary.wall_seconds - p.shared) / steps,
        stop_reason: summary.stop_reason,
    })
}
