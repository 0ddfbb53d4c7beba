//! A scene's contact law as the engines hold it: a [`NormalLaw`] composed with its springs
//! ([`crate::contact::model`]) and compiled into the force pass and the stored-energy pass of
//! its variant, called through one pointer per pass. The passes themselves are generic
//! ([`super::forces`]); this is where a law of any type, the crate's or a user's, enters the
//! engines.

use std::sync::Arc;

use super::fault::Fault;
use super::forces;
use super::medium::Medium;
use super::setup::Sizes;
use crate::contact::law::{
    Account, ElasticImpact, Equivalent, History, NormalLaw, Recall, WithLaw,
};
use crate::contact::laws::Builtin;
use crate::contact::model::{compose, compose_polydisperse, ContactModel, WithModel};
use crate::contact::pair::PairState;
use crate::contact::tangential::Tangential;

/// The passes of one compiled [`ContactModel`], and what the engines and the time step ask of
/// its law.
trait Passes: Send + Sync {
    fn forces(
        &self,
        medium: &mut Medium,
        dt: Option<f64>,
        walls: &[(u32, u8)],
    ) -> Result<(), Fault>;
    fn stored_energy(&self, medium: &Medium) -> (f64, (usize, usize));
    fn name(&self) -> &'static str;
    fn recall(&self) -> Recall;
    fn account(&self) -> Option<Account>;
    fn reads_rate(&self) -> bool;
    fn stiffness(&self, force: f64) -> f64;
    fn wall_force(&self, wall_approach: f64) -> f64;
    fn wall_energy(&self, wall_approach: f64) -> f64;
    fn yield_force(&self) -> f64;
    fn elastic_impact(&self, mass: f64, normal_speed: f64) -> ElasticImpact;
    fn loading(&self, history: [f64; 2]) -> (f64, f64);
    fn between(&self, equivalent: Equivalent) -> Arc<dyn Passes>;
}

impl<M: ContactModel> Passes for M {
    fn forces(
        &self,
        medium: &mut Medium,
        dt: Option<f64>,
        walls: &[(u32, u8)],
    ) -> Result<(), Fault> {
        forces::force_pass(self, medium, dt, walls)
    }

    fn stored_energy(&self, medium: &Medium) -> (f64, (usize, usize)) {
        forces::stored_energy(self, medium)
    }

    fn name(&self) -> &'static str {
        M::Law::NAME
    }

    fn recall(&self) -> Recall {
        M::Law::RECALL
    }

    fn account(&self) -> Option<Account> {
        M::Law::ACCOUNT
    }

    fn reads_rate(&self) -> bool {
        M::Law::RATE
    }

    fn stiffness(&self, force: f64) -> f64 {
        self.law().stiffness(force)
    }

    fn wall_force(&self, wall_approach: f64) -> f64 {
        self.law().wall_force(wall_approach)
    }

    fn wall_energy(&self, wall_approach: f64) -> f64 {
        self.law().wall_energy(wall_approach)
    }

    fn yield_force(&self) -> f64 {
        self.law().yield_force()
    }

    fn elastic_impact(&self, mass: f64, normal_speed: f64) -> ElasticImpact {
        self.law().elastic_impact(mass, normal_speed)
    }

    fn loading(&self, history: [f64; 2]) -> (f64, f64) {
        <M::Law as NormalLaw>::History::from_values(history).loading()
    }

    fn between(&self, equivalent: Equivalent) -> Arc<dyn Passes> {
        let law = self.law().between(equivalent);
        compose(law, equivalent.radius, *self.tangential(), Compile)
    }
}

/// A contact law compiled for the engines: the normal law, the elements' radius and the springs,
/// and in a polydisperse medium every element's size.
#[derive(Clone)]
pub struct Law {
    passes: Arc<dyn Passes>,
    radius: f64,
    tangential: Tangential,
    sizes: Option<Arc<Sizes>>,
}

impl std::fmt::Debug for Law {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Law")
            .field("name", &self.name())
            .field("radius", &self.radius)
            .field("tangential", &self.tangential)
            .finish()
    }
}

struct Compile;

impl WithModel for Compile {
    type Output = Arc<dyn Passes>;
    fn apply<M: ContactModel>(self, model: M) -> Arc<dyn Passes> {
        Arc::new(model)
    }
}

struct CompileLaw {
    radius: f64,
    tangential: Tangential,
    sizes: Option<Arc<Sizes>>,
}

impl WithLaw for CompileLaw {
    type Output = Law;
    fn apply<L: NormalLaw>(self, law: L) -> Law {
        match self.sizes {
            Some(sizes) => Law::polydisperse(law, self.radius, self.tangential, sizes),
            None => Law::new(law, self.radius, self.tangential),
        }
    }
}

impl Law {
    /// `law` between elements of radius `radius` (m), with the springs `tangential`: any type
    /// implementing [`NormalLaw`], the crate's or a user's (`examples/custom_law.rs`).
    pub fn new<L: NormalLaw>(law: L, radius: f64, tangential: Tangential) -> Self {
        Law {
            passes: compose(law, radius, tangential, Compile),
            radius,
            tangential,
            sizes: None,
        }
    }

    /// `law`, of the constants of elements of radius `radius` (m), between elements of the
    /// `sizes` given, each contact under the law [`NormalLaw::between`] its elements.
    pub fn polydisperse<L: NormalLaw>(
        law: L,
        radius: f64,
        tangential: Tangential,
        sizes: Arc<Sizes>,
    ) -> Self {
        Law {
            passes: compose_polydisperse(law, radius, tangential, Compile),
            radius,
            tangential,
            sizes: Some(sizes),
        }
    }

    /// One of the laws dem2d ships, between elements of radius `radius` or, given `sizes`,
    /// of those sizes ([`Law::polydisperse`]).
    pub fn builtin(
        law: Builtin,
        radius: f64,
        tangential: Tangential,
        sizes: Option<Arc<Sizes>>,
    ) -> Self {
        law.select(CompileLaw {
            radius,
            tangential,
            sizes,
        })
    }

    /// The law of one contact, between two equal elements `equivalent` stands for
    /// ([`NormalLaw::between`]), in a medium of one size.
    pub fn between(&self, equivalent: Equivalent) -> Law {
        Law {
            passes: self.passes.between(equivalent),
            radius: equivalent.radius,
            tangential: self.tangential,
            sizes: None,
        }
    }

    /// Every element's size, in a polydisperse medium.
    pub fn sizes(&self) -> Option<&Sizes> {
        self.sizes.as_deref()
    }

    /// The largest element's radius (m): [`Law::radius`] in a medium of one size.
    pub fn largest_radius(&self) -> f64 {
        self.sizes().map_or(self.radius, |s| s.radius_range().1)
    }

    /// The name `contact.law` gives the normal law.
    pub fn name(&self) -> &'static str {
        self.passes.name()
    }

    /// The elements' radius `r` (m); in a polydisperse medium, that of the law's constants
    /// (`material.radius`).
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The springs' constants.
    pub fn tangential(&self) -> &Tangential {
        &self.tangential
    }

    /// True when pairs carry a tangential spring.
    pub fn has_friction(&self) -> bool {
        self.tangential.has_friction()
    }

    /// True when element–plane contacts carry a tangential spring.
    pub fn has_wall_friction(&self) -> bool {
        self.tangential.has_wall_friction()
    }

    /// What becomes of a pair's history once its elements are apart.
    pub fn recall(&self) -> Recall {
        self.passes.recall()
    }

    /// The ledger account of the law's dissipation, if it dissipates.
    pub fn account(&self) -> Option<Account> {
        self.passes.account()
    }

    /// Whether the law reads the approach rate ([`NormalLaw::RATE`]): a dashpot, which may hold
    /// the force at 0 while the elements still overlap, and books a loss while it exerts nothing.
    pub fn reads_rate(&self) -> bool {
        self.passes.reads_rate()
    }

    /// The largest tangent stiffness `dF_n/dδ` (N/m) of a pair carrying up to `force` (N).
    pub fn stiffness(&self, force: f64) -> f64 {
        self.passes.stiffness(force)
    }

    /// The normal force (N) at which a fresh pair yields; infinite for a law that never does.
    pub fn yield_force(&self) -> f64 {
        self.passes.yield_force()
    }

    /// The mirror law of a plane: the force (N) on an element pressed `wall_approach` into it.
    pub fn wall_force(&self, wall_approach: f64) -> f64 {
        self.passes.wall_force(wall_approach)
    }

    /// Elastic energy (J) of an element pressed `wall_approach` into a plane.
    pub fn wall_energy(&self, wall_approach: f64) -> f64 {
        self.passes.wall_energy(wall_approach)
    }

    /// The scales of an elastic impact of two elements of mass `mass` at `normal_speed`.
    pub fn elastic_impact(&self, mass: f64, normal_speed: f64) -> ElasticImpact {
        self.passes.elastic_impact(mass, normal_speed)
    }

    /// The largest approach `δ_m` and the residual approach `δ_k` (m) a pair's history holds.
    pub fn loading(&self, state: &PairState) -> (f64, f64) {
        self.passes.loading(state.history)
    }

    /// Forces and torques at the current positions of `medium` ([`forces::force_pass`]).
    pub(super) fn forces(
        &self,
        medium: &mut Medium,
        dt: Option<f64>,
        walls: &[(u32, u8)],
    ) -> Result<(), Fault> {
        self.passes.forces(medium, dt, walls)
    }

    /// The stored energy of `medium` and its pressing and plastic pairs
    /// ([`forces::stored_energy`]).
    pub(super) fn stored_energy(&self, medium: &Medium) -> (f64, (usize, usize)) {
        self.passes.stored_energy(medium)
    }
}
