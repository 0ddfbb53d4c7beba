//! The hand-written reference engine (docs/design.md §4): a Verlet neighbour list built from a cell
//! list, walls and piston as analytic planes, velocity Verlet, f64; the state and the force pass
//! are [`Core`]'s.
//!
//! One step of length `dt`:
//! 1. half kick and drift: `v ← v + a·dt/2`, `x ← x + v·dt` (elements and piston);
//! 2. rebuild the neighbour list if some element, or the piston, moved more than `margin/2`
//!    since the last build ([`super::skin`]): pairs closer than `2r + margin` are listed, and
//!    the element–plane pairs closer than `r + margin`;
//! 3. forces at the new positions with the half-step velocities;
//! 4. half kick: `v ← v + a·dt/2`, so the stored velocities are synchronised again;
//! 5. the drive's work `½(f(t_n) + f(t_{n+1}))·(−Δy_p)`, the quadrature the integrator uses.

use serde::{Deserialize, Serialize};

use super::core::Core;
use super::fault::Fault;
use super::law::Law;
use super::parallel::on_ranges;
use super::planes::WALLS;
use super::setup::{Boundaries, Inertia, Placement, Settings};
use super::skin::Skin;
use super::verlet::SkinStep;
use super::{Engine, EngineState, OwnState};
use crate::cells::CellList;

/// What the reference engine keeps beside the core: the skin, the element–plane pairs and the
/// count of builds.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Saved {
    skin: Skin,
    walls: Vec<(u32, u8)>,
    rebuilds: u64,
}

/// The reference engine.
pub struct Reference {
    core: Core,
    skin: Skin,
    /// The element–plane pairs within reach at the last build, sorted.
    walls: Vec<(u32, u8)>,
    rebuilds: u64,
}

impl Reference {
    /// Sets up the elements, lists their pairs and evaluates the initial forces.
    pub fn new(
        law: Law,
        inertia: Inertia,
        settings: Settings,
        placements: &[Placement],
        boundaries: Option<Boundaries>,
    ) -> Result<Self, Fault> {
        let mut engine = Reference {
            core: Core::new(law, inertia, settings, placements, boundaries),
            skin: Skin::default(),
            walls: Vec::new(),
            rebuilds: 0,
        };
        engine.rebuild();
        engine.forces(None)?;
        engine.core.clear_phases();
        Ok(engine)
    }

    /// Forces at the current positions; `dt` is the step just taken.
    fn forces(&mut self, dt: Option<f64>) -> Result<(), Fault> {
        self.core.compute_forces(dt, &self.walls)
    }

    /// Lists the pairs closer than `2r + margin` (`r_i + r_j + margin` in a polydisperse
    /// medium), carrying every pair's state over.
    fn rebuild(&mut self) {
        let core = &mut self.core;
        let e = core.elements();
        let cells = CellList::new(&e.x, &e.y, core.pair_cutoff());
        let mut candidates = match core.team_for_elements() {
            // Each member searches for the pairs of the elements it owns; in member order, the
            // list is the one a single search finds.
            Some(team) => on_ranges(&team, e.len(), |elements| cells.pairs_of(elements)).concat(),
            None => cells.pairs_of(0..e.len()),
        };
        let margin = core.settings().margin;
        if e.body(0).is_some() {
            candidates.retain(|&(i, j)| core.within_pair_reach(i as usize, j as usize, margin));
        }
        core.relist(&candidates);
        self.walls.clear();
        for k in 0..core.len() {
            for wall in 0..WALLS {
                if core.within_reach(k, wall, core.settings().margin) {
                    self.walls.push((k as u32, wall as u8));
                }
            }
        }
        core.record_skin(&mut self.skin);
        self.rebuilds += 1;
    }
}

impl SkinStep for Reference {
    fn parts(&mut self) -> (&mut Core, &Skin, &[(u32, u8)]) {
        (&mut self.core, &self.skin, &self.walls)
    }

    fn rebuild(&mut self) {
        Reference::rebuild(self);
    }
}

impl Engine for Reference {
    fn core(&self) -> &Core {
        &self.core
    }

    fn core_mut(&mut self) -> &mut Core {
        &mut self.core
    }

    fn step(&mut self) -> Result<(), Fault> {
        self.skin_step()
    }

    fn relaunch(&mut self, placements: &[Placement]) -> Result<(), Fault> {
        self.core.place(placements);
        self.rebuild();
        self.forces(None)
    }

    fn neighbour_rebuilds(&self) -> u64 {
        self.rebuilds
    }

    fn save(&self) -> EngineState {
        EngineState {
            core: self.core.state(),
            own: OwnState::Reference(Saved {
                skin: self.skin.clone(),
                walls: self.walls.clone(),
                rebuilds: self.rebuilds,
            }),
        }
    }

    fn restore(&mut self, state: EngineState) -> Result<(), String> {
        let OwnState::Reference(saved) = state.own else {
            return Err("it was written by the Rapier engine".into());
        };
        self.core.restore(state.core)?;
        self.skin = saved.skin;
        self.walls = saved.walls;
        self.rebuilds = saved.rebuilds;
        Ok(())
    }
}
