//! `dem2d compare`: both engines on the same scene and seed, and how far apart they end up.
//!
//! The scene is prepared once (same packing, same resolved step) and run by the reference
//! engine and by the Rapier engine into `reference/` and `rapier/` beside `compare.json`. The
//! report gives the largest position difference of any element after 10, 100 and 1000 steps;
//! for the deformation diagram the largest difference of the pressure on the piston over the
//! recorded rows, relative to the peak pressure, and of the strain, relative to the largest
//! strain; for each energy of the ledger the largest difference over the rows relative to the
//! largest W_ext; for each summary figure the relative difference |a − b|/max(|a|, |b|); and each
//! engine's wall time and particle-steps per second. A granular packing is chaotic: round-off
//! differences grow with time, so agreement to round-off is expected over the first steps only,
//! and later differences measure that growth, not a coupling error.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;

use crate::engine::ledger::COLUMNS;
use crate::engine::{Core, EngineKind};
use crate::output::observers::run_folder;
use crate::output::record::{Row, Rows};
use crate::run::interrupt::Cancel;
use crate::run::{Observer, OutputError, RunError, StopReason, Summary};
use crate::scene::Resolved;

/// Step counts at which positions are compared.
pub const SNAPSHOT_STEPS: [u64; 3] = [10, 100, 1000];

/// Position agreement after a number of steps.
#[derive(Clone, Debug, Serialize)]
pub struct PositionDifference {
    /// Steps taken.
    pub steps: u64,
    /// Largest |x_reference − x_rapier| of any element (m).
    pub max_difference: f64,
    /// The same over the radius.
    pub max_difference_over_r: f64,
}

/// One engine's run as the report shows it.
#[derive(Clone, Debug, Serialize)]
pub struct EngineRun {
    /// Wall-clock seconds of the stepping.
    pub wall_seconds: f64,
    /// Particle-steps per second.
    pub particle_steps_per_second: f64,
    /// Seconds inside Rapier's own `step()` (Rapier only).
    pub rapier_step_seconds: Option<f64>,
    /// How the run ended.
    pub stop_reason: StopReason,
}

/// The agreement report.
#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    /// Number of elements.
    pub elements: usize,
    /// Time step (s).
    pub dt: f64,
    /// Steps of each run.
    pub steps: [u64; 2],
    /// Position differences after 10, 100 and 1000 steps (those the runs reached).
    pub positions: Vec<PositionDifference>,
    /// Largest pressure difference over the rows / peak pressure.
    pub pressure_curve: f64,
    /// Largest strain difference over the rows / largest strain.
    pub strain_curve: f64,
    /// Per energy: largest difference over the rows / largest W_ext.
    pub energies: BTreeMap<String, f64>,
    /// Per summary figure: |a − b| / max(|a|, |b|).
    pub summary: BTreeMap<String, f64>,
    /// The reference engine's run.
    pub reference: EngineRun,
    /// The Rapier engine's run.
    pub rapier: EngineRun,
    /// Reference particle-steps per second over Rapier's.
    pub speed_ratio: f64,
}

impl Comparison {
    /// True when both runs reached t_end.
    pub fn completed(&self) -> bool {
        self.reference.stop_reason.completed() && self.rapier.stop_reason.completed()
    }
}

/// Every element's centre (m) after each of [`SNAPSHOT_STEPS`] the run reaches.
#[derive(Debug, Default)]
struct Snapshots(Vec<Vec<[f64; 2]>>);

impl Observer for Snapshots {
    fn step(&mut self, core: &Core) -> Result<(), OutputError> {
        if SNAPSHOT_STEPS.contains(&core.steps()) {
            self.0
                .push((0..core.len()).map(|k| core.position(k)).collect());
        }
        Ok(())
    }
}

fn relative(a: f64, b: f64) -> f64 {
    let scale = a.abs().max(b.abs());
    if scale == 0.0 {
        0.0
    } else {
        (a - b).abs() / scale
    }
}

/// The numeric figures of a summary, nested ones as `energies.E_k`, without those that
/// measure the machine.
fn figures(summary: &Summary) -> BTreeMap<String, f64> {
    let value = serde_json::to_value(summary).expect("a summary serializes");
    let mut out = BTreeMap::new();
    let skip = [
        "wall_seconds",
        "particle_steps_per_second",
        "rapier_step_seconds",
        "phase_seconds",
        "neighbour_rebuilds",
    ];
    for (key, value) in value.as_object().expect("a summary is an object") {
        if skip.contains(&key.as_str()) {
            continue;
        }
        match value {
            serde_json::Value::Number(n) => {
                out.insert(key.clone(), n.as_f64().unwrap_or(f64::NAN));
            }
            serde_json::Value::Object(inner) => {
                for (name, v) in inner {
                    if let Some(v) = v.as_f64() {
                        out.insert(format!("{key}.{name}"), v);
                    }
                }
            }
            _ => {}
        }
    }
    out
}

fn engine_run(summary: &Summary) -> EngineRun {
    EngineRun {
        wall_seconds: summary.wall_seconds,
        particle_steps_per_second: summary.particle_steps_per_second,
        rapier_step_seconds: summary.rapier_step_seconds,
        stop_reason: summary.stop_reason.clone(),
    }
}

/// Largest difference of `column` over the rows both runs recorded.
fn largest_difference(a: &[Row], b: &[Row], column: impl Fn(&Row) -> f64) -> f64 {
    a.iter()
        .zip(b)
        .map(|(a, b)| (column(a) - column(b)).abs())
        .fold(0.0, f64::max)
}

/// Runs both engines on `resolved` into `out` and writes `compare.json`.
pub fn compare(
    resolved: &Resolved,
    out: &Path,
    show_progress: bool,
    cancel: &Cancel,
) -> Result<Comparison, RunError> {
    for kind in [EngineKind::Reference, EngineKind::Rapier] {
        crate::output::folder::check(resolved, &out.join(kind.name()))?;
    }
    let _held = crate::output::folder::lock(out, "--out")?;
    let mut runs = Vec::new();
    for kind in [EngineKind::Reference, EngineKind::Rapier] {
        let (mut snapshots, mut rows) = (Snapshots::default(), Rows::default());
        let summary = run_folder(
            &resolved.on_engine(kind),
            &out.join(kind.name()),
            show_progress,
            &mut [&mut snapshots, &mut rows],
            cancel,
        )?;
        runs.push((summary, snapshots.0, rows.0));
    }
    let (reference, rapier) = (&runs[0], &runs[1]);
    let radius = resolved.scene.material.radius;
    let positions = SNAPSHOT_STEPS
        .iter()
        .zip(reference.1.iter().zip(&rapier.1))
        .map(|(&steps, (a, b))| {
            let max_difference = a
                .iter()
                .zip(b)
                .map(|(p, q)| (p[0] - q[0]).hypot(p[1] - q[1]))
                .fold(0.0, f64::max);
            PositionDifference {
                steps,
                max_difference,
                max_difference_over_r: max_difference / radius,
            }
        })
        .collect();
    let (rows_a, rows_b) = (&reference.2, &rapier.2);
    let peak = reference
        .0
        .figures
        .peak_pressure
        .max(rapier.0.figures.peak_pressure);
    let strain = reference
        .0
        .figures
        .max_strain
        .max(rapier.0.figures.max_strain);
    let work = rows_a
        .iter()
        .chain(rows_b)
        .map(|r| r.ledger.external_work)
        .fold(0.0, f64::max);
    let scaled = |difference: f64, scale: f64| if scale > 0.0 { difference / scale } else { 0.0 };
    let energies = COLUMNS
        .iter()
        .map(|column| {
            let d = largest_difference(rows_a, rows_b, |r| (column.value)(&r.ledger));
            (column.name.to_string(), scaled(d, work))
        })
        .collect();
    let (figures_a, figures_b) = (figures(&reference.0), figures(&rapier.0));
    let summary = figures_a
        .iter()
        .filter_map(|(key, &a)| figures_b.get(key).map(|&b| (key.clone(), relative(a, b))))
        .collect();
    let comparison = Comparison {
        elements: reference.0.elements,
        dt: reference.0.dt,
        steps: [reference.0.steps, rapier.0.steps],
        positions,
        pressure_curve: scaled(largest_difference(rows_a, rows_b, |r| r.pressure), peak),
        strain_curve: scaled(largest_difference(rows_a, rows_b, |r| r.strain), strain),
        energies,
        summary,
        reference: engine_run(&reference.0),
        rapier: engine_run(&rapier.0),
        speed_ratio: reference.0.particle_steps_per_second / rapier.0.particle_steps_per_second,
    };
    let path = out.join("compare.json");
    let text = serde_json::to_string_pretty(&comparison).expect("a comparison serializes");
    std::fs::write(&path, text + "\n").map_err(|e| OutputError::new(&path, e))?;
    Ok(comparison)
}
