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
//! the piston's drive ([`PistonDrive`]: a [`Load`] or a [`Stroke`]), which the caller supplies
//! (`run::drive`, eq. 10).

pub mod core;
pub mod fault;
pub mod forces;
pub mod law;
pub mod ledger;
pub mod medium;
pub mod micro;
pub mod pairs;
pub mod parallel;
pub mod phases;
pub mod planes;
pub mod rapier;
pub mod reference;
pub mod setup;
pub mod skin;
pub mod state;
pub mod tally;
pub mod team;
pub mod timestep;
pub mod verlet;

use serde::{Deserialize, Serialize};

pub use self::core::Core;
pub use self::fault::{short, Fault};
pub use self::law::Law;
pub use self::pairs::Pair;
pub use self::setup::{
    Boundaries, Contacts, Inertia, Load, PistonDrive, Placement, Settings, Sizes, Stroke,
};

/// An engine: moves the elements of a [`Core`] one step at a time.
pub trait Engine {
    /// The shared state, for every observation.
    fn core(&self) -> &Core;
    /// Starts the contacts from `contacts` (a settled packing's springs and histories) at the
    /// elements' placements `placements`, and evaluates the forces again.
    fn start_contacts(
        &mut self,
        contacts: &Contacts,
        placements: &[Placement],
    ) -> Result<(), Fault> {
        self.core_mut().seed_contacts(contacts);
        self.relaunch(placements)
    }
    /// The shared state, to seed.
    fn core_mut(&mut self) -> &mut Core;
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
