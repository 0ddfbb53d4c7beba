//! The extension point: a normal contact law, one type implementing [`NormalLaw`]
//! (docs/design.md §10, "Adding a law").
//!
//! A law gives the normal force `F_n(δ, δ̇, history)` of a pair at the paper's approach δ (the
//! half overlap `r − d/2`, eq. 1) and its rate `δ̇ = dδ/dt`, the elastic energy it stores, what a
//! pair remembers between steps, its mirror law against a plane, and its stiffness for the time
//! step. Everything else is composed with it and written once ([`super::model`]): the geometry,
//! the tangential spring with its Coulomb cap (eqs. 7–9), the walls' springs, the energy ledger
//! and the engines' passes. The laws dem2d ships are listed in [`super::laws`].
//!
//! What a pair remembers is the law's [`History`], at most two numbers (LAMMPS's granular
//! sub-models call these their history values), kept in the pair's [`super::pair::PairState`]
//! whatever the law, so that a pair stays 64 bytes in the engines' lists.

use std::fmt::Debug;

use serde::{Deserialize, Serialize};

use super::pair::SeparationPose;

/// Which branch of its law a pair was on at its last evaluation, in terms every hysteretic law
/// shares (the outputs write it: `pairs.csv`, the VTK frames, the force chains).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Branch {
    /// No force: apart, or within the residual approach of a flat.
    Apart,
    /// Below the largest approach reached: unloading or reloading.
    Reloading,
    /// Virgin loading on the elastic curve.
    Elastic,
    /// Virgin loading past yield: the plastic branch.
    Plastic,
}

/// The normal force of one evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Normal {
    /// `F_n` (N), never negative.
    pub force: f64,
    /// The branch taken.
    pub branch: Branch,
    /// Energy the law dissipated during this evaluation (J), booked to [`NormalLaw::ACCOUNT`].
    pub dissipation: f64,
}

impl Normal {
    /// No force, no loss: apart, or at or below the residual approach of a flat.
    pub const APART: Normal = Normal {
        force: 0.0,
        branch: Branch::Apart,
        dissipation: 0.0,
    };
}

/// What becomes of a pair's history once its elements are apart (δ ≤ 0).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Recall {
    /// The law keeps no history.
    Nothing,
    /// The history is forgotten once the elements are apart.
    UntilApart,
    /// The history is kept with the pair's pose at separation and recalled, or not, when the
    /// elements meet again ([`NormalLaw::recall`], the paper's eq. 6).
    Pose,
}

/// The ledger account a law's dissipation is booked to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Account {
    /// `E_pl`: plastic work, a function of the pair's loading history.
    Plastic,
    /// `E_visc`: the loss of a dashpot.
    Viscous,
}

/// What a pair of a law remembers, packed into the two history values of its state.
pub trait History: Copy + Default + PartialEq + Debug + Send + Sync + 'static {
    /// The history the values hold (`[0, 0]` is the fresh pair's [`Default`]).
    fn from_values(values: [f64; 2]) -> Self;
    /// The values that hold it.
    fn values(self) -> [f64; 2];
    /// The largest approach `δ_m` and the residual approach `δ_k` at which the unloading force
    /// vanishes (m), for the outputs; `(0, 0)` for a law without a loading history.
    fn loading(self) -> (f64, f64) {
        (0.0, 0.0)
    }
}

/// The loading history of a hysteretic law: the largest approach reached `δ_m` and the residual
/// approach `δ_k` at which the unloading force vanishes (m), both 0 for a fresh pair (the
/// paper's eqs. 4–5; Thornton–Ning's and Walton–Braun's laws alike).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct NormalState {
    /// Largest approach reached, `δ_m`.
    pub max_approach: f64,
    /// Residual approach left when the force falls to zero, `δ_k`.
    pub residual_approach: f64,
}

impl History for NormalState {
    fn from_values([max_approach, residual_approach]: [f64; 2]) -> Self {
        NormalState {
            max_approach,
            residual_approach,
        }
    }
    fn values(self) -> [f64; 2] {
        [self.max_approach, self.residual_approach]
    }
    fn loading(self) -> (f64, f64) {
        (self.max_approach, self.residual_approach)
    }
}

/// The history of a law that remembers nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Nothing;

impl History for Nothing {
    fn from_values(_: [f64; 2]) -> Self {
        Nothing
    }
    fn values(self) -> [f64; 2] {
        [0.0, 0.0]
    }
}

/// Scales of an elastic impact, for the collision experiment's step and its checks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElasticImpact {
    /// Largest approach δ (m).
    pub max_approach: f64,
    /// Duration of the contact (s).
    pub contact_time: f64,
    /// Largest normal force (N).
    pub peak_force: f64,
}

/// The radius and mass of one element, as a polydisperse medium gives them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body {
    /// Radius `r` (m).
    pub radius: f64,
    /// Mass `m` (kg).
    pub mass: f64,
}

/// The two equal elements a contact is evaluated as (docs/model.md §16): of radius `2R*` and
/// mass `2m*`, so that they share the contact's effective radius `R* = r_i r_j/(r_i + r_j)` and
/// reduced mass `m* = m_i m_j/(m_i + m_j)`. A law's constants for two equal elements of radius
/// `r` and mass `m` are then those of any contact with `2R* = r` and `2m* = m`; a plane is met
/// as the element's mirror image, an equal element.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Equivalent {
    /// `2R*` (m), the harmonic mean of the radii.
    pub radius: f64,
    /// `2m*` (kg), the harmonic mean of the masses.
    pub mass: f64,
}

impl Equivalent {
    /// The contact of elements `i` and `j`.
    #[inline(always)]
    pub fn of_pair(i: Body, j: Body) -> Self {
        Equivalent {
            radius: 2.0 * i.radius * j.radius / (i.radius + j.radius),
            mass: 2.0 * i.mass * j.mass / (i.mass + j.mass),
        }
    }

    /// The contact of element `body` with a plane: its mirror image.
    #[inline(always)]
    pub fn of_wall(body: Body) -> Self {
        Equivalent {
            radius: body.radius,
            mass: body.mass,
        }
    }
}

/// A normal contact law. Its constants are fixed when it is built from a scene; the
/// associated constants tell the force pass what the law needs, so that what it does not need
/// is not compiled (an elastic law has no yield bookkeeping, a law without history no memory).
pub trait NormalLaw: Copy + Debug + Send + Sync + 'static {
    /// The name `contact.law` gives it.
    const NAME: &'static str;
    /// What a pair remembers between evaluations.
    type History: History;
    /// What becomes of the history when the elements are apart.
    const RECALL: Recall;
    /// The force is a function of the approach alone, [`NormalLaw::packed_force`]: the force
    /// pass may then evaluate frictionless pairs in runs on packed registers (docs/design.md §9).
    /// A law chooses this itself; it is never inferred.
    const PACKED: bool = false;
    /// The law reads the approach rate δ̇: the pass computes it (at mid-step) only then.
    const RATE: bool = false;
    /// The law has a plastic branch: the pass books each pair's first yield.
    const YIELDS: bool = false;
    /// The account the law's dissipation is booked to; `None` for a law that dissipates
    /// nothing, whose [`Normal::dissipation`] is then never read.
    const ACCOUNT: Option<Account> = None;

    /// The normal force at approach `approach` (m) closing at `rate` (m/s, the half-step
    /// relative velocity along the line of centres, positive while the elements approach), over
    /// a step of `dt` (`None` at the initial evaluation), and the history after it.
    fn normal(
        &self,
        approach: f64,
        rate: f64,
        dt: Option<f64>,
        history: &mut Self::History,
    ) -> Normal;

    /// The force of [`NormalLaw::normal`] for a law that is [`NormalLaw::PACKED`]: `+0` when
    /// apart, computed without a branch on the sign of δ.
    fn packed_force(&self, approach: f64) -> f64 {
        let _ = approach;
        unreachable!("{} is not a packed law", Self::NAME)
    }

    /// Elastic energy (J) stored in a pair at approach δ with `history`: the work its force
    /// would return along the centre distance (`2∫F_n dδ`).
    fn stored_energy(&self, approach: f64, history: &Self::History) -> f64;

    /// The law between two equal elements `equivalent` stands for, of this law's material:
    /// what a polydisperse medium evaluates a contact with (docs/model.md §16). A law whose
    /// constants do not depend on the elements' size returns itself.
    fn between(&self, equivalent: Equivalent) -> Self;

    /// The history a pair with [`Recall::Pose`] brings into a new contact, given its pose when
    /// it separated and now, and the radii of its elements (m; a pair of equal elements has
    /// both equal to the law's own).
    fn recall(
        &self,
        history: Self::History,
        then: SeparationPose,
        now: SeparationPose,
        radii: [f64; 2],
    ) -> Self::History {
        let _ = (then, now, radii);
        history
    }

    /// Whether a pair with [`Recall::Pose`] that stops pressing keeps something worth its pose.
    fn keeps_pose(&self, history: &Self::History) -> bool {
        let _ = history;
        false
    }

    /// The mirror law of a plane: the normal force (N) on an element whose centre is
    /// `r − wall_approach` from it; elastic, `+0` when apart.
    fn wall_force(&self, wall_approach: f64) -> f64;

    /// Elastic energy (J) of an element pressed `wall_approach` into a plane (the element alone
    /// moves).
    fn wall_energy(&self, wall_approach: f64) -> f64;

    /// The largest tangent stiffness `dF_n/dδ` (N/m) of a pair carrying up to `force` (N), on
    /// whichever branch is stiffest; the mirror law of a plane is never stiffer in `δ_w`.
    fn stiffness(&self, force: f64) -> f64;

    /// The normal force (N) at which a fresh pair yields; infinite for a law that never does.
    fn yield_force(&self) -> f64 {
        f64::INFINITY
    }

    /// The scales of an elastic impact of two elements of mass `mass` (kg) meeting at
    /// `normal_speed` (m/s).
    fn elastic_impact(&self, mass: f64, normal_speed: f64) -> ElasticImpact;
}

/// Work to do with a law, whatever its type: a scene's choice among the laws of
/// [`super::laws`] hands the chosen one over.
pub trait WithLaw {
    /// What the work returns.
    type Output;
    /// Does the work with `law`.
    fn apply<L: NormalLaw>(self, law: L) -> Self::Output;
}
