//! What an engine is given to integrate a scene: its settings, the elements' inertia and
//! placements, and the box with the piston's load.

use std::sync::Arc;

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
}

/// Mass and moment of inertia shared by all elements.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass (kg).
    pub mass: f64,
    /// Moment of inertia about z (kg·m²).
    pub moment: f64,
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
    /// Piston mass `M` (kg).
    pub piston_mass: f64,
    /// The piston's load (eq. 10 in the piston experiment).
    pub load: Arc<dyn Load>,
}

/// The force of a piston drive (N, pushing the piston down) at a time (s).
pub trait Load: Send + Sync {
    /// The force at `time`.
    fn force(&self, time: f64) -> f64;
}
