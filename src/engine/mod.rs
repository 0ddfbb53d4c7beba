//! The engines that integrate a scene. Both run the same force pass ([`forces`]) over the same
//! shared state ([`core`]) with the contact model the scene selects, and so sum the same forces
//! in the same order; they differ in how candidate pairs are found (each finds a superset of the
//! pairs in contact), how walls are represented and how bodies are stored.
//!
//! * [`rapier`]: Rapier holds the bodies, finds the pairs and carries walls and piston.
//! * [`reference`]: hand-written, structure of arrays, cell list + Verlet list, velocity Verlet.
//!
//! The engine owns what it integrates: the element state ([`state`]), the pair memory
//! ([`pairs`]), the energy ledger ([`ledger`]), the time step's stability ([`timestep`]), and
//! the piston's [`Load`], which the caller supplies (`run::drive`, eq. 10).

pub mod core;
pub mod forces;
pub mod law;
pub mod ledger;
pub mod pairs;
pub mod parallel;
pub mod phases;
pub mod rapier;
pub mod reference;
pub mod skin;
pub mod state;
pub mod team;
pub mod timestep;

use std::sync::Arc;

use serde::{Deserialize, Serialize};

pub use self::core::Core;
pub use self::law::Law;
pub use self::pairs::Pair;

/// An engine: moves the elements of a [`Core`] one step at a time.
pub trait Engine {
    /// The shared state, for every observation.
    fn core(&self) -> &Core;
    /// Advances one step of velocity Verlet.
    fn step(&mut self) -> Result<(), Fault>;
    /// Puts every element at a new position with a new velocity and spin, keeping body angles
    /// and all pair memory (a binary collision sent in again, say), and re-evaluates the forces.
    fn relaunch(&mut self, placements: &[Placement]) -> Result<(), Fault>;
    /// Reference: neighbour-list builds; Rapier: times the element pair list changed; the
    /// first list included in both.
    fn neighbour_rebuilds(&self) -> u64;
    /// Wall-clock seconds spent inside a physics library's own step, if one is used.
    fn backend_seconds(&self) -> Option<f64> {
        None
    }
    /// The whole state, for a checkpoint: stepping on from it gives the same bits as stepping
    /// on from here.
    fn save(&self) -> EngineState;
    /// Takes back a state [`Engine::save`] gave, of the same scene on the same engine; the
    /// engine then steps on exactly as the one that saved it. Refuses a state of another engine
    /// or another number of elements.
    fn restore(&mut self, state: EngineState) -> Result<(), String>;
}

/// An engine's whole state: the shared [`Core`]'s and the engine's own.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EngineState {
    /// Elements, piston, pairs, accounts.
    pub core: self::core::CoreState,
    /// What the engine keeps beside the core.
    pub own: OwnState,
}

/// What an engine keeps beside the core.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum OwnState {
    /// The reference engine's.
    Reference(reference::Saved),
    /// The Rapier engine's.
    Rapier(rapier::Saved),
}

/// The force of a piston drive (N, pushing the piston down) at a time (s).
pub trait Load: Send + Sync {
    /// The force at `time`.
    fn force(&self, time: f64) -> f64;
}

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

/// Which engine to build, with the settings only that engine reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Choice {
    /// The hand-written reference engine.
    Reference,
    /// The Rapier engine, with its own settings.
    Rapier(rapier::Options),
}

impl Choice {
    /// The engine's kind.
    pub fn kind(&self) -> EngineKind {
        match self {
            Choice::Reference => EngineKind::Reference,
            Choice::Rapier(_) => EngineKind::Rapier,
        }
    }
}

/// Builds the engine `choice` on the given elements and box.
pub fn build(
    choice: Choice,
    law: Law,
    inertia: Inertia,
    settings: Settings,
    placements: &[Placement],
    boundaries: Option<Boundaries>,
) -> Result<Box<dyn Engine>, Fault> {
    Ok(match choice {
        Choice::Reference => Box::new(reference::Reference::new(
            law, inertia, settings, placements, boundaries,
        )?),
        Choice::Rapier(options) => Box::new(rapier::Rapier::new(
            law, inertia, settings, options, placements, boundaries,
        )?),
    })
}

/// Which engine integrates a scene (a scene's `run.engine`, the command line's `--engine`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum EngineKind {
    /// Rapier holds the bodies, finds the pairs and carries walls and piston; our law supplies
    /// the forces.
    Rapier,
    /// The hand-written reference engine (cell list + velocity Verlet).
    Reference,
}

impl EngineKind {
    /// The name scenes and outputs use.
    pub fn name(self) -> &'static str {
        match self {
            EngineKind::Rapier => "rapier",
            EngineKind::Reference => "reference",
        }
    }
}

impl std::fmt::Display for EngineKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Mass and moment of inertia shared by all elements.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass (kg).
    pub mass: f64,
    /// Moment of inertia about z (kg·m²).
    pub moment: f64,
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

/// A number in a message, short: as Rust writes it when that is short, else with six
/// significant digits (in scientific notation outside [10⁻³, 10⁶)).
pub fn short(value: f64) -> String {
    let plain = format!("{value}");
    if plain.len() <= 10 {
        return plain;
    }
    let trim = |digits: String| {
        if digits.contains('.') {
            digits
                .trim_end_matches('0')
                .trim_end_matches('.')
                .to_string()
        } else {
            digits
        }
    };
    if (1e-3..1e6).contains(&value.abs()) {
        trim(format!("{value:.6}"))
    } else {
        let text = format!("{value:.5e}");
        let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
        format!("{}e{exponent}", trim(mantissa.to_string()))
    }
}

/// Why a run cannot continue.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Fault {
    /// A position or velocity became NaN or infinite.
    #[error("{what} has a non-finite state at t = {} s", short(*.time))]
    NotFinite {
        /// What went non-finite, e.g. "element 17" or "the piston".
        what: String,
        /// Simulated time (s).
        time: f64,
    },
    /// An element moved too far in one step for the candidate pairs to be complete.
    #[error(
        "an element moved {} m in one step at t = {} s: Rapier's candidate pairs are complete \
         only while 2 × 1.25 × that stays within the prediction distance {} m; lower run.dt",
        short(*.largest_move),
        short(*.time),
        short(*.prediction)
    )]
    Margin {
        /// Largest displacement of the step (m).
        largest_move: f64,
        /// Prediction distance (m).
        prediction: f64,
        /// Simulated time (s).
        time: f64,
    },
    /// A body would turn by more than Rapier's solver allows in one step.
    #[error(
        "an element would turn by {} rad in one step at t = {} s: Rapier's solver caps a body's \
         rotation at π/4 per step (MAX_ROTATION) and would silently slow it; lower run.dt or use \
         run.rapier_pipeline = \"skin\"",
        short(*.largest_turn),
        short(*.time)
    )]
    Rotation {
        /// Largest |ω|·dt (rad).
        largest_turn: f64,
        /// Simulated time (s).
        time: f64,
    },
    /// Two elements (or an element and a wall) overlap past the safe limit.
    #[error(
        "{what} overlap with approach δ/r = {approach_over_r:.4} at t = {} s, past the safe limit \
         {} (run.max_approach_over_r): the time step is too large or the medium too soft",
        short(*.time),
        short(*.limit)
    )]
    Overlap {
        /// What overlap, e.g. "elements 3 and 17".
        what: String,
        /// δ/r reached.
        approach_over_r: f64,
        /// The limit.
        limit: f64,
        /// Simulated time (s).
        time: f64,
    },
}
