//! The settling phase (`[settle]`, docs/model.md §17): the deposition's packing is geometric,
//! its discs touching at zero force; under gravity it is not in equilibrium. Before the load, a
//! scene with `[settle]` lets the packing come to rest under its own weight: the reference
//! engine steps it in the box, the piston held above it, with Cundall's local damping `α` on
//! every element (each force component reduced by `α|F|` against the element's velocity), until
//! the elements' mean unbalanced force falls below `settle.tolerance` of their mean weight, or
//! `settle.time` has passed. The run then starts at rest from the settled centres with the
//! settled contacts' tangential springs (`Contacts`), in the equilibrium the settle reached;
//! the damping's loss is not carried into it (the run's ledger starts from the settled
//! packing's stored energy).

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::packing::Radii;
use super::{InputError, Scene, Settle};
use crate::engine::reference::Reference;
use crate::engine::{
    timestep, Boundaries, Contacts, Engine, Inertia, Law, PistonDrive, Placement, Stroke,
};

/// Steps between two looks at the unbalanced force.
const EVERY: u64 = 100;

/// What the settle came to, for `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settled {
    /// Simulated time it took (s).
    pub time: f64,
    /// Steps it took.
    pub steps: u64,
    /// Its time step (s).
    pub dt: f64,
    /// The mean unbalanced force over the mean weight at its end.
    pub unbalanced_ratio: f64,
    /// Whether that fell below `settle.tolerance` within `settle.time`.
    pub settled: bool,
    /// How far the packing's top came down (m).
    pub top_drop: f64,
}

/// A piston held where it starts.
struct Held;

impl Stroke for Held {
    fn descent(&self, _: f64) -> f64 {
        0.0
    }
    fn speed(&self, _: f64) -> f64 {
        0.0
    }
    fn acceleration(&self, _: f64) -> f64 {
        0.0
    }
}

/// The settled centres of the packing `centres` of `radii` under `law`, their contacts, and
/// what the settle came to. `origin` names the scene in errors.
pub fn settle(
    scene: &Scene,
    settle: &Settle,
    origin: &str,
    law: &Law,
    inertia: Inertia,
    centres: &[[f64; 2]],
    radii: Radii,
) -> Result<(Vec<[f64; 2]>, Contacts, Settled), InputError> {
    let gravity = scene.gravity.expect("validated: a settle has gravity");
    let g = gravity[0].hypot(gravity[1]);
    let weight: f64 = match law.sizes() {
        Some(sizes) => sizes.mass.iter().sum::<f64>() * g,
        None => centres.len() as f64 * inertia.mass * g,
    };
    // The whole weight on one contact bounds every contact force of the settle.
    let dt = 0.05 * timestep::stability_limit(law, &inertia, weight);
    let mut settings = scene.engine_settings(dt);
    settings.local_damping = settle.damping;
    settings.threads = 1;
    let top = super::packing::top_of(centres, radii);
    let boundaries = Boundaries {
        width: scene.packing.width,
        piston_y: top + 2.0 * radii.largest(),
        piston_velocity: 0.0,
        piston_mass: 1.0,
        drive: PistonDrive::Stroke(Arc::new(Held)),
        gravity: Some(gravity),
    };
    let placements: Vec<Placement> = centres
        .iter()
        .map(|&position| Placement {
            position,
            velocity: [0.0; 2],
            spin: 0.0,
        })
        .collect();
    let fault = |e: crate::engine::Fault| {
        InputError::new(origin, "settle", format!("the settle failed: {e}"))
    };
    let mut engine = Reference::new(
        law.clone(),
        inertia,
        settings,
        &placements,
        Some(boundaries),
    )
    .map_err(fault)?;
    let steps = (settle.time / dt).ceil() as u64;
    let mut ratio = f64::INFINITY;
    let mut step = 0;
    while step < steps {
        engine.step().map_err(fault)?;
        step += 1;
        if step % EVERY == 0 || step == steps {
            ratio = engine.core().unbalanced_force() / weight;
            if ratio < settle.tolerance {
                break;
            }
        }
    }
    let core = engine.core();
    let settled: Vec<[f64; 2]> = (0..centres.len()).map(|k| core.position(k)).collect();
    let report = Settled {
        time: step as f64 * dt,
        steps: step,
        dt,
        unbalanced_ratio: ratio,
        settled: ratio < settle.tolerance,
        top_drop: top - super::packing::top_of(&settled, radii),
    };
    Ok((settled, core.contact_states(), report))
}
