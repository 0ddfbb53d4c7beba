//! The Verlet skin: when a candidate list built with margin `s` must be rebuilt.
//!
//! A list holds every pair whose surfaces were closer than `s` when it was built (the reference:
//! centres closer than `2r + s`; Rapier: loosened bounding boxes overlapping, a superset). While
//! no element has moved more than `s/2` since, no pair outside the list can have closed its gap,
//! so the list still holds every pair in contact. The same holds for an element and the piston
//! when the piston's own displacement is counted too.

use serde::{Deserialize, Serialize};

use super::state::Elements;

/// The positions of the elements and of the piston's face at the last build.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Skin {
    listed_x: Vec<f64>,
    listed_y: Vec<f64>,
    listed_piston_y: f64,
}

impl Skin {
    /// Remembers the elements' centres and the piston's face at `piston_y` as those of a new
    /// build.
    pub fn record(&mut self, elements: &Elements, piston_y: f64) {
        self.listed_x.clone_from(&elements.x);
        self.listed_y.clone_from(&elements.y);
        self.listed_piston_y = piston_y;
    }

    /// True when some element, or the piston's face now at `piston_y`, moved more than half of
    /// `margin` since the last build.
    pub fn used_up(&self, elements: &Elements, piston_y: f64, margin: f64) -> bool {
        let reach_squared = self.reach_squared(margin);
        let (x, y) = (&elements.x, &elements.y);
        let moved = (0..x.len()).any(|k| {
            let (dx, dy) = (x[k] - self.listed_x[k], y[k] - self.listed_y[k]);
            dx * dx + dy * dy > reach_squared
        });
        moved || self.piston_moved(piston_y, margin)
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
