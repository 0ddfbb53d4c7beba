//! The state both engines share: the elements and the piston ([`super::state`]), the pair store
//! ([`super::pairs`]), the energy accounts ([`super::ledger`]) and the law; the force pass over
//! them is [`super::forces`]. An engine decides how the elements move and which pairs are
//! candidates; everything it observes of a run it reads here.
//!
//! Between steps the velocities are synchronised; at the initial force pass (no step,
//! `dt = None`) they are the synchronised ones and unused by the law.

use super::forces::{self, WALLS};
use super::ledger::{Accounts, Ledger};
use super::pairs::{Pair, PairStore};
use super::parallel::{on_runs, Parallel};
use super::phases::{lap, Phases};
use super::skin::Skin;
use super::state::{Drifted, Elements, Piston, Rotation};
use super::team::Team;
use std::sync::Arc;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::law::Law;
use super::{Boundaries, Fault, Inertia, Placement, Settings};
use crate::contact::law::Account;
use crate::contact::pair::PairState;

/// Everything of a [`Core`] that changes as it runs, forces included: what a checkpoint keeps.
/// The law, the inertia, the settings and the box come from the scene.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CoreState {
    steps: u64,
    elements: Elements,
    piston: Piston,
    pairs: PairStore,
    accounts: Accounts,
    wall_shear: Vec<[f64; WALLS]>,
    phases: Phases,
}

impl CoreState {
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }
}

/// Elements, piston, pairs and the energy bookkeeping.
pub struct Core {
    pub(crate) law: Law,
    pub(crate) inertia: Inertia,
    pub(crate) settings: Settings,
    pub(crate) boundaries: Option<Boundaries>,
    pub(crate) steps: u64,
    pub(crate) elements: Elements,
    pub(crate) piston: Piston,
    pub(crate) pairs: PairStore,
    pub(crate) accounts: Accounts,
    /// Tangential springs of the element–plane contacts, only when the walls have friction.
    pub(crate) wall_shear: Vec<[f64; WALLS]>,
    /// Where the time went.
    pub(crate) phases: Phases,
    /// The threads of the force pass, with `settings.threads` above 1.
    pub(crate) parallel: Option<Parallel>,
    /// Whether some element's spin is not zero, as placed or restored (without a torque, the
    /// spins never change).
    spinning: bool,
}

impl Core {
    /// Elements at rest angles, placed as given; no pairs yet.
    pub(crate) fn new(
        law: Law,
        inertia: Inertia,
        settings: Settings,
        placements: &[Placement],
        boundaries: Option<Boundaries>,
    ) -> Self {
        Core {
            inertia,
            settings,
            piston: Piston {
                y: boundaries.as_ref().map_or(0.0, |b| b.piston_y),
                ..Piston::default()
            },
            boundaries,
            steps: 0,
            elements: Elements::new(placements),
            pairs: PairStore::default(),
            accounts: Accounts::default(),
            wall_shear: if law.has_wall_friction() {
                vec![[0.0; WALLS]; placements.len()]
            } else {
                Vec::new()
            },
            phases: Phases::default(),
            parallel: (settings.threads > 1).then(|| Parallel::new(settings.threads)),
            spinning: placements.iter().any(|p| p.spin != 0.0),
            law,
        }
    }

    /// The state as it is now.
    pub(crate) fn state(&self) -> CoreState {
        CoreState {
            steps: self.steps,
            elements: self.elements.clone(),
            piston: self.piston,
            pairs: self.pairs.clone(),
            accounts: self.accounts,
            wall_shear: self.wall_shear.clone(),
            phases: self.phases,
        }
    }

    /// Takes back a state [`Core::state`] gave; refuses one of another number of elements or
    /// another wall law.
    pub(crate) fn restore(&mut self, state: CoreState) -> Result<(), String> {
        if state.elements.len() != self.len() || state.wall_shear.len() != self.wall_shear.len() {
            return Err(format!(
                "it holds {} elements{}, the scene {}{}",
                state.elements.len(),
                if state.wall_shear.is_empty() {
                    ""
                } else {
                    " with wall friction"
                },
                self.len(),
                if self.wall_shear.is_empty() {
                    ""
                } else {
                    " with wall friction"
                },
            ));
        }
        self.steps = state.steps;
        self.elements = state.elements;
        self.piston = state.piston;
        self.pairs = state.pairs;
        self.accounts = state.accounts;
        self.wall_shear = state.wall_shear;
        self.phases = state.phases;
        self.spinning = self.elements.spins();
        self.candidates_changed();
        Ok(())
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.settings.dt
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The time step (s).
    pub fn dt(&self) -> f64 {
        self.settings.dt
    }

    /// Number of elements.
    pub fn len(&self) -> usize {
        self.elements.len()
    }

    /// True when there are no elements.
    pub fn is_empty(&self) -> bool {
        self.elements.is_empty()
    }

    /// The contact law.
    pub fn law(&self) -> &Law {
        &self.law
    }

    /// Centre of element k (m).
    pub fn position(&self, k: usize) -> [f64; 2] {
        [self.elements.x[k], self.elements.y[k]]
    }

    /// Velocity of element k (m/s), synchronised with the positions.
    pub fn velocity(&self, k: usize) -> [f64; 2] {
        [self.elements.vx[k], self.elements.vy[k]]
    }

    /// Angular velocity of element k (rad/s).
    pub fn spin(&self, k: usize) -> f64 {
        self.elements.spin[k]
    }

    /// Height of the piston's lower face (m) and its velocity (m/s).
    pub fn piston(&self) -> (f64, f64) {
        (self.piston.y, self.piston.velocity)
    }

    /// Force of the elements on the piston (N, upwards positive).
    pub fn piston_reaction(&self) -> f64 {
        self.piston.reaction
    }

    /// The drive's force on the piston at `time` (N, downwards), 0 without a box.
    pub fn load(&self, time: f64) -> f64 {
        self.boundaries.as_ref().map_or(0.0, |b| b.load.force(time))
    }

    /// The candidate pairs, sorted by (i, j).
    pub fn pairs(&self) -> &[Pair] {
        self.pairs.pairs()
    }

    /// Candidate pair (i, j), i < j, if listed.
    pub fn pair(&self, i: u32, j: u32) -> Option<&Pair> {
        self.pairs.pair(i, j)
    }

    /// The state of pair (i, j), i < j, wherever it is kept.
    pub fn pair_state(&self, i: u32, j: u32) -> Option<PairState> {
        self.pairs.pair_state(i, j)
    }

    /// Pairs that have ever touched, and those of them that went past `δ_pl`.
    pub fn pair_counts(&self) -> (usize, usize) {
        self.pairs.counts()
    }

    /// Height (m) of each pair's contact point when it first went past `δ_pl`.
    pub fn first_yield_heights(&self) -> &[f64] {
        self.pairs.first_yield_heights()
    }

    /// Pairs that have ever carried a real load (F_n above [`Settings::loaded_force`]).
    pub fn loaded_pairs(&self) -> usize {
        self.pairs.loaded_count()
    }

    /// Pairs pressing now, and those of them on the plastic branch.
    pub fn contacts(&self) -> (usize, usize) {
        self.pairs.contacts()
    }

    /// Largest approach δ (m) of any pair so far.
    pub fn max_approach(&self) -> f64 {
        self.pairs.max_approach()
    }

    /// Largest speed of any element (m/s), the piston included.
    pub fn max_speed(&self) -> f64 {
        self.elements.max_speed().max(self.piston.velocity.abs())
    }

    /// Every energy of the ledger at the current, synchronised state.
    pub fn ledger(&self) -> Ledger {
        self.ledger_and_contacts().0
    }

    /// [`Core::ledger`] and [`Core::contacts`], from one pass over the pairs.
    pub fn ledger_and_contacts(&self) -> (Ledger, (usize, usize)) {
        let kinetic = self.elements.kinetic_energy(self.inertia.mass);
        let rotational = self.elements.rotational_energy(self.inertia.moment);
        let (potential, contacts) = forces::stored_energy(self);
        let piston = self.boundaries.as_ref().map_or(0.0, |b| {
            0.5 * b.piston_mass * self.piston.velocity * self.piston.velocity
        });
        let ledger = Ledger {
            kinetic,
            rotational,
            potential,
            plastic: self.accounts.plastic,
            friction: self.accounts.friction,
            viscous: (self.law.account() == Some(Account::Viscous))
                .then_some(self.accounts.viscous),
            piston,
            external_work: self.accounts.external_work,
        };
        (ledger, contacts)
    }

    /// Net force on the piston (N, upwards positive) at `time`: the elements' push minus the
    /// drive.
    pub(crate) fn piston_force(&self, time: f64) -> f64 {
        self.piston.reaction - self.load(time)
    }

    /// Centre distance (m) below which two elements are candidates: `2r` plus the margin.
    pub(crate) fn pair_cutoff(&self) -> f64 {
        2.0 * self.law.radius() + self.settings.margin
    }

    /// Whether a torque can act: only a tangential spring, between elements or against a wall,
    /// exerts one. Without, the spins never change and the kicks leave them alone.
    pub(crate) fn turning(&self) -> bool {
        self.law.has_friction() || self.law.has_wall_friction()
    }

    /// What the first half of a step does to the spins and the angles: without a torque the
    /// spins never change, and where none spins the angles stay.
    pub(crate) fn rotation(&self) -> Rotation {
        if self.turning() {
            Rotation::Torqued
        } else if self.spinning {
            Rotation::Coasting
        } else {
            Rotation::Still
        }
    }

    /// True when element k lies within `r + margin` of plane `wall`.
    pub(crate) fn within_reach(&self, k: usize, wall: usize, margin: f64) -> bool {
        self.boundaries.as_ref().is_some_and(|b| {
            forces::wall_distances(self, b.width, k)[wall] < self.law.radius() + margin
        })
    }

    /// Seconds spent in each phase of the steps so far.
    pub fn phases(&self) -> Phases {
        self.phases
    }

    /// `v ← v + F/m·h` for every element and the piston, at `time`.
    pub(crate) fn kick(&mut self, h: f64, time: f64) {
        let mut clock = Instant::now();
        let (inertia, turning) = (self.inertia, self.turning());
        match self.team_for_elements() {
            Some(team) => {
                on_runs(&team, &mut self.elements, |run| {
                    run.kick(&inertia, h, turning)
                });
            }
            None => self.elements.kick(&inertia, h, turning),
        }
        if let Some(b) = &self.boundaries {
            self.piston.velocity += self.piston_force(time) / b.piston_mass * h;
        }
        lap(&mut self.phases.integration, &mut clock);
    }

    /// The first half of a step on the skin: `v ← v + F/m·h` at `time`, then `x ← x + v·dt`,
    /// `θ ← θ + ω·dt`, for the elements and the piston; the elements in one pass that also
    /// checks them ([`Run::kick_and_drift`]). Returns the piston's drop `−V·dt` and whether
    /// `skin` is used up; fails if some element's state is not finite.
    pub(crate) fn kick_and_drift(
        &mut self,
        h: f64,
        time: f64,
        skin: &Skin,
    ) -> Result<(f64, bool), Fault> {
        let mut clock = Instant::now();
        let (inertia, dt, rotation) = (self.inertia, self.settings.dt, self.rotation());
        let reach_squared = skin.reach_squared(self.settings.margin);
        let drifted = match self.team_for_elements() {
            Some(team) => Drifted::of_runs(on_runs(&team, &mut self.elements, |run| {
                let listed = skin.listed(run.first..run.first + run.x.len());
                run.kick_and_drift(&inertia, h, dt, listed, reach_squared, rotation)
            })),
            None => {
                let n = self.elements.len();
                let listed = skin.listed(0..n);
                let mut run = self.elements.run(0..n);
                run.kick_and_drift(&inertia, h, dt, listed, reach_squared, rotation)
            }
        };
        if let Some(b) = &self.boundaries {
            self.piston.velocity += self.piston_force(time) / b.piston_mass * h;
        }
        let drop = -self.piston.velocity * dt;
        self.piston.y -= drop;
        self.steps += 1;
        lap(&mut self.phases.integration, &mut clock);
        if let Some(element) = drifted.not_finite {
            return Err(Fault::NotFinite {
                what: format!("element {element}"),
                time: self.time(),
            });
        }
        let piston_moved = skin.piston_moved(self.piston.y, self.settings.margin);
        Ok((drop, drifted.moved || piston_moved))
    }

    /// Moves every element to a new position, velocity and spin, keeping angles and memory.
    pub(crate) fn place(&mut self, placements: &[Placement]) {
        self.elements.place(placements);
        self.spinning = self.elements.spins();
    }

    /// Forces at the current positions (see [`forces`]); `dt` is the step just taken.
    pub(crate) fn compute_forces(
        &mut self,
        dt: Option<f64>,
        walls: &[(u32, u8)],
    ) -> Result<(), Fault> {
        forces::compute_forces(self, dt, walls)
    }

    /// The end of a velocity-Verlet step whose drift has been done: forces at the new positions
    /// (with the half-step velocities), the second half kick, and the drive's work over the step
    /// that began at `before` and moved the piston down by `drop`.
    pub(crate) fn finish_step(
        &mut self,
        walls: &[(u32, u8)],
        before: f64,
        drop: f64,
    ) -> Result<(), Fault> {
        let dt = self.settings.dt;
        self.compute_forces(Some(dt), walls)?;
        let after = self.time();
        self.kick(0.5 * dt, after);
        if self.boundaries.is_some() {
            // ½(f(t_n) + f(t_{n+1}))·drop, the quadrature the integrator uses.
            self.accounts.external_work += 0.5 * (self.load(before) + self.load(after)) * drop;
        }
        Ok(())
    }

    /// Fails if some element's state is not finite.
    pub(crate) fn check_finite(&mut self) -> Result<(), Fault> {
        let mut clock = Instant::now();
        let bad = match self.team_for_elements() {
            Some(team) => on_runs(&team, &mut self.elements, |run| run.first_not_finite())
                .into_iter()
                .flatten()
                .next(),
            None => self.elements.first_not_finite(),
        };
        lap(&mut self.phases.checks, &mut clock);
        match bad {
            Some(element) => Err(Fault::NotFinite {
                what: format!("element {element}"),
                time: self.time(),
            }),
            None => Ok(()),
        }
    }

    /// Replaces the candidate pairs by `candidates` (sorted, i < j), carrying every pair's
    /// state over (see [`PairStore::relist`]).
    pub(crate) fn relist(&mut self, candidates: &[(u32, u32)]) {
        self.pairs.relist(
            candidates,
            self.law.tangential(),
            &mut self.accounts.friction,
        );
        self.candidates_changed();
    }

    /// The threads, when there are enough elements to share among them.
    pub(crate) fn team_for_elements(&self) -> Option<Arc<Team>> {
        self.parallel
            .as_ref()
            .filter(|p| p.worth_elements(self.elements.len()))
            .map(|p| Arc::clone(&p.team))
    }

    /// Tells the threaded force pass to rebuild its adjacency.
    fn candidates_changed(&mut self) {
        if let Some(parallel) = &mut self.parallel {
            parallel.stale = true;
        }
    }

    pub(crate) fn overlap(&self, what: String, approach: f64) -> Fault {
        Fault::Overlap {
            what,
            approach_over_r: approach / self.law.radius(),
            limit: self.settings.max_approach_over_r,
            time: self.time(),
        }
    }
}
