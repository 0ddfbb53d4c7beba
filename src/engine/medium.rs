//! What the force pass reads and writes: the elements and the piston ([`super::state`]), the
//! pair store ([`super::pairs`]), the energy accounts ([`super::ledger`]), the walls' springs,
//! the threads and the clock of the phases, with the settings and the box they run in. The law
//! is not part of it: [`super::law::Law`] runs its pass over a medium, and [`super::core::Core`]
//! holds the two together.

use super::fault::Fault;
use super::ledger::Accounts;
use super::pairs::PairStore;
use super::parallel::Parallel;
use super::phases::Phases;
use super::planes::{wall_distances, PlaneContact, WALLS};
use super::setup::{Boundaries, Settings};
use super::state::{Elements, Piston};

/// The bodies, their pairs and the books of a run, as the force pass sees them.
pub(crate) struct Medium {
    pub(super) settings: Settings,
    pub(super) boundaries: Option<Boundaries>,
    pub(super) steps: u64,
    pub(super) elements: Elements,
    pub(super) piston: Piston,
    pub(super) pairs: PairStore,
    pub(super) accounts: Accounts,
    /// Tangential springs of the element–plane contacts, only when the walls have friction.
    pub(super) wall_shear: Vec<[f64; WALLS]>,
    /// The element–plane contacts of the last force pass, in its order, for the stress.
    pub(super) plane_contacts: Vec<PlaneContact>,
    /// Where the time went.
    pub(super) phases: Phases,
    /// The threads of the force pass, with `settings.threads` above 1.
    pub(super) parallel: Option<Parallel>,
    /// The smallest element's radius in a polydisperse medium, which the overlap limit is
    /// measured against.
    pub(super) smallest_radius: Option<f64>,
    /// `Σ|F_k|` before the local damping, at the last force pass of a damped medium.
    pub(super) unbalanced_force: f64,
}

impl Medium {
    /// Simulated time (s).
    pub(super) fn time(&self) -> f64 {
        self.steps as f64 * self.settings.dt
    }

    /// Distances of element k from the four planes of a box of `width`.
    pub(super) fn wall_distances(&self, width: f64, k: usize) -> [f64; WALLS] {
        let e = &self.elements;
        wall_distances(e.x[k], e.y[k], width, self.piston.y)
    }

    /// The smallest element's radius (m): `radius`, the law's, in a medium of one size.
    pub(super) fn smallest_radius(&self, radius: f64) -> f64 {
        self.smallest_radius.unwrap_or(radius)
    }

    /// The fault of `what` overlapping with `approach`, for elements of `radius`.
    pub(super) fn overlap(&self, what: String, approach: f64, radius: f64) -> Fault {
        Fault::Overlap {
            what,
            approach_over_r: approach / radius,
            limit: self.settings.max_approach_over_r,
            time: self.time(),
        }
    }
}
