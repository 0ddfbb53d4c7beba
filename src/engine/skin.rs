//! The Verlet skin: when a candidate list built with margin `s` must be rebuilt.
//!
//! A list holds every pair whose surfaces were closer than `s` when it was built (the reference:
//! centres closer than `2r + s`; Rapier: loosened bounding boxes overlapping, a superset). While
//! no element has moved more than `s/2` since, no pair outside the list can have closed its gap,
//! so the list still holds every pair in contact. The same holds for an element and the piston
//! when the piston's own displacement is counted too.

use super::core::Core;

/// The positions at the last build.
#[derive(Clone, Debug, Default)]
pub struct Skin {
    listed_x: Vec<f64>,
    listed_y: Vec<f64>,
    /// The piston's face at the last build, when its candidates come from the list too.
    listed_piston_y: Option<f64>,
}

impl Skin {
    /// A skin that also watches the piston if `with_piston`.
    pub fn new(with_piston: bool) -> Self {
        Skin {
            listed_piston_y: with_piston.then_some(0.0),
            ..Skin::default()
        }
    }

    /// Remembers the current positions as those of a new build.
    pub fn record(&mut self, core: &Core) {
        self.listed_x.clone_from(&core.elements.x);
        self.listed_y.clone_from(&core.elements.y);
        if let Some(y) = self.listed_piston_y.as_mut() {
            *y = core.piston.y;
        }
    }

    /// True when some element (or the watched piston) moved more than half the margin since the
    /// last build.
    pub fn used_up(&self, core: &Core) -> bool {
        let margin = core.settings.margin;
        let limit = 0.25 * margin * margin;
        let e = &core.elements;
        let piston_moved = self
            .listed_piston_y
            .is_some_and(|y| (core.piston.y - y).abs() > 0.5 * margin);
        piston_moved
            || (0..e.len()).any(|k| {
                let dx = e.x[k] - self.listed_x[k];
                let dy = e.y[k] - self.listed_y[k];
                dx * dx + dy * dy > limit
            })
    }
}
