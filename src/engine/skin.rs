//! The Verlet skin: when a candidate list built with margin `s` must be rebuilt.
//!
//! A list holds every pair whose surfaces were closer than `s` when it was built (the reference:
//! centres closer than `2r + s`; Rapier: loosened bounding boxes overlapping, a superset). While
//! no element has moved more than `s/2` since, no pair outside the list can have closed its gap,
//! so the list still holds every pair in contact. The same holds for an element and the piston
//! when the piston's own displacement is counted too.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::core::Core;
use super::phases::lap;
use super::Fault;

/// The positions of the elements and of the piston's face at the last build.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Skin {
    listed_x: Vec<f64>,
    listed_y: Vec<f64>,
    listed_piston_y: f64,
}

impl Skin {
    /// Remembers the current positions as those of a new build.
    pub fn record(&mut self, core: &Core) {
        self.listed_x.clone_from(&core.elements.x);
        self.listed_y.clone_from(&core.elements.y);
        self.listed_piston_y = core.piston.y;
    }

    /// True when some element of `core`, or the piston, moved more than half of `margin` since
    /// the last build.
    pub fn used_up(&self, core: &Core, margin: f64) -> bool {
        let reach_squared = self.reach_squared(margin);
        let (x, y) = (&core.elements.x, &core.elements.y);
        let moved = (0..x.len()).any(|k| {
            let (dx, dy) = (x[k] - self.listed_x[k], y[k] - self.listed_y[k]);
            dx * dx + dy * dy > reach_squared
        });
        moved || self.piston_moved(core.piston.y, margin)
    }

    /// The centres of the elements `range` at the last build.
    pub fn listed(&self, range: std::ops::Range<usize>) -> (&[f64], &[f64]) {
        (&self.listed_x[range.clone()], &self.listed_y[range])
    }

    /// The square of how far an element may move from where it was at the last build: half
    /// the margin.
    pub fn reach_squared(&self, margin: f64) -> f64 {
        0.25 * margin * margin
    }

    /// True when the piston's face at `y` moved more than half the margin since the last build.
    pub fn piston_moved(&self, y: f64, margin: f64) -> bool {
        (y - self.listed_piston_y).abs() > 0.5 * margin
    }
}

/// An engine that steps by velocity Verlet on the shared state and rebuilds its candidates when
/// the skin is used up: the reference engine, and the Rapier engine's skin pipeline.
pub(crate) trait SkinStep {
    /// The state, the skin and the element–plane candidates.
    fn parts(&mut self) -> (&mut Core, &Skin, &[(u32, u8)]);

    /// Finds the candidates at the current positions and records them in the skin.
    fn rebuild(&mut self);

    /// One step: half kick and drift, a rebuild if the skin is used up, then the forces at the
    /// new positions, the second half kick and the drive's work.
    fn skin_step(&mut self) -> Result<(), Fault> {
        let (core, skin, _) = self.parts();
        let dt = core.settings.dt;
        let before = core.time();
        let (drop, used_up) = core.kick_and_drift(0.5 * dt, before, skin)?;
        let mut clock = Instant::now();
        if used_up {
            self.rebuild();
            lap(&mut self.parts().0.phases.candidates, &mut clock);
        }
        let (core, _, walls) = self.parts();
        core.finish_step(walls, before, drop)
    }
}
