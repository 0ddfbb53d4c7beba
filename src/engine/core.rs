//! The state both engines share and the force pass they both run.
//!
//! [`Core`] holds the elements as a structure of arrays (x, y, vx, vy, θ, ω, fx, fy, τ), the
//! piston, the pair table and the energy bookkeeping. An engine decides how the elements move
//! and which pairs are candidates; [`Core::compute_forces`] then evaluates every candidate pair
//! with [`evaluate`] in (i, j) order and every element–plane contact in (element, plane) order,
//! so that two engines given the same candidates sum the same forces in the same order.
//!
//! Velocities in the arrays are synchronised (full-step) between steps; during the force pass of
//! a step they are the half-step velocities of velocity Verlet (see [`crate::contact::pair`]);
//! at the initial pass (no step, `dt = None`) they are the synchronised ones and unused.

use std::collections::{BTreeMap, HashSet};

use nalgebra::Vector2;

use super::{Boundaries, Fault, Inertia, Placement};
use crate::contact::energy::{spring_energy, stored_normal_energy, wall_energy};
use crate::contact::normal::Branch;
use crate::contact::pair::{evaluate, Element, PairState};
use crate::contact::wall::{wall_contact, WallSlip};
use crate::contact::ContactLaw;
use crate::harness::ledger::Ledger;

/// Settings of an engine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Time step (s).
    pub dt: f64,
    /// Margin of the candidate pairs (m): the Verlet skin of the reference engine (pairs closer
    /// than `2r + margin` are listed), the prediction distance of Rapier's narrow phase.
    pub margin: f64,
    /// Largest approach δ/r tolerated before the run stops.
    pub max_approach_over_r: f64,
    /// How the Rapier engine switches Rapier's response off (ignored by the reference).
    pub response: super::Response,
}

/// A candidate pair with its state and what its last evaluation found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pair {
    /// Lower index.
    pub i: u32,
    /// Higher index.
    pub j: u32,
    /// The pair's memory.
    pub state: PairState,
    /// Approach δ at the last evaluation (m).
    pub approach: f64,
    /// `F_n` at the last evaluation (N).
    pub normal_force: f64,
    /// Branch of the normal law at the last evaluation.
    pub branch: Branch,
}

/// The planes of the box, in the order the force pass takes them.
pub const WALLS: usize = 4;
/// Their names, for messages.
pub const WALL_NAMES: [&str; WALLS] = ["left wall", "right wall", "bottom wall", "piston"];
/// Their inward unit normals.
const INWARD: [[f64; 2]; WALLS] = [[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]];
/// Index of the piston among the planes.
pub const PISTON: usize = 3;

/// Which element–plane contacts a force pass examines.
pub enum WallCandidates<'a> {
    /// Every element against every plane (the reference engine).
    All,
    /// These (element, plane) pairs, sorted (from a broad phase).
    Listed(&'a [(u32, u8)]),
}

/// The piston: a plate moving only vertically.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Piston {
    /// Height of its lower face (m).
    pub y: f64,
    /// Velocity (m/s, up positive); synchronised between steps.
    pub velocity: f64,
    /// Force of the elements on it (N, up positive).
    pub reaction: f64,
}

/// Elements, piston, pairs and the energy bookkeeping.
pub struct Core {
    pub(crate) law: ContactLaw,
    pub(crate) inertia: Inertia,
    pub(crate) settings: Settings,
    pub(crate) boundaries: Option<Boundaries>,
    pub(crate) steps: u64,
    pub(crate) x: Vec<f64>,
    pub(crate) y: Vec<f64>,
    pub(crate) vx: Vec<f64>,
    pub(crate) vy: Vec<f64>,
    pub(crate) angle: Vec<f64>,
    pub(crate) spin: Vec<f64>,
    pub(crate) fx: Vec<f64>,
    pub(crate) fy: Vec<f64>,
    pub(crate) torque: Vec<f64>,
    pub(crate) piston: Piston,
    pairs: Vec<Pair>,
    dormant: BTreeMap<(u32, u32), PairState>,
    wall_shear: Vec<[f64; WALLS]>,
    plastic_energy: f64,
    friction_energy: f64,
    pub(crate) external_work: f64,
    touched: HashSet<(u32, u32)>,
    yielded: HashSet<(u32, u32)>,
    max_approach: f64,
}

impl Core {
    /// Elements at rest angles, placed as given; no pairs yet.
    pub(crate) fn new(
        law: ContactLaw,
        inertia: Inertia,
        settings: Settings,
        placements: &[Placement],
        boundaries: Option<Boundaries>,
    ) -> Self {
        let column = |f: fn(&Placement) -> f64| placements.iter().map(f).collect::<Vec<_>>();
        let count = placements.len();
        Core {
            law,
            inertia,
            settings,
            boundaries,
            steps: 0,
            x: column(|p| p.position[0]),
            y: column(|p| p.position[1]),
            vx: column(|p| p.velocity[0]),
            vy: column(|p| p.velocity[1]),
            angle: vec![0.0; count],
            spin: column(|p| p.spin),
            fx: vec![0.0; count],
            fy: vec![0.0; count],
            torque: vec![0.0; count],
            piston: Piston {
                y: boundaries.map_or(0.0, |b| b.piston_y),
                ..Piston::default()
            },
            pairs: Vec::new(),
            dormant: BTreeMap::new(),
            wall_shear: if law.has_wall_friction() {
                vec![[0.0; WALLS]; count]
            } else {
                Vec::new()
            },
            plastic_energy: 0.0,
            friction_energy: 0.0,
            external_work: 0.0,
            touched: HashSet::new(),
            yielded: HashSet::new(),
            max_approach: 0.0,
        }
    }

    /// Moves every element to a new position, velocity and spin, keeping angles and memory.
    pub(crate) fn place(&mut self, placements: &[Placement]) {
        assert_eq!(placements.len(), self.len(), "one placement per element");
        for (k, p) in placements.iter().enumerate() {
            [self.x[k], self.y[k]] = p.position;
            [self.vx[k], self.vy[k]] = p.velocity;
            self.spin[k] = p.spin;
        }
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.settings.dt
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Number of elements.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True when there are no elements.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Centre of element k (m).
    pub fn position(&self, k: usize) -> [f64; 2] {
        [self.x[k], self.y[k]]
    }

    /// Velocity of element k (m/s), synchronised with the positions.
    pub fn velocity(&self, k: usize) -> [f64; 2] {
        [self.vx[k], self.vy[k]]
    }

    /// Angular velocity of element k (rad/s).
    pub fn spin(&self, k: usize) -> f64 {
        self.spin[k]
    }

    /// Height of the piston's lower face (m) and its velocity (m/s).
    pub fn piston(&self) -> (f64, f64) {
        (self.piston.y, self.piston.velocity)
    }

    /// Force of the elements on the piston (N, upwards positive).
    pub fn piston_reaction(&self) -> f64 {
        self.piston.reaction
    }

    /// The candidate pairs, sorted by (i, j).
    pub fn pairs(&self) -> &[Pair] {
        &self.pairs
    }

    /// Candidate pair (i, j), i < j, if listed.
    pub fn pair(&self, i: u32, j: u32) -> Option<&Pair> {
        self.pairs
            .binary_search_by_key(&(i, j), |p| (p.i, p.j))
            .ok()
            .map(|k| &self.pairs[k])
    }

    /// The state of pair (i, j), i < j, wherever it is kept.
    pub fn pair_state(&self, i: u32, j: u32) -> Option<PairState> {
        self.pair(i, j)
            .map(|p| p.state)
            .or_else(|| self.dormant.get(&(i, j)).copied())
    }

    /// Pairs that have ever touched, and those of them that went past `δ_pl`.
    pub fn pair_counts(&self) -> (usize, usize) {
        (self.touched.len(), self.yielded.len())
    }

    /// Pairs pressing now, and those of them on the plastic branch.
    pub fn contacts(&self) -> (usize, usize) {
        let touching = self.pairs.iter().filter(|p| p.state.touching).count();
        let plastic = self
            .pairs
            .iter()
            .filter(|p| p.branch == Branch::Plastic)
            .count();
        (touching, plastic)
    }

    /// Largest approach δ (m) of any pair so far.
    pub fn max_approach(&self) -> f64 {
        self.max_approach
    }

    /// Largest speed of any element (m/s), the piston included.
    pub fn max_speed(&self) -> f64 {
        let squared = (0..self.len())
            .map(|k| self.vx[k] * self.vx[k] + self.vy[k] * self.vy[k])
            .fold(0.0, f64::max);
        squared.sqrt().max(self.piston.velocity.abs())
    }

    /// Every energy of the ledger at the current, synchronised state.
    pub fn ledger(&self) -> Ledger {
        let half_mass = 0.5 * self.inertia.mass;
        let kinetic = (0..self.len())
            .map(|k| half_mass * (self.vx[k] * self.vx[k] + self.vy[k] * self.vy[k]))
            .sum();
        let rotational = 0.5 * self.inertia.moment * self.spin.iter().map(|w| w * w).sum::<f64>();
        let mut potential: f64 = self
            .pairs
            .iter()
            .map(|p| {
                stored_normal_energy(&self.law, p.approach, p.state.normal)
                    + spring_energy(&self.law, p.state.shear_force)
            })
            .sum();
        let mut piston = 0.0;
        if let Some(b) = self.boundaries {
            for k in 0..self.len() {
                let distances = self.wall_distances(&b, k);
                for (wall, distance) in distances.iter().enumerate() {
                    potential += wall_energy(&self.law, self.law.radius - distance);
                    if let Some(shear) = self.wall_shear.get(k) {
                        potential += spring_energy(&self.law, shear[wall]);
                    }
                }
            }
            piston = 0.5 * b.piston_mass * self.piston.velocity * self.piston.velocity;
        }
        Ledger {
            kinetic,
            rotational,
            potential,
            plastic: self.plastic_energy,
            friction: self.friction_energy,
            piston,
            external_work: self.external_work,
        }
    }

    /// Net force on the piston (N, upwards positive) at `time`: the elements' push minus the
    /// drive.
    pub(crate) fn piston_force(&self, time: f64) -> f64 {
        let drive = self.boundaries.map_or(0.0, |b| b.drive.force(time));
        self.piston.reaction - drive
    }

    /// `v ← v + F/m·h` for every element and the piston, at `time`.
    pub(crate) fn kick(&mut self, h: f64, time: f64) {
        let (inv_mass, inv_moment) = (1.0 / self.inertia.mass, 1.0 / self.inertia.moment);
        for k in 0..self.len() {
            self.vx[k] += self.fx[k] * inv_mass * h;
            self.vy[k] += self.fy[k] * inv_mass * h;
            self.spin[k] += self.torque[k] * inv_moment * h;
        }
        if let Some(b) = self.boundaries {
            self.piston.velocity += self.piston_force(time) / b.piston_mass * h;
        }
    }

    /// The end of a velocity-Verlet step whose drift has been done: forces at the new positions
    /// (with the half-step velocities), the second half kick, and the drive's work over the step
    /// that began at `before` and moved the piston down by `drop`.
    pub(crate) fn finish_step(
        &mut self,
        walls: WallCandidates,
        before: f64,
        drop: f64,
    ) -> Result<(), Fault> {
        let dt = self.settings.dt;
        self.compute_forces(Some(dt), walls)?;
        let after = self.time();
        self.kick(0.5 * dt, after);
        self.book_drive_work(before, after, drop);
        Ok(())
    }

    /// Books the drive's work over a step that moved the piston down by `drop` between the
    /// times `before` and `after`: `½(f(t_n) + f(t_{n+1}))·drop`.
    fn book_drive_work(&mut self, before: f64, after: f64, drop: f64) {
        if let Some(b) = self.boundaries {
            self.external_work += 0.5 * (b.drive.force(before) + b.drive.force(after)) * drop;
        }
    }

    /// Fails if some element's state is not finite.
    pub(crate) fn check_finite(&self) -> Result<(), Fault> {
        let bad = (0..self.len()).find(|&k| {
            !(self.x[k].is_finite()
                && self.y[k].is_finite()
                && self.vx[k].is_finite()
                && self.vy[k].is_finite()
                && self.spin[k].is_finite())
        });
        match bad {
            Some(element) => Err(Fault::NotFinite {
                what: format!("element {element}"),
                time: self.time(),
            }),
            None => Ok(()),
        }
    }

    /// Replaces the candidate pairs by `candidates` (sorted, i < j), carrying every pair's
    /// state over; a pair that leaves with something to remember waits in the dormant map.
    pub(crate) fn relist(&mut self, candidates: &[(u32, u32)]) {
        let mut old = std::mem::take(&mut self.pairs).into_iter().peekable();
        let mut listed = Vec::with_capacity(candidates.len());
        for &(i, j) in candidates {
            while let Some(p) = old.next_if(|p| (p.i, p.j) < (i, j)) {
                self.retire(p);
            }
            let carried = old.next_if(|p| (p.i, p.j) == (i, j));
            listed.push(carried.unwrap_or_else(|| Pair {
                i,
                j,
                state: self.dormant.remove(&(i, j)).unwrap_or_default(),
                approach: 0.0,
                normal_force: 0.0,
                branch: Branch::Apart,
            }));
        }
        for p in old {
            self.retire(p);
        }
        self.pairs = listed;
    }

    fn retire(&mut self, mut pair: Pair) {
        // A pair leaves the candidates only when apart; a spring it still carries (it separated
        // by more than the margin within one step) is released, its energy dissipated.
        self.friction_energy += spring_energy(&self.law, pair.state.shear_force);
        pair.state.shear_force = 0.0;
        pair.state.touching = false;
        if !pair.state.is_blank() {
            self.dormant.insert((pair.i, pair.j), pair.state);
        }
    }

    fn element(&self, k: usize) -> Element {
        Element {
            position: Vector2::new(self.x[k], self.y[k]),
            velocity: Vector2::new(self.vx[k], self.vy[k]),
            angle: self.angle[k],
            spin: self.spin[k],
        }
    }

    /// Distances of element k from the left, right, bottom and piston planes.
    fn wall_distances(&self, b: &Boundaries, k: usize) -> [f64; WALLS] {
        [
            self.x[k],
            b.width - self.x[k],
            self.y[k],
            self.piston.y - self.y[k],
        ]
    }

    /// Forces and torques at the current positions: every candidate pair, then the planes.
    /// `dt` is the step just taken (`None` for the initial evaluation).
    pub(crate) fn compute_forces(
        &mut self,
        dt: Option<f64>,
        walls: WallCandidates,
    ) -> Result<(), Fault> {
        self.fx.fill(0.0);
        self.fy.fill(0.0);
        self.torque.fill(0.0);
        let safe_approach = self.settings.max_approach_over_r * self.law.radius;
        let mut pairs = std::mem::take(&mut self.pairs);
        let mut outcome = Ok(());
        for pair in pairs.iter_mut() {
            let (i, j) = (pair.i as usize, pair.j as usize);
            let was_touching = pair.state.touching;
            let result = evaluate(
                &self.law,
                &self.element(i),
                &self.element(j),
                dt,
                &mut pair.state,
            );
            let Ok(out) = result else {
                outcome = Err(self.overlap(format!("elements {i} and {j}"), self.law.radius));
                break;
            };
            pair.approach = out.approach;
            pair.normal_force = out.normal_force;
            pair.branch = out.branch;
            self.friction_energy += out.friction_dissipation;
            if out.normal_force == 0.0 && out.force_on_i == Vector2::zeros() {
                continue;
            }
            if out.approach > safe_approach {
                outcome = Err(self.overlap(format!("elements {i} and {j}"), out.approach));
                break;
            }
            self.max_approach = self.max_approach.max(out.approach);
            if !was_touching && pair.state.touching {
                self.touched.insert((pair.i, pair.j));
            }
            if out.branch == Branch::Plastic {
                self.yielded.insert((pair.i, pair.j));
            }
            self.plastic_energy += out.plastic_dissipation;
            self.fx[i] += out.force_on_i.x;
            self.fy[i] += out.force_on_i.y;
            self.fx[j] -= out.force_on_i.x;
            self.fy[j] -= out.force_on_i.y;
            self.torque[i] += out.torque;
            self.torque[j] += out.torque;
        }
        self.pairs = pairs;
        outcome?;
        if let Some(b) = self.boundaries {
            self.piston.reaction = 0.0;
            match walls {
                WallCandidates::All => {
                    for k in 0..self.len() {
                        for wall in 0..WALLS {
                            self.wall_force(&b, k, wall, dt, safe_approach)?;
                        }
                    }
                }
                WallCandidates::Listed(listed) => {
                    for &(k, wall) in listed {
                        self.wall_force(&b, k as usize, wall as usize, dt, safe_approach)?;
                    }
                }
            }
        }
        Ok(())
    }

    fn wall_force(
        &mut self,
        b: &Boundaries,
        k: usize,
        wall: usize,
        dt: Option<f64>,
        safe_approach: f64,
    ) -> Result<(), Fault> {
        let radius = self.law.radius;
        let distance = self.wall_distances(b, k)[wall];
        let shear = self.wall_shear.get(k).map_or(0.0, |s| s[wall]);
        if distance >= radius && shear == 0.0 {
            return Ok(());
        }
        if radius - distance > safe_approach {
            return Err(self.overlap(
                format!("element {k} and the {}", WALL_NAMES[wall]),
                radius - distance,
            ));
        }
        let inward = Vector2::new(INWARD[wall][0], INWARD[wall][1]);
        let slip = dt.map(|dt| {
            let velocity = Vector2::new(self.vx[k], self.vy[k]);
            let mut closing = velocity.dot(&inward);
            if wall == PISTON {
                closing += self.piston.velocity;
            }
            WallSlip {
                velocity,
                spin: self.spin[k],
                mid_distance: distance - closing * 0.5 * dt,
                dt,
            }
        });
        let out = wall_contact(&self.law, inward, distance, shear, slip);
        if let Some(s) = self.wall_shear.get_mut(k) {
            s[wall] = out.shear_force;
        }
        self.friction_energy += out.friction_dissipation;
        self.fx[k] += out.force.x;
        self.fy[k] += out.force.y;
        self.torque[k] += out.torque;
        if wall == PISTON {
            self.piston.reaction -= out.force.y;
        }
        Ok(())
    }

    fn overlap(&self, what: String, approach: f64) -> Fault {
        Fault::Overlap {
            what,
            approach_over_r: approach / self.law.radius,
            limit: self.settings.max_approach_over_r,
            time: self.time(),
        }
    }
}
