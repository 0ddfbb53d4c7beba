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
use super::parallel::on_runs;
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

    /// True when some element, or the piston, moved more than half the margin since the last
    /// build; the elements are checked on the force pass's threads if it has them.
    pub fn used_up(&self, core: &mut Core) -> bool {
        let margin = core.settings.margin;
        if (core.piston.y - self.listed_piston_y).abs() > 0.5 * margin {
            return true;
        }
        match core.team_for_elements() {
            Some(team) => on_runs(&team, &mut core.elements, |run| {
                self.moved(run.first, run.x, run.y, margin)
            })
            .contains(&true),
            None => {
                let e = &core.elements;
                self.moved(0, &e.x, &e.y, margin)
            }
        }
    }

    /// True when some element of the run starting at `first` with centres `x`, `y` moved more
    /// than half the margin since the last build.
    pub fn moved(&self, first: usize, x: &[f64], y: &[f64], margin: f64) -> bool {
        let limit = 0.25 * margin * margin;
        (0..x.len()).any(|k| {
            let dx = x[k] - self.listed_x[first + k];
            let dy = y[k] - self.listed_y[first + k];
            dx * dx + dy * dy > limit
        })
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
        core.kick(0.5 * dt, before);
        let drop = core.drift();
        core.check_finite()?;
        let mut clock = Instant::now();
        let used_up = skin.used_up(core);
        lap(&mut core.phases.checks, &mut clock);
        if used_up {
            self.rebuild();
            lap(&mut self.parts().0.phases.candidates, &mut clock);
        }
        let (core, _, walls) = self.parts();
        core.finish_step(walls, before, drop)
    }
}
