//! The state both engines share: the law and the [`Medium`] it acts on (the elements and the
//! piston, the pair store, the energy accounts); the force pass over them is [`super::forces`].
//! An engine decides how the elements move and which pairs are candidates, through the methods
//! here; everything an observer sees of a run it reads here.
//!
//! Between steps the velocities are synchronised; at the initial force pass (no step,
//! `dt = None`) they are the synchronised ones and unused by the law.

use std::sync::Arc;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::fault::Fault;
use super::law::Law;
use super::ledger::{Accounts, Ledger};
use super::medium::Medium;
use super::micro::{element_stresses, micromechanics, Micromechanics, Symmetric};
use super::pairs::{Pair, PairStore};
use super::parallel::{on_runs, Parallel};
use super::phases::{lap, Phases};
use super::planes::{PlaneContact, WALLS};
use super::setup::{Boundaries, Contacts, Inertia, PistonDrive, Placement, Settings, Stroke};
use super::skin::Skin;
use super::state::{Drifted, Elements, Piston, Rotation};
use super::team::Team;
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
    plane_contacts: Vec<PlaneContact>,
    phases: Phases,
}

impl CoreState {
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }
}

/// Elements, piston, pairs and the energy bookkeeping, with the law that acts on them.
pub struct Core {
    law: Law,
    inertia: Inertia,
    medium: Medium,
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
        let mut elements = Elements::new(placements);
        let sizes = law.sizes();
        if let Some(sizes) = sizes {
            assert_eq!(sizes.radius.len(), placements.len(), "one size per element");
            elements.sizes = sizes.clone();
        }
        let medium = Medium {
            smallest_radius: sizes.map(|sizes| sizes.radius_range().0),
            unbalanced_force: 0.0,
            settings,
            piston: Piston {
                y: boundaries.as_ref().map_or(0.0, |b| b.piston_y),
                velocity: boundaries.as_ref().map_or(0.0, |b| match &b.drive {
                    PistonDrive::Load(_) => b.piston_velocity,
                    PistonDrive::Stroke(stroke) => 0.0 - stroke.speed(0.0),
                }),
                ..Piston::default()
            },
            boundaries,
            steps: 0,
            elements,
            pairs: PairStore::default(),
            accounts: Accounts::default(),
            wall_shear: if law.has_wall_friction() {
                vec![[0.0; WALLS]; placements.len()]
            } else {
                Vec::new()
            },
            plane_contacts: Vec::new(),
            phases: Phases::default(),
            parallel: (settings.threads > 1).then(|| Parallel::new(settings.threads)),
        };
        Core {
            inertia,
            medium,
            spinning: placements.iter().any(|p| p.spin != 0.0),
            law,
        }
    }

    /// The state as it is now.
    pub(crate) fn state(&self) -> CoreState {
        CoreState {
            steps: self.medium.steps,
            elements: self.medium.elements.clone(),
            piston: self.medium.piston,
            pairs: self.medium.pairs.clone(),
            accounts: self.medium.accounts,
            wall_shear: self.medium.wall_shear.clone(),
            plane_contacts: self.medium.plane_contacts.clone(),
            phases: self.phases(),
        }
    }

    /// Takes back a state [`Core::state`] gave; refuses one of another number of elements or
    /// another wall law.
    pub(crate) fn restore(&mut self, state: CoreState) -> Result<(), String> {
        if state.elements.len() != self.len()
            || state.wall_shear.len() != self.medium.wall_shear.len()
        {
            return Err(format!(
                "it holds {} elements{}, the scene {}{}",
                state.elements.len(),
                if state.wall_shear.is_empty() {
                    ""
                } else {
                    " with wall friction"
                },
                self.len(),
                if self.medium.wall_shear.is_empty() {
                    ""
                } else {
                    " with wall friction"
                },
            ));
        }
        self.medium.steps = state.steps;
        let sizes = std::mem::take(&mut self.medium.elements.sizes);
        self.medium.elements = state.elements;
        self.medium.elements.sizes = sizes;
        self.medium.piston = state.piston;
        self.medium.pairs = state.pairs;
        self.medium.accounts = state.accounts;
        self.medium.wall_shear = state.wall_shear;
        self.medium.plane_contacts = state.plane_contacts;
        self.medium.phases = state.phases;
        self.clear_team_clock();
        self.spinning = self.medium.elements.spins();
        self.candidates_changed();
        Ok(())
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.medium.steps as f64 * self.medium.settings.dt
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.medium.steps
    }

    /// The time step (s).
    pub fn dt(&self) -> f64 {
        self.medium.settings.dt
    }

    /// Number of elements.
    pub fn len(&self) -> usize {
        self.medium.elements.len()
    }

    /// True when there are no elements.
    pub fn is_empty(&self) -> bool {
        self.medium.elements.is_empty()
    }

    /// The contact law.
    pub fn law(&self) -> &Law {
        &self.law
    }

    /// Centre of element k (m).
    pub fn position(&self, k: usize) -> [f64; 2] {
        [self.medium.elements.x[k], self.medium.elements.y[k]]
    }

    /// Velocity of element k (m/s), synchronised with the positions.
    pub fn velocity(&self, k: usize) -> [f64; 2] {
        [self.medium.elements.vx[k], self.medium.elements.vy[k]]
    }

    /// Angular velocity of element k (rad/s).
    pub fn spin(&self, k: usize) -> f64 {
        self.medium.elements.spin[k]
    }

    /// Height of the piston's lower face (m) and its velocity (m/s).
    pub fn piston(&self) -> (f64, f64) {
        (self.medium.piston.y, self.medium.piston.velocity)
    }

    /// Force of the elements on the piston (N, upwards positive).
    pub fn piston_reaction(&self) -> f64 {
        self.medium.piston.reaction
    }

    /// The drive's force on the piston at `time` (N, downwards), 0 without a box: a load's
    /// `f(t)`; for a stroke, what holds the piston to it, `F_elements + M·a(t) + M g_y` (its
    /// weight helps it down), with the elements' push of the last force pass: `time` is then
    /// the current time.
    pub fn load(&self, time: f64) -> f64 {
        self.medium
            .boundaries
            .as_ref()
            .map_or(0.0, |b| match &b.drive {
                PistonDrive::Load(load) => load.force(time),
                PistonDrive::Stroke(stroke) => {
                    self.medium.piston.reaction
                        + b.piston_mass * stroke.acceleration(time)
                        + self.piston_weight()
                }
            })
    }

    /// The acceleration of gravity (m/s²), in a box that has it.
    fn gravity(&self) -> Option<[f64; 2]> {
        self.medium.boundaries.as_ref()?.gravity
    }

    /// The piston's weight `M g_y` (N, up positive; negative under gravity pointing down), 0
    /// without gravity.
    fn piston_weight(&self) -> f64 {
        self.medium
            .boundaries
            .as_ref()
            .and_then(|b| Some(b.piston_mass * b.gravity?[1]))
            .unwrap_or(0.0)
    }

    /// The piston's stroke and its face's height at t = 0, when its motion is prescribed.
    fn stroke(&self) -> Option<(Arc<dyn Stroke>, f64)> {
        let b = self.medium.boundaries.as_ref()?;
        match &b.drive {
            PistonDrive::Stroke(stroke) => Some((Arc::clone(stroke), b.piston_y)),
            PistonDrive::Load(_) => None,
        }
    }

    /// Whether the piston's motion is prescribed (a stroke), not integrated.
    pub(crate) fn piston_prescribed(&self) -> bool {
        self.stroke().is_some()
    }

    /// The candidate pairs, sorted by (i, j).
    pub fn pairs(&self) -> &[Pair] {
        self.medium.pairs.pairs()
    }

    /// Candidate pair (i, j), i < j, if listed.
    pub fn pair(&self, i: u32, j: u32) -> Option<&Pair> {
        self.medium.pairs.pair(i, j)
    }

    /// The state of pair (i, j), i < j, wherever it is kept.
    pub fn pair_state(&self, i: u32, j: u32) -> Option<PairState> {
        self.medium.pairs.pair_state(i, j)
    }

    /// Pairs that have ever touched, and those of them that went past `δ_pl`.
    pub fn pair_counts(&self) -> (usize, usize) {
        self.medium.pairs.counts()
    }

    /// Height (m) of each pair's contact point when it first went past `δ_pl`.
    pub fn first_yield_heights(&self) -> &[f64] {
        self.medium.pairs.first_yield_heights()
    }

    /// Pairs that have ever carried a real load (F_n above [`Settings::loaded_force`]).
    pub fn loaded_pairs(&self) -> usize {
        self.medium.pairs.loaded_count()
    }

    /// Pairs pressing now, and those of them on the plastic branch.
    pub fn contacts(&self) -> (usize, usize) {
        self.medium.pairs.contacts()
    }

    /// The coordination, Love–Weber stress and fabric of the massif now ([`super::micro`]);
    /// `None` without a box.
    pub fn micromechanics(&self) -> Option<Micromechanics> {
        micromechanics(&self.medium, self.law.radius())
    }

    /// Every element's own Love–Weber stress `[σ_xx, σ_yy, σ_xy]` (Pa) now, over `V_p = 2π r³`
    /// ([`super::micro`]): their sum weighted by `V_p` is the massif's `σ V`.
    pub fn element_stresses(&self) -> Vec<Symmetric> {
        element_stresses(&self.medium, self.law.radius())
    }

    /// Largest approach δ (m) of any pair so far.
    pub fn max_approach(&self) -> f64 {
        self.medium.pairs.max_approach()
    }

    /// Largest speed of any element (m/s), the piston included.
    pub fn max_speed(&self) -> f64 {
        self.medium
            .elements
            .max_speed()
            .max(self.medium.piston.velocity.abs())
    }

    /// Every energy of the ledger at the current, synchronised state.
    pub fn ledger(&self) -> Ledger {
        self.ledger_and_contacts().0
    }

    /// [`Core::ledger`] and [`Core::contacts`], from one pass over the pairs.
    pub fn ledger_and_contacts(&self) -> (Ledger, (usize, usize)) {
        let kinetic = self.medium.elements.kinetic_energy(self.inertia.mass);
        let rotational = self.medium.elements.rotational_energy(self.inertia.moment);
        let (potential, contacts) = self.law.stored_energy(&self.medium);
        let piston = self.medium.boundaries.as_ref().map_or(0.0, |b| {
            0.5 * b.piston_mass * self.medium.piston.velocity * self.medium.piston.velocity
        });
        let gravity = self.gravity().map(|g| {
            self.medium
                .elements
                .gravitational_energy(self.inertia.mass, g)
                - self.piston_weight() * self.medium.piston.y
        });
        let ledger = Ledger {
            kinetic,
            rotational,
            potential,
            plastic: self.medium.accounts.plastic,
            friction: self.medium.accounts.friction,
            viscous: (self.law.account() == Some(Account::Viscous))
                .then_some(self.medium.accounts.viscous),
            piston,
            gravity,
            external_work: self.medium.accounts.external_work,
        };
        (ledger, contacts)
    }

    /// Net force on the piston (N, upwards positive) at `time`: the elements' push minus the
    /// drive, and its weight in a scene with gravity.
    pub(crate) fn piston_force(&self, time: f64) -> f64 {
        // Without gravity the weight is not added at all, not as +0: a −0 force stays −0, and a
        // scene without gravity steps as it did before gravity existed, to the bit.
        match self.gravity() {
            Some(_) => self.medium.piston.reaction - self.load(time) + self.piston_weight(),
            None => self.medium.piston.reaction - self.load(time),
        }
    }

    /// Element k's radius (m).
    pub fn radius_of(&self, k: usize) -> f64 {
        self.medium
            .elements
            .body(k)
            .map_or(self.law.radius(), |body| body.radius)
    }

    /// The approach δ (m, eq. 1) of elements i and j, centres `distance` apart.
    pub fn approach_of(&self, i: usize, j: usize, distance: f64) -> f64 {
        let reach = match (self.medium.elements.body(i), self.medium.elements.body(j)) {
            (Some(bi), Some(bj)) => crate::contact::pair::reach([bi.radius, bj.radius]),
            _ => self.law.radius(),
        };
        crate::contact::pair::approach(reach, distance)
    }

    /// The smallest element's radius (m), which the overlap limit is measured against.
    pub fn smallest_radius(&self) -> f64 {
        self.medium.smallest_radius(self.law.radius())
    }

    /// Centre distance (m) below which two elements are candidates: `2r` plus the margin; in a
    /// polydisperse medium, twice the largest radius plus the margin, a bound of
    /// [`Core::within_pair_reach`].
    pub(crate) fn pair_cutoff(&self) -> f64 {
        2.0 * self.law.largest_radius() + self.medium.settings.margin
    }

    /// Whether elements i and j, in a polydisperse medium, are closer than `r_i + r_j` plus
    /// `margin`: the candidates of both engines, whose pair lists then agree. In a medium of
    /// one size every pair within [`Core::pair_cutoff`] is.
    pub(crate) fn within_pair_reach(&self, i: usize, j: usize, margin: f64) -> bool {
        let e = &self.medium.elements;
        if e.sizes.is_empty() {
            return true;
        }
        let cutoff = e.sizes.radius[i] + e.sizes.radius[j] + margin;
        let (dx, dy) = (e.x[i] - e.x[j], e.y[i] - e.y[j]);
        dx * dx + dy * dy < cutoff * cutoff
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
        self.medium.boundaries.as_ref().is_some_and(|b| {
            let radius = match self.medium.elements.body(k) {
                Some(body) => body.radius,
                None => self.law.radius(),
            };
            self.medium.wall_distances(b.width, k)[wall] < radius + margin
        })
    }

    /// Seconds spent in each phase of the steps so far.
    pub fn phases(&self) -> Phases {
        let mut phases = self.medium.phases;
        if let Some(parallel) = &self.medium.parallel {
            phases.shared += parallel.team.seconds_in_jobs();
        }
        phases
    }

    /// `v ← v + F/m·h` for every element and the piston, at `time`; a prescribed piston takes
    /// its stroke's velocity at `time`.
    pub(crate) fn kick(&mut self, h: f64, time: f64) {
        let mut clock = Instant::now();
        let (inertia, turning) = (self.inertia, self.turning());
        match self.team_for_elements() {
            Some(team) => {
                on_runs(&team, &mut self.medium.elements, |run| {
                    run.kick(&inertia, h, turning)
                });
            }
            None => self.medium.elements.kick(&inertia, h, turning),
        }
        if let Some((stroke, _)) = self.stroke() {
            self.medium.piston.velocity = 0.0 - stroke.speed(time);
        } else if let Some(b) = &self.medium.boundaries {
            self.medium.piston.velocity += self.piston_force(time) / b.piston_mass * h;
        }
        lap(&mut self.medium.phases.integration, &mut clock);
    }

    /// The first half of a step on the skin: `v ← v + F/m·h` at `time`, then `x ← x + v·dt`,
    /// `θ ← θ + ω·dt`, for the elements and the piston (a prescribed piston to its stroke's
    /// position); the elements in one pass that also checks them ([`Run::kick_and_drift`]).
    /// Returns the piston's drop `−V·dt` and whether
    /// `skin` is used up; fails if some element's state is not finite.
    pub(crate) fn kick_and_drift(
        &mut self,
        h: f64,
        time: f64,
        skin: &Skin,
    ) -> Result<(f64, bool), Fault> {
        let mut clock = Instant::now();
        let (inertia, dt, rotation) = (self.inertia, self.medium.settings.dt, self.rotation());
        let reach_squared = skin.reach_squared(self.medium.settings.margin);
        let drifted = match self.team_for_elements() {
            Some(team) => Drifted::of_runs(on_runs(&team, &mut self.medium.elements, |run| {
                let listed = skin.listed(run.first..run.first + run.x.len());
                run.kick_and_drift(&inertia, h, dt, listed, reach_squared, rotation)
            })),
            None => {
                let n = self.medium.elements.len();
                let listed = skin.listed(0..n);
                let mut run = self.medium.elements.run(0..n);
                run.kick_and_drift(&inertia, h, dt, listed, reach_squared, rotation)
            }
        };
        let drop = match self.stroke() {
            Some((stroke, start)) => {
                // The stroke's own positions: `y_{n+1} = y_0 − D(t_{n+1})`, at `−ΔD/dt`.
                let after = (self.medium.steps + 1) as f64 * dt;
                let drop = stroke.descent(after) - stroke.descent(time);
                self.medium.piston.velocity = (0.0 - drop) / dt;
                self.medium.piston.y = start - stroke.descent(after);
                drop
            }
            None => {
                if let Some(b) = &self.medium.boundaries {
                    self.medium.piston.velocity += self.piston_force(time) / b.piston_mass * h;
                }
                let drop = -self.medium.piston.velocity * dt;
                self.medium.piston.y -= drop;
                drop
            }
        };
        self.medium.steps += 1;
        lap(&mut self.medium.phases.integration, &mut clock);
        if let Some(element) = drifted.not_finite {
            return Err(Fault::NotFinite {
                what: format!("element {element}"),
                time: self.time(),
            });
        }
        let piston_moved = skin.piston_moved(self.medium.piston.y, self.medium.settings.margin);
        Ok((drop, drifted.moved || piston_moved))
    }

    /// Moves every element to a new position, velocity and spin, keeping angles and memory.
    pub(crate) fn place(&mut self, placements: &[Placement]) {
        self.medium.elements.place(placements);
        self.spinning = self.medium.elements.spins();
    }

    /// Forces and torques at the current positions (see [`super::forces`]): every candidate
    /// pair, then the listed element–plane pairs `walls` (sorted). `dt` is the step just taken
    /// (`None` for the initial evaluation).
    pub(crate) fn compute_forces(
        &mut self,
        dt: Option<f64>,
        walls: &[(u32, u8)],
    ) -> Result<(), Fault> {
        self.law.forces(&mut self.medium, dt, walls)?;
        if let Some(gravity) = self.gravity() {
            self.medium.elements.add_weight(self.inertia.mass, gravity);
        }
        let damping = self.medium.settings.local_damping;
        if damping > 0.0 {
            self.medium.unbalanced_force = self.medium.elements.damp(damping);
        }
        Ok(())
    }

    /// Gives the pairs and the planes' springs the states `contacts` lists (the rest stay
    /// fresh): a listed pair takes its state at once, another when it is listed. What the
    /// evaluation of fresh pairs before booked (touches, yields, dissipations) is forgotten:
    /// the forces are evaluated again from the seeds ([`Engine::start_contacts`]).
    pub(crate) fn seed_contacts(&mut self, contacts: &Contacts) {
        self.medium.accounts = Accounts::default();
        self.medium.pairs.seed(&contacts.pairs);
        if !self.medium.wall_shear.is_empty() && !contacts.wall_shear.is_empty() {
            self.medium.wall_shear.clone_from(&contacts.wall_shear);
        }
    }

    /// The contacts as they are now, to start another run from ([`Core::seed_contacts`]): every
    /// pair that carries something, marked as not pressing yet so that the run books its
    /// first touches, and the planes' springs.
    pub fn contact_states(&self) -> Contacts {
        let pairs = self
            .medium
            .pairs
            .pairs()
            .iter()
            .filter(|p| p.state.shear_force != 0.0 || p.state.history != [0.0; 2])
            .map(|p| {
                let state = PairState {
                    touching: false,
                    overlapping: false,
                    ..p.state
                };
                (p.i, p.j, state)
            })
            .collect();
        Contacts {
            pairs,
            wall_shear: self.medium.wall_shear.clone(),
        }
    }

    /// `Σ_k |F_k|` (N) over the elements at the last force pass, before the local damping took
    /// its part: what a settling phase watches fall (0 without local damping).
    pub fn unbalanced_force(&self) -> f64 {
        self.medium.unbalanced_force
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
        let dt = self.medium.settings.dt;
        let reaction_before = self.medium.piston.reaction;
        self.compute_forces(Some(dt), walls)?;
        let after = self.time();
        self.kick(0.5 * dt, after);
        let work = match (self.stroke(), &self.medium.boundaries) {
            // ½(f(t_n) + f(t_{n+1}))·drop, the quadrature the integrator uses.
            (None, Some(_)) => 0.5 * (self.load(before) + self.load(after)) * drop,
            // A stroke does the work of the elements' push over the step, by the same
            // quadrature, the change of the piston's own kinetic energy, and that of its
            // potential in a scene with gravity.
            (Some((stroke, _)), Some(b)) => {
                let (v0, v1) = (stroke.speed(before), stroke.speed(after));
                0.5 * (reaction_before + self.medium.piston.reaction) * drop
                    + 0.5 * b.piston_mass * (v1 * v1 - v0 * v0)
                    + self.piston_weight() * drop
            }
            (_, None) => 0.0,
        };
        self.medium.accounts.external_work += work;
        Ok(())
    }

    /// Fails if some element's state is not finite.
    pub(crate) fn check_finite(&mut self) -> Result<(), Fault> {
        let mut clock = Instant::now();
        let bad = match self.team_for_elements() {
            Some(team) => on_runs(&team, &mut self.medium.elements, |run| {
                run.first_not_finite()
            })
            .into_iter()
            .flatten()
            .next(),
            None => self.medium.elements.first_not_finite(),
        };
        lap(&mut self.medium.phases.checks, &mut clock);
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
        self.medium.pairs.relist(
            candidates,
            self.law.tangential(),
            &mut self.medium.accounts.friction,
        );
        self.candidates_changed();
    }

    /// The threads, when there are enough elements to share among them.
    pub(crate) fn team_for_elements(&self) -> Option<Arc<Team>> {
        self.medium
            .parallel
            .as_ref()
            .filter(|p| p.worth_elements(self.medium.elements.len()))
            .map(|p| Arc::clone(&p.team))
    }

    /// Tells the threaded force pass to rebuild its adjacency.
    fn candidates_changed(&mut self) {
        if let Some(parallel) = &mut self.medium.parallel {
            parallel.stale = true;
        }
    }

    /// The settings the run steps with.
    pub fn settings(&self) -> Settings {
        self.medium.settings
    }

    /// The elements' mass and moment of inertia.
    pub fn inertia(&self) -> Inertia {
        self.inertia
    }

    /// The elements' columns, to read.
    pub(crate) fn elements(&self) -> &Elements {
        &self.medium.elements
    }

    /// Angle of element k (rad).
    pub fn angle(&self, k: usize) -> f64 {
        self.medium.elements.angle[k]
    }

    /// Force on element k from the last force pass (N).
    pub fn force(&self, k: usize) -> [f64; 2] {
        [self.medium.elements.fx[k], self.medium.elements.fy[k]]
    }

    /// Torque on element k from the last force pass (N·m).
    pub fn torque(&self, k: usize) -> f64 {
        self.medium.elements.torque[k]
    }

    /// True when the candidates are exactly `candidates`, in order.
    pub(crate) fn lists(&self, candidates: &[(u32, u32)]) -> bool {
        self.medium.pairs.lists(candidates)
    }

    /// Remembers in `skin` the current positions as those of a new build.
    pub(crate) fn record_skin(&self, skin: &mut Skin) {
        skin.record(&self.medium.elements, self.medium.piston.y);
    }

    /// True when some element, or the piston, moved more than half of `margin` since `skin`
    /// was recorded.
    pub(crate) fn used_up(&self, skin: &Skin, margin: f64) -> bool {
        skin.used_up(&self.medium.elements, self.medium.piston.y, margin)
    }

    /// Counts a step an engine has integrated itself (Rapier's own step).
    pub(crate) fn count_step(&mut self) {
        self.medium.steps += 1;
    }

    /// Takes the motion of an integrator that moved the elements itself (Rapier's step):
    /// element k's centre, velocity and spin from `element(k)`, its angle turned by `ω·dt`, and
    /// the piston's face and (half-step) velocity, unless the piston follows a stroke, which
    /// puts it where [`Core::kick_and_drift`] would. Returns the piston's drop over the step.
    pub(crate) fn take_motion(
        &mut self,
        element: impl Fn(usize) -> ([f64; 2], [f64; 2], f64),
        piston: Option<(f64, f64)>,
    ) -> f64 {
        let dt = self.medium.settings.dt;
        let e = &mut self.medium.elements;
        for k in 0..e.len() {
            let ([x, y], [vx, vy], spin) = element(k);
            e.x[k] = x;
            e.y[k] = y;
            e.vx[k] = vx;
            e.vy[k] = vy;
            e.spin[k] = spin;
            e.angle[k] += e.spin[k] * dt;
        }
        if let Some((stroke, start)) = self.stroke() {
            let (before, after) = ((self.medium.steps - 1) as f64 * dt, self.time());
            let drop = stroke.descent(after) - stroke.descent(before);
            self.medium.piston.velocity = (0.0 - drop) / dt;
            self.medium.piston.y = start - stroke.descent(after);
            return drop;
        }
        if let Some((y, velocity)) = piston {
            self.medium.piston.y = y;
            self.medium.piston.velocity = velocity;
        }
        -self.medium.piston.velocity * dt
    }

    /// The velocities as they are now, to be put back by [`Core::restore_motion`].
    pub(crate) fn motion(&self) -> Motion {
        Motion {
            elements: self.medium.elements.clone(),
            piston_velocity: self.medium.piston.velocity,
        }
    }

    /// Puts back what [`Core::motion`] kept.
    pub(crate) fn restore_motion(&mut self, motion: Motion) {
        self.medium.elements = motion.elements;
        self.medium.piston.velocity = motion.piston_velocity;
    }

    /// Books the time since `clock` to finding candidates, and restarts it.
    pub(crate) fn lap_candidates(&mut self, clock: &mut Instant) {
        lap(&mut self.medium.phases.candidates, clock);
    }

    /// Forgets the time spent so far (that of setting the run up).
    pub(crate) fn clear_phases(&mut self) {
        self.medium.phases = Phases::default();
        self.clear_team_clock();
    }

    /// Starts the threads' clock of shared jobs again: [`Core::phases`] adds it to those booked.
    fn clear_team_clock(&self) {
        if let Some(parallel) = &self.medium.parallel {
            parallel.team.clear_clock();
        }
    }
}

/// The elements and the piston's velocity, kept aside while an engine looks at another.
pub(crate) struct Motion {
    elements: Elements,
    piston_velocity: f64,
}
