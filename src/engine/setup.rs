//! What an engine is given to integrate a scene: its settings, the elements' inertia and
//! placements, and the box with the piston's load.

use std::sync::Arc;

use crate::contact::law::Body;

/// Settings every engine reads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Time step (s).
    pub dt: f64,
    /// Margin of the candidate pairs (m): the Verlet skin of the reference engine (pairs closer
    /// than `2r + margin` are listed), the prediction distance of Rapier's narrow phase.
    pub margin: f64,
    /// Largest approach δ/r tolerated before the run stops.
    pub max_approach_over_r: f64,
    /// The normal force (N) above which a pair counts as loaded, not merely touching.
    pub loaded_force: f64,
    /// Threads of the force pass (at least 1); the result is the same for any number.
    pub threads: usize,
    /// Cundall's local damping `α` in [0, 1): each element's force component is reduced by
    /// `α·|F|` against its velocity, and its torque alike against its spin. 0 in every run; a
    /// settling phase (`[settle]`) damps with it, and its ledger does not book the loss.
    pub local_damping: f64,
}

/// Mass and moment of inertia of the scene's element (of every element, in a medium of one
/// size).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass (kg).
    pub mass: f64,
    /// Moment of inertia about z (kg·m²).
    pub moment: f64,
}

/// The radius, mass and moment of inertia of every element of a polydisperse medium, in
/// element order; empty in a medium of one size, whose elements are the scene's element.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sizes {
    /// Radii (m).
    pub radius: Vec<f64>,
    /// Masses (kg).
    pub mass: Vec<f64>,
    /// Moments of inertia about z (kg·m²).
    pub moment: Vec<f64>,
}

impl Sizes {
    /// True in a medium of one size.
    pub fn is_empty(&self) -> bool {
        self.radius.is_empty()
    }

    /// Element k's radius and mass.
    #[inline(always)]
    pub fn body(&self, k: usize) -> Body {
        Body {
            radius: self.radius[k],
            mass: self.mass[k],
        }
    }

    /// The smallest and the largest radius (m).
    pub fn radius_range(&self) -> (f64, f64) {
        self.radius
            .iter()
            .fold((f64::INFINITY, 0.0), |(low, high), &r| {
                (low.min(r), high.max(r))
            })
    }

    /// The element of least mass: its mass and moment.
    pub fn lightest(&self) -> Inertia {
        self.inertia_of(self.most(|a, b| b.total_cmp(a)))
    }

    /// The element of greatest mass: its mass and moment.
    pub fn heaviest(&self) -> Inertia {
        self.inertia_of(self.most(f64::total_cmp))
    }

    /// The element whose mass is greatest by `order`.
    fn most(&self, order: impl Fn(&f64, &f64) -> std::cmp::Ordering) -> usize {
        (0..self.mass.len())
            .max_by(|&a, &b| order(&self.mass[a], &self.mass[b]))
            .expect("a polydisperse medium has elements")
    }

    /// Element k's mass and moment.
    fn inertia_of(&self, k: usize) -> Inertia {
        Inertia {
            mass: self.mass[k],
            moment: self.moment[k],
        }
    }
}

/// The contacts a packing starts with, beside its placements: the springs and histories of a
/// packing brought to rest (`[settle]`), so that it starts in the equilibrium it reached.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Contacts {
    /// Each pair `(i, j)`, `i < j`, with what it carries.
    pub pairs: Vec<(u32, u32, crate::contact::pair::PairState)>,
    /// Each element's springs against the four planes, with wall friction (else empty).
    pub wall_shear: Vec<[f64; 4]>,
}

/// The initial state of one element.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// Centre (m).
    pub position: [f64; 2],
    /// Velocity (m/s).
    pub velocity: [f64; 2],
    /// Angular velocity (rad/s).
    pub spin: f64,
}

/// The box: walls at `x = 0`, `x = width` and `y = 0`, and a piston on top.
#[derive(Clone)]
pub struct Boundaries {
    /// Box width `W` (m).
    pub width: f64,
    /// Initial height of the piston's lower face (m).
    pub piston_y: f64,
    /// Initial velocity of the piston (m/s, up positive); a [`PistonDrive::Stroke`] sets its own.
    pub piston_velocity: f64,
    /// Piston mass `M` (kg).
    pub piston_mass: f64,
    /// What moves the piston.
    pub drive: PistonDrive,
    /// The acceleration of gravity `g` (m/s²) on the elements and the piston, if any.
    pub gravity: Option<[f64; 2]>,
}

/// What moves the piston.
#[derive(Clone)]
pub enum PistonDrive {
    /// A force on a free piston (eq. 10 in the piston experiment).
    Load(Arc<dyn Load>),
    /// A prescribed motion: the piston is where the stroke puts it, whatever pushes on it.
    Stroke(Arc<dyn Stroke>),
}

/// The force of a piston drive (N, pushing the piston down) at a time (s).
pub trait Load: Send + Sync {
    /// The force at `time`.
    fn force(&self, time: f64) -> f64;
}

/// A prescribed piston motion: how far it has gone down since t = 0, and how fast.
pub trait Stroke: Send + Sync {
    /// Distance (m) the piston has moved down at `time`.
    fn descent(&self, time: f64) -> f64;
    /// Its downward velocity (m/s) at `time`, `d descent/dt`.
    fn speed(&self, time: f64) -> f64;
    /// Its downward acceleration (m/s²) at `time`, `d speed/dt` (the jumps of a profile that
    /// starts or stops at once left out).
    fn acceleration(&self, time: f64) -> f64;
}
