//! The hand-written reference engine (DESIGN §4): structure of arrays, a Verlet neighbour list
//! built from a cell list, walls and piston as analytic planes, velocity Verlet, f64.
//!
//! One step of length `dt`:
//! 1. half kick and drift: `v ← v + a·dt/2`, `x ← x + v·dt` (elements and piston);
//! 2. rebuild the neighbour list if some element moved more than `skin/2` since the last build;
//! 3. forces at the new positions with the half-step velocities ([`evaluate`]);
//! 4. half kick: `v ← v + a·dt/2`, so the stored velocities are synchronised again;
//! 5. the drive's work `½(f(t_n) + f(t_{n+1}))·(−Δy_p)`, the same quadrature the integrator uses.
//!
//! Pair state lives with the neighbour list, sorted by (i, j); at a rebuild it is merged into the
//! new list, and a pair that leaves the list with something to remember (a plastic flat) waits in
//! a dormant map until it comes back. Forces are summed in list order: same input, same bits.

use std::collections::{BTreeMap, HashSet};

use nalgebra::Vector2;

use super::cells::close_pairs;
use super::{Boundaries, Fault, Inertia, Placement};
use crate::contact::energy::{spring_energy, stored_normal_energy, wall_energy};
use crate::contact::normal::Branch;
use crate::contact::pair::{evaluate, Element, PairState};
use crate::contact::wall::{wall_contact, WallSlip};
use crate::contact::ContactLaw;
use crate::harness::ledger::Ledger;

/// Settings of the reference engine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Time step (s).
    pub dt: f64,
    /// Verlet skin (m): pairs closer than `2r + skin` are listed.
    pub skin: f64,
    /// Largest approach δ/r tolerated before the run stops.
    pub max_approach_over_r: f64,
}

/// A listed pair with its state and what its last evaluation found.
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

/// The four planes of the box in the order left, right, bottom, piston.
const WALLS: usize = 4;

/// The piston body: a plate moving only vertically.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Piston {
    y: f64,
    velocity: f64,
    /// Force of the elements on the piston (N, upwards positive).
    reaction: f64,
}

/// The reference engine's state.
pub struct Reference {
    law: ContactLaw,
    inertia: Inertia,
    settings: Settings,
    steps: u64,
    x: Vec<f64>,
    y: Vec<f64>,
    vx: Vec<f64>,
    vy: Vec<f64>,
    angle: Vec<f64>,
    spin: Vec<f64>,
    fx: Vec<f64>,
    fy: Vec<f64>,
    torque: Vec<f64>,
    listed_x: Vec<f64>,
    listed_y: Vec<f64>,
    pairs: Vec<Pair>,
    dormant: BTreeMap<(u32, u32), PairState>,
    boundaries: Option<Boundaries>,
    piston: Piston,
    wall_shear: Vec<[f64; WALLS]>,
    plastic_energy: f64,
    friction_energy: f64,
    external_work: f64,
    touched: HashSet<(u32, u32)>,
    yielded: HashSet<(u32, u32)>,
    max_approach: f64,
    rebuilds: u64,
}

impl Reference {
    /// Sets up the elements, lists their pairs and evaluates the initial forces.
    pub fn new(
        law: ContactLaw,
        inertia: Inertia,
        settings: Settings,
        placements: &[Placement],
        boundaries: Option<Boundaries>,
    ) -> Result<Self, Fault> {
        let column = |f: fn(&Placement) -> f64| placements.iter().map(f).collect::<Vec<_>>();
        let count = placements.len();
        let mut engine = Reference {
            law,
            inertia,
            settings,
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
            listed_x: Vec::new(),
            listed_y: Vec::new(),
            pairs: Vec::new(),
            dormant: BTreeMap::new(),
            piston: Piston {
                y: boundaries.map_or(0.0, |b| b.piston_y),
                velocity: 0.0,
                reaction: 0.0,
            },
            boundaries,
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
            rebuilds: 0,
        };
        engine.rebuild();
        engine.compute_forces(None)?;
        Ok(engine)
    }

    /// Advances one step of velocity Verlet.
    pub fn step(&mut self) -> Result<(), Fault> {
        let dt = self.settings.dt;
        let half = 0.5 * dt;
        let (inv_mass, inv_moment) = (1.0 / self.inertia.mass, 1.0 / self.inertia.moment);
        for k in 0..self.x.len() {
            self.vx[k] += self.fx[k] * inv_mass * half;
            self.vy[k] += self.fy[k] * inv_mass * half;
            self.spin[k] += self.torque[k] * inv_moment * half;
            self.x[k] += self.vx[k] * dt;
            self.y[k] += self.vy[k] * dt;
            self.angle[k] += self.spin[k] * dt;
        }
        let time_before = self.time();
        let mut piston_drop = 0.0;
        if let Some(b) = self.boundaries {
            self.piston.velocity += self.piston_force(time_before) / b.piston_mass * half;
            piston_drop = -self.piston.velocity * dt;
            self.piston.y -= piston_drop;
        }
        self.steps += 1;
        self.check_finite()?;
        if self.needs_rebuild() {
            self.rebuild();
        }
        self.compute_forces(Some(dt))?;
        for k in 0..self.x.len() {
            self.vx[k] += self.fx[k] * inv_mass * half;
            self.vy[k] += self.fy[k] * inv_mass * half;
            self.spin[k] += self.torque[k] * inv_moment * half;
        }
        if let Some(b) = self.boundaries {
            let time = self.time();
            self.piston.velocity += self.piston_force(time) / b.piston_mass * half;
            let drive = 0.5 * (b.drive.force(time_before) + b.drive.force(time));
            self.external_work += drive * piston_drop;
        }
        Ok(())
    }

    /// Puts every element at a new position with a new velocity and spin, keeping body angles
    /// and all pair memory (a binary collision sent in again, say), and re-evaluates the forces.
    pub fn relaunch(&mut self, placements: &[Placement]) -> Result<(), Fault> {
        assert_eq!(placements.len(), self.len(), "one placement per element");
        for (k, p) in placements.iter().enumerate() {
            [self.x[k], self.y[k]] = p.position;
            [self.vx[k], self.vy[k]] = p.velocity;
            self.spin[k] = p.spin;
        }
        self.rebuild();
        self.compute_forces(None)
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

    /// Body angle of element k (rad).
    pub fn angle(&self, k: usize) -> f64 {
        self.angle[k]
    }

    /// Height of the piston's lower face (m) and its velocity (m/s).
    pub fn piston(&self) -> (f64, f64) {
        (self.piston.y, self.piston.velocity)
    }

    /// Force of the elements on the piston (N, upwards positive).
    pub fn piston_reaction(&self) -> f64 {
        self.piston.reaction
    }

    /// The listed pairs, sorted by (i, j).
    pub fn pairs(&self) -> &[Pair] {
        &self.pairs
    }

    /// The state of pair (i, j), i < j, wherever it is kept.
    pub fn pair_state(&self, i: u32, j: u32) -> Option<PairState> {
        match self.pairs.binary_search_by_key(&(i, j), |p| (p.i, p.j)) {
            Ok(k) => Some(self.pairs[k].state),
            Err(_) => self.dormant.get(&(i, j)).copied(),
        }
    }

    /// Pairs that have ever touched, and those of them that went past `δ_pl`.
    pub fn pair_counts(&self) -> (usize, usize) {
        (self.touched.len(), self.yielded.len())
    }

    /// Largest approach δ (m) of any pair so far.
    pub fn max_approach(&self) -> f64 {
        self.max_approach
    }

    /// Neighbour-list builds so far, the first included.
    pub fn rebuilds(&self) -> u64 {
        self.rebuilds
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

    /// Net force on the piston (N, upwards positive): the elements' push minus the drive.
    fn piston_force(&self, time: f64) -> f64 {
        let drive = self.boundaries.map_or(0.0, |b| b.drive.force(time));
        self.piston.reaction - drive
    }

    fn check_finite(&self) -> Result<(), Fault> {
        let bad = (0..self.len()).find(|&k| {
            !(self.x[k].is_finite()
                && self.y[k].is_finite()
                && self.vx[k].is_finite()
                && self.vy[k].is_finite()
                && self.spin[k].is_finite())
        });
        match bad {
            Some(element) => Err(Fault::NotFinite {
                element,
                time: self.time(),
            }),
            None => Ok(()),
        }
    }

    fn needs_rebuild(&self) -> bool {
        let limit = 0.25 * self.settings.skin * self.settings.skin;
        (0..self.len()).any(|k| {
            let (dx, dy) = (self.x[k] - self.listed_x[k], self.y[k] - self.listed_y[k]);
            dx * dx + dy * dy > limit
        })
    }

    /// Lists the pairs closer than `2r + skin`, carrying every pair's state over.
    fn rebuild(&mut self) {
        let cutoff = 2.0 * self.law.radius + self.settings.skin;
        let candidates = close_pairs(&self.x, &self.y, cutoff);
        let mut old = std::mem::take(&mut self.pairs).into_iter().peekable();
        let mut listed = Vec::with_capacity(candidates.len());
        for (i, j) in candidates {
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
        self.listed_x.clone_from(&self.x);
        self.listed_y.clone_from(&self.y);
        self.rebuilds += 1;
    }

    /// A pair leaves the neighbour list: keep it only if it remembers something.
    fn retire(&mut self, pair: Pair) {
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

    fn compute_forces(&mut self, dt: Option<f64>) -> Result<(), Fault> {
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
            let out = match result {
                Ok(out) => out,
                Err(_) => {
                    outcome = Err(self.overlap(format!("elements {i} and {j}"), self.law.radius));
                    break;
                }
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
            self.wall_forces(&b, dt, safe_approach)?;
        }
        Ok(())
    }

    fn wall_forces(&mut self, b: &Boundaries, dt: Option<f64>, safe: f64) -> Result<(), Fault> {
        const INWARD: [[f64; 2]; WALLS] = [[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]];
        const NAMES: [&str; WALLS] = ["left wall", "right wall", "bottom wall", "piston"];
        let radius = self.law.radius;
        let mut reaction = 0.0;
        for k in 0..self.len() {
            let distances = self.wall_distances(b, k);
            for wall in 0..WALLS {
                let shear = self.wall_shear.get(k).map_or(0.0, |s| s[wall]);
                if distances[wall] >= radius && shear == 0.0 {
                    continue;
                }
                if radius - distances[wall] > safe {
                    return Err(self.overlap(
                        format!("element {k} and the {}", NAMES[wall]),
                        radius - distances[wall],
                    ));
                }
                let inward = Vector2::new(INWARD[wall][0], INWARD[wall][1]);
                let slip = dt.map(|dt| {
                    let velocity = Vector2::new(self.vx[k], self.vy[k]);
                    let mut closing = velocity.dot(&inward);
                    if wall == 3 {
                        closing += self.piston.velocity;
                    }
                    WallSlip {
                        velocity,
                        spin: self.spin[k],
                        mid_distance: distances[wall] - closing * 0.5 * dt,
                        dt,
                    }
                });
                let out = wall_contact(&self.law, inward, distances[wall], shear, slip);
                if let Some(s) = self.wall_shear.get_mut(k) {
                    s[wall] = out.shear_force;
                }
                self.friction_energy += out.friction_dissipation;
                self.fx[k] += out.force.x;
                self.fy[k] += out.force.y;
                self.torque[k] += out.torque;
                if wall == 3 {
                    reaction -= out.force.y;
                }
            }
        }
        self.piston.reaction = reaction;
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
