//! The moving parts: the elements as a structure of arrays and the piston.
//!
//! Velocities are synchronised (full-step) between steps; during the force pass of a step they
//! are the half-step velocities of velocity Verlet (docs/model.md §6).

use super::setup::{Inertia, Placement, Sizes};

use serde::{Deserialize, Serialize};

/// Every element's state and the force on it, one array per quantity.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Elements {
    /// Centres (m).
    pub x: Vec<f64>,
    /// Centres (m).
    pub y: Vec<f64>,
    /// Velocities (m/s).
    pub vx: Vec<f64>,
    /// Velocities (m/s).
    pub vy: Vec<f64>,
    /// Body angles (rad), for the eq. (6) rotation test.
    pub angle: Vec<f64>,
    /// Angular velocities (rad/s).
    pub spin: Vec<f64>,
    /// Forces (N).
    pub fx: Vec<f64>,
    /// Forces (N).
    pub fy: Vec<f64>,
    /// Torques (N·m).
    pub torque: Vec<f64>,
    /// Each element's radius, mass and moment in a polydisperse medium (empty in a medium of
    /// one size). They are the scene's, not the run's state: a checkpoint does not hold them.
    #[serde(skip)]
    pub sizes: Sizes,
}

impl Elements {
    /// Elements at rest angles, placed as given, with no force on them.
    pub fn new(placements: &[Placement]) -> Self {
        let column = |f: fn(&Placement) -> f64| placements.iter().map(f).collect::<Vec<_>>();
        let count = placements.len();
        Elements {
            x: column(|p| p.position[0]),
            y: column(|p| p.position[1]),
            vx: column(|p| p.velocity[0]),
            vy: column(|p| p.velocity[1]),
            angle: vec![0.0; count],
            spin: column(|p| p.spin),
            fx: vec![0.0; count],
            fy: vec![0.0; count],
            torque: vec![0.0; count],
            sizes: Sizes::default(),
        }
    }

    /// Number of elements.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether some element's spin is not zero.
    pub fn spins(&self) -> bool {
        self.spin.iter().any(|&w| w != 0.0)
    }

    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Moves every element to a new position, velocity and spin, keeping the angles.
    pub fn place(&mut self, placements: &[Placement]) {
        assert_eq!(placements.len(), self.len(), "one placement per element");
        for (k, p) in placements.iter().enumerate() {
            [self.x[k], self.y[k]] = p.position;
            [self.vx[k], self.vy[k]] = p.velocity;
            self.spin[k] = p.spin;
        }
    }

    /// `v ← v + F/m·h`, and `ω ← ω + τ/I·h` when `turning`.
    pub fn kick(&mut self, inertia: &Inertia, h: f64, turning: bool) {
        self.run(0..self.len()).kick(inertia, h, turning);
    }

    /// The elements `range`, to move.
    pub fn run<'a>(&'a mut self, range: std::ops::Range<usize>) -> Run<'a> {
        let Elements {
            x,
            y,
            vx,
            vy,
            angle,
            spin,
            fx,
            fy,
            torque,
            sizes,
        } = self;
        // A medium of one size has no columns of sizes: its runs have none either.
        let sized = |column: &'a [f64]| -> &'a [f64] {
            if column.is_empty() {
                column
            } else {
                &column[range.clone()]
            }
        };
        Run {
            first: range.start,
            radius: sized(&sizes.radius),
            mass: sized(&sizes.mass),
            moment: sized(&sizes.moment),
            x: &mut x[range.clone()],
            y: &mut y[range.clone()],
            vx: &mut vx[range.clone()],
            vy: &mut vy[range.clone()],
            angle: &mut angle[range.clone()],
            spin: &mut spin[range.clone()],
            fx: &mut fx[range.clone()],
            fy: &mut fy[range.clone()],
            torque: &mut torque[range],
        }
    }

    /// The elements cut into the consecutive `ranges` (in order, each starting where the one
    /// before ends), to move each run on its own thread.
    pub fn runs(&mut self, ranges: &[std::ops::Range<usize>]) -> Vec<Run<'_>> {
        let start = ranges.first().map_or(0, |r| r.start);
        let mut rest = self.run(start..self.len());
        let mut runs = Vec::with_capacity(ranges.len());
        for range in ranges {
            let (mine, later) = rest.split_at(range.end - range.start);
            runs.push(mine);
            rest = later;
        }
        runs
    }

    /// Sets every force to zero, and every torque when `turning` (without, none is ever set).
    pub fn clear_forces(&mut self, turning: bool) {
        self.fx.fill(0.0);
        self.fy.fill(0.0);
        if turning {
            self.torque.fill(0.0);
        }
    }

    /// The first element whose position, velocity or spin is not finite.
    pub fn first_not_finite(&mut self) -> Option<usize> {
        self.run(0..self.len()).first_not_finite()
    }

    /// Largest speed of any element (m/s).
    pub fn max_speed(&self) -> f64 {
        (0..self.len())
            .map(|k| self.vx[k] * self.vx[k] + self.vy[k] * self.vy[k])
            .fold(0.0, f64::max)
            .sqrt()
    }

    /// `Σ½mv²` (J), `mass` the scene's element's.
    pub fn kinetic_energy(&self, mass: f64) -> f64 {
        if !self.sizes.is_empty() {
            return (0..self.len())
                .map(|k| {
                    0.5 * self.sizes.mass[k] * (self.vx[k] * self.vx[k] + self.vy[k] * self.vy[k])
                })
                .sum();
        }
        let half_mass = 0.5 * mass;
        (0..self.len())
            .map(|k| half_mass * (self.vx[k] * self.vx[k] + self.vy[k] * self.vy[k]))
            .sum()
    }

    /// `−Σ m g·x` (J): the potential of the elements' weight in the field `gravity`, zero at
    /// the origin (the floor, for the vertical part).
    pub fn gravitational_energy(&self, mass: f64, gravity: [f64; 2]) -> f64 {
        let [gx, gy] = gravity;
        if !self.sizes.is_empty() {
            return -(0..self.len())
                .map(|k| self.sizes.mass[k] * (gx * self.x[k] + gy * self.y[k]))
                .sum::<f64>();
        }
        -mass
            * (0..self.len())
                .map(|k| gx * self.x[k] + gy * self.y[k])
                .sum::<f64>()
    }

    /// Adds every element's weight `m g` (N) to its force, `mass` the scene's element's.
    pub fn add_weight(&mut self, mass: f64, gravity: [f64; 2]) {
        if !self.sizes.is_empty() {
            for (k, m) in self.sizes.mass.iter().enumerate() {
                self.fx[k] += m * gravity[0];
                self.fy[k] += m * gravity[1];
            }
            return;
        }
        let [wx, wy] = [mass * gravity[0], mass * gravity[1]];
        for force in &mut self.fx {
            *force += wx;
        }
        for force in &mut self.fy {
            *force += wy;
        }
    }

    /// Cundall's local damping `α`: every force component `F` becomes `F − α|F|·sign(v)` with
    /// `v` the (half-step) velocity along it, and every torque alike with the spin; returns
    /// `Σ|F_k|` (N) before it.
    pub fn damp(&mut self, damping: f64) -> f64 {
        let mut unbalanced = 0.0;
        for k in 0..self.len() {
            let (fx, fy) = (self.fx[k], self.fy[k]);
            unbalanced += fx.hypot(fy);
            self.fx[k] = fx - damping * fx.abs() * signum(self.vx[k]);
            self.fy[k] = fy - damping * fy.abs() * signum(self.vy[k]);
            let torque = self.torque[k];
            self.torque[k] = torque - damping * torque.abs() * signum(self.spin[k]);
        }
        unbalanced
    }

    /// `Σ½Iω²` (J), `moment` the scene's element's.
    pub fn rotational_energy(&self, moment: f64) -> f64 {
        if !self.sizes.is_empty() {
            return (0..self.len())
                .map(|k| 0.5 * self.sizes.moment[k] * self.spin[k] * self.spin[k])
                .sum();
        }
        0.5 * moment * self.spin.iter().map(|w| w * w).sum::<f64>()
    }

    /// Element k's radius and mass in a polydisperse medium; `None` in a medium of one size.
    #[inline(always)]
    pub fn body(&self, k: usize) -> Option<crate::contact::law::Body> {
        (!self.sizes.is_empty()).then(|| self.sizes.body(k))
    }
}

/// A run of consecutive elements, `first` the index of its first, with every column.
pub struct Run<'a> {
    /// Index of the run's first element.
    pub first: usize,
    /// Radii (m) in a polydisperse medium; empty in a medium of one size.
    pub radius: &'a [f64],
    /// Masses (kg) in a polydisperse medium; empty in a medium of one size.
    pub mass: &'a [f64],
    /// Moments of inertia (kg·m²) in a polydisperse medium; empty in a medium of one size.
    pub moment: &'a [f64],
    /// Centres (m).
    pub x: &'a mut [f64],
    /// Centres (m).
    pub y: &'a mut [f64],
    /// Velocities (m/s).
    pub vx: &'a mut [f64],
    /// Velocities (m/s).
    pub vy: &'a mut [f64],
    /// Body angles (rad).
    pub angle: &'a mut [f64],
    /// Angular velocities (rad/s).
    pub spin: &'a mut [f64],
    /// Forces (N).
    pub fx: &'a mut [f64],
    /// Forces (N).
    pub fy: &'a mut [f64],
    /// Torques (N·m).
    pub torque: &'a mut [f64],
}

impl<'a> Run<'a> {
    /// The first `len` elements of the run, and the rest.
    fn split_at(self, len: usize) -> (Run<'a>, Run<'a>) {
        let (x, x_rest) = self.x.split_at_mut(len);
        let (y, y_rest) = self.y.split_at_mut(len);
        let (vx, vx_rest) = self.vx.split_at_mut(len);
        let (vy, vy_rest) = self.vy.split_at_mut(len);
        let (angle, angle_rest) = self.angle.split_at_mut(len);
        let (spin, spin_rest) = self.spin.split_at_mut(len);
        let (fx, fx_rest) = self.fx.split_at_mut(len);
        let (fy, fy_rest) = self.fy.split_at_mut(len);
        let (torque, torque_rest) = self.torque.split_at_mut(len);
        let sized = |column: &'a [f64]| {
            if column.is_empty() {
                (column, column)
            } else {
                column.split_at(len)
            }
        };
        let (radius, radius_rest) = sized(self.radius);
        let ((mass, mass_rest), (moment, moment_rest)) = (sized(self.mass), sized(self.moment));
        (
            Run {
                first: self.first,
                radius,
                mass,
                moment,
                x,
                y,
                vx,
                vy,
                angle,
                spin,
                fx,
                fy,
                torque,
            },
            Run {
                first: self.first + len,
                radius: radius_rest,
                mass: mass_rest,
                moment: moment_rest,
                x: x_rest,
                y: y_rest,
                vx: vx_rest,
                vy: vy_rest,
                angle: angle_rest,
                spin: spin_rest,
                fx: fx_rest,
                fy: fy_rest,
                torque: torque_rest,
            },
        )
    }

    /// `v ← v + F/m·h`, and `ω ← ω + τ/I·h` when `turning`: a scene without tangential
    /// springs has no torque, and its spins do not change.
    pub fn kick(&mut self, inertia: &Inertia, h: f64, turning: bool) {
        let (mass, moment) = (self.mass, self.moment);
        if !mass.is_empty() {
            return self.kick_as(|k| 1.0 / mass[k], |k| 1.0 / moment[k], h, turning);
        }
        let (inv_mass, inv_moment) = (1.0 / inertia.mass, 1.0 / inertia.moment);
        self.kick_as(|_| inv_mass, |_| inv_moment, h, turning)
    }

    /// [`Run::kick`] with element k's inverse mass `inv_mass(k)` and inverse moment
    /// `inv_moment(k)`.
    #[inline(always)]
    fn kick_as(
        &mut self,
        inv_mass: impl Fn(usize) -> f64,
        inv_moment: impl Fn(usize) -> f64,
        h: f64,
        turning: bool,
    ) {
        for k in 0..self.x.len() {
            self.vx[k] += self.fx[k] * inv_mass(k) * h;
            self.vy[k] += self.fy[k] * inv_mass(k) * h;
        }
        if turning {
            for k in 0..self.x.len() {
                self.spin[k] += self.torque[k] * inv_moment(k) * h;
            }
        }
    }

    /// The first half of a velocity-Verlet step in one pass over the run: `v ← v + F/m·h`,
    /// `ω ← ω + τ/I·h`, then `x ← x + v·dt`, `θ ← θ + ω·dt`, checking on the way that each
    /// element stays finite and whether one moved farther than `√reach²` from where `listed`
    /// (the run's centres at the last build of the candidates) has it. What happens to the
    /// spins and the angles is `rotation`'s.
    ///
    /// One pass for the kick, the drift and both checks (the spins and angles, when they turn,
    /// in a short pass of their own before), where there were four. The checks are folds
    /// without an early exit, which vectorise: as `find` and `any` they had cost as much as the
    /// kick and the drift together (docs/design.md §9). Each element's arithmetic is that of a
    /// kick followed by a drift.
    pub fn kick_and_drift(
        &mut self,
        inertia: &Inertia,
        h: f64,
        dt: f64,
        listed: (&[f64], &[f64]),
        reach_squared: f64,
        rotation: Rotation,
    ) -> Drifted {
        if !self.mass.is_empty() {
            let (mass, moment) = (self.mass, self.moment);
            return self.kick_and_drift_as(
                |k| 1.0 / mass[k],
                |k| 1.0 / moment[k],
                (h, dt),
                listed,
                reach_squared,
                rotation,
            );
        }
        let (inv_mass, inv_moment) = (1.0 / inertia.mass, 1.0 / inertia.moment);
        self.kick_and_drift_as(
            |_| inv_mass,
            |_| inv_moment,
            (h, dt),
            listed,
            reach_squared,
            rotation,
        )
    }

    /// [`Run::kick_and_drift`] with element k's inverse mass `inv_mass(k)` and inverse moment
    /// `inv_moment(k)`.
    #[inline(always)]
    fn kick_and_drift_as(
        &mut self,
        inv_mass: impl Fn(usize) -> f64,
        inv_moment: impl Fn(usize) -> f64,
        (h, dt): (f64, f64),
        listed: (&[f64], &[f64]),
        reach_squared: f64,
        rotation: Rotation,
    ) -> Drifted {
        let n = self.x.len();
        let (x, y, angle) = (&mut self.x[..n], &mut self.y[..n], &mut self.angle[..n]);
        let (vx, vy, spin) = (&mut self.vx[..n], &mut self.vy[..n], &mut self.spin[..n]);
        let (fx, fy, torque) = (&self.fx[..n], &self.fy[..n], &self.torque[..n]);
        let (listed_x, listed_y) = (&listed.0[..n], &listed.1[..n]);
        let (mut not_finite, mut moved) = (false, false);
        let torqued = rotation == Rotation::Torqued;
        if rotation != Rotation::Still {
            for k in 0..n {
                if torqued {
                    spin[k] += torque[k] * inv_moment(k) * h;
                }
                angle[k] += spin[k] * dt;
                // `0·ω` is 0 for a finite ω and NaN for an infinite or NaN one.
                not_finite |= 0.0 * spin[k] != 0.0;
            }
        }
        for k in 0..n {
            vx[k] += fx[k] * inv_mass(k) * h;
            vy[k] += fy[k] * inv_mass(k) * h;
            x[k] += vx[k] * dt;
            y[k] += vy[k] * dt;
            // `0·v` is 0 for a finite v and NaN for an infinite or NaN one: floating-point
            // operations only, which the loop vectorises (an early exit would not).
            let probe = 0.0 * x[k] + 0.0 * y[k] + 0.0 * vx[k] + 0.0 * vy[k];
            not_finite |= probe != 0.0;
            let (dx, dy) = (x[k] - listed_x[k], y[k] - listed_y[k]);
            moved |= dx * dx + dy * dy > reach_squared;
        }
        Drifted {
            not_finite: if not_finite {
                self.first_not_finite()
            } else {
                None
            },
            moved,
        }
    }

    /// The first element (its index among all) whose position, velocity or spin is not finite.
    pub fn first_not_finite(&self) -> Option<usize> {
        (0..self.x.len())
            .find(|&k| {
                !(self.x[k].is_finite()
                    && self.y[k].is_finite()
                    && self.vx[k].is_finite()
                    && self.vy[k].is_finite()
                    && self.spin[k].is_finite())
            })
            .map(|k| self.first + k)
    }
}

/// The sign of `v`, 0 at rest: a body at rest is not pushed by its damping.
fn signum(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// What the first half of a step does to the spins and the angles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rotation {
    /// Torques act (a tangential spring, between elements or against a wall): the spins are
    /// kicked, the angles turn.
    Torqued,
    /// No torque acts, but some element spins: the spins stay, the angles turn.
    Coasting,
    /// No torque acts and no element spins: spins and angles stay as they are.
    Still,
}

/// What [`Run::kick_and_drift`] found.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Drifted {
    /// The first element (its index among all) whose position, velocity or spin is not finite.
    pub not_finite: Option<usize>,
    /// Whether some element moved past the reach since the last build.
    pub moved: bool,
}

impl Drifted {
    /// What the runs found together, taken in run order.
    pub fn of_runs(runs: impl IntoIterator<Item = Drifted>) -> Drifted {
        runs.into_iter()
            .fold(Drifted::default(), |all, run| Drifted {
                not_finite: all.not_finite.or(run.not_finite),
                moved: all.moved | run.moved,
            })
    }
}

/// The piston: a plate moving only vertically.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Piston {
    /// Height of its lower face (m).
    pub y: f64,
    /// Velocity (m/s, up positive); synchronised between steps.
    pub velocity: f64,
    /// Force of the elements on it (N, up positive).
    pub reaction: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_half_step_turns_what_the_rotation_says() {
        let placements = [Placement {
            position: [0.0, 0.0],
            velocity: [1.0, 0.0],
            spin: 3.0,
        }];
        let inertia = Inertia {
            mass: 2.0,
            moment: 0.5,
        };
        let origin = (vec![0.0], vec![0.0]);
        let step = |rotation: Rotation| {
            let mut elements = Elements::new(&placements);
            elements.torque[0] = 1.0;
            let listed = (&origin.0[..], &origin.1[..]);
            let drifted = elements
                .run(0..1)
                .kick_and_drift(&inertia, 0.5, 1.0, listed, 4.0, rotation);
            assert_eq!(drifted, Drifted::default());
            (elements.spin[0], elements.angle[0], elements.x[0])
        };
        // ω ← 3 + 1/0.5·0.5 = 4, θ ← 0 + 4·1; without torque θ ← 3; still, nothing turns.
        assert_eq!(step(Rotation::Torqued), (4.0, 4.0, 1.0));
        assert_eq!(step(Rotation::Coasting), (3.0, 3.0, 1.0));
        assert_eq!(step(Rotation::Still), (3.0, 0.0, 1.0));
    }
}
