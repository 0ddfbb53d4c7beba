//! The contact model an engine calls: a normal law ([`super::law::NormalLaw`]) composed with
//! the tangential spring between elements, the mirror law of the planes and their springs, as
//! one [`ContactModel`] compiled for each combination of the features a scene turns on.
//!
//! | feature | on when | what it adds |
//! |---|---|---|
//! | the law's own | the law's constants (the paper's: `P_pl` finite, `contact.memory`) | its branches and history ([`super::law`]) |
//! | friction | `C_k > 0` and `C_s > 0` | eqs. (7)–(9): the tangential spring between elements |
//! | wall friction | `walls.friction > 0` and `C_s > 0` | the same spring against walls and piston |
//! | polydisperse | the elements' radii differ | each contact under the law [`NormalLaw::between`] its elements (docs/model.md §16) |
//!
//! [`Model`] carries the features as constants, so a feature that is off is absent from the
//! compiled force pass: the paper's elastic frictionless law evaluates Hertz's `C δ^{3/2}`
//! (eq. 2) and nothing else. [`compose`] picks the variant of a law and spring once and hands it
//! to a [`WithModel`] visitor, which the engine's force pass implements.

use nalgebra::Vector2;

use super::law::{Body, Equivalent, History, NormalLaw};
use super::pair::{evaluate_as, CentresCoincide, Element, PairOutcome, PairState, Pose};
use super::tangential::Tangential;
use super::wall::{wall_contact_as, WallOutcome, WallSlip};

/// A normal law composed with the springs of one scene, its features fixed at compile time.
pub trait ContactModel: Copy + Send + Sync + 'static {
    /// The normal law.
    type Law: NormalLaw;
    /// Tangential spring between elements (eqs. 7–9).
    const FRICTION: bool;
    /// Tangential spring against walls and piston.
    const WALL_FRICTION: bool;
    /// The elements' sizes differ: every contact is given its elements' [`Body`]s, and its law
    /// is taken between them.
    const POLY: bool;

    /// The normal law (between elements of [`ContactModel::radius`]).
    fn law(&self) -> &Self::Law;
    /// The elements' radius `r` (m); in a polydisperse model, that of the law's constants.
    fn radius(&self) -> f64;
    /// The springs' constants.
    fn tangential(&self) -> &Tangential;

    /// One pair over a step of length `dt` (`None` at the initial evaluation), as
    /// [`evaluate_as`]; `bodies` are its elements', read only by a polydisperse model.
    fn pair(
        &self,
        i: &Element,
        j: &Element,
        bodies: Option<[Body; 2]>,
        dt: Option<f64>,
        state: &mut PairState,
        pose: &mut Pose,
    ) -> Result<PairOutcome, CentresCoincide>;

    /// One element against a plane, as [`wall_contact_as`]; `body` is the element's, read
    /// only by a polydisperse model.
    fn wall(
        &self,
        inward: Vector2<f64>,
        distance: f64,
        shear_force: f64,
        slip: Option<WallSlip>,
        body: Option<Body>,
    ) -> WallOutcome;

    /// The radius (m) of an element: `body`'s in a polydisperse model, else the model's.
    #[inline(always)]
    fn radius_of(&self, body: Option<Body>) -> f64 {
        match body {
            Some(body) if Self::POLY => body.radius,
            _ => self.radius(),
        }
    }

    /// Elastic energy stored in a pair at approach `δ` (J): normal and spring; `bodies` as in
    /// [`ContactModel::pair`].
    #[inline(always)]
    fn pair_energy(&self, approach: f64, state: &PairState, bodies: Option<[Body; 2]>) -> f64 {
        let history = <Self::Law as NormalLaw>::History::from_values(state.history);
        let normal = match bodies {
            Some([i, j]) if Self::POLY => self
                .law()
                .between(Equivalent::of_pair(i, j))
                .stored_energy(approach, &history),
            _ => self.law().stored_energy(approach, &history),
        };
        if Self::FRICTION {
            normal + self.spring_energy(state.shear_force)
        } else {
            normal
        }
    }

    /// Elastic energy of an element–plane contact at approach `δ_w` (J), its spring aside;
    /// `body` as in [`ContactModel::wall`].
    #[inline(always)]
    fn wall_energy(&self, wall_approach: f64, body: Option<Body>) -> f64 {
        match body {
            Some(body) if Self::POLY => self
                .law()
                .between(Equivalent::of_wall(body))
                .wall_energy(wall_approach),
            _ => self.law().wall_energy(wall_approach),
        }
    }

    /// Energy of a tangential spring carrying `F_s` (J).
    #[inline(always)]
    fn spring_energy(&self, shear_force: f64) -> f64 {
        self.tangential().spring_energy(shear_force)
    }
}

/// The variant of [`ContactModel`] of law `L` with the given springs, between elements of one
/// radius or (`POLY`) of many.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Model<L, const FRICTION: bool, const WALL_FRICTION: bool, const POLY: bool = false> {
    /// The normal law.
    pub law: L,
    /// The elements' radius (m).
    pub radius: f64,
    /// The springs' constants.
    pub tangential: Tangential,
}

impl<L: NormalLaw, const FRICTION: bool, const WALL_FRICTION: bool, const POLY: bool> ContactModel
    for Model<L, FRICTION, WALL_FRICTION, POLY>
{
    type Law = L;
    const FRICTION: bool = FRICTION;
    const WALL_FRICTION: bool = WALL_FRICTION;
    const POLY: bool = POLY;

    #[inline(always)]
    fn law(&self) -> &L {
        &self.law
    }

    #[inline(always)]
    fn radius(&self) -> f64 {
        self.radius
    }

    #[inline(always)]
    fn tangential(&self) -> &Tangential {
        &self.tangential
    }

    #[inline(always)]
    fn pair(
        &self,
        i: &Element,
        j: &Element,
        bodies: Option<[Body; 2]>,
        dt: Option<f64>,
        state: &mut PairState,
        pose: &mut Pose,
    ) -> Result<PairOutcome, CentresCoincide> {
        evaluate_as::<L, FRICTION, POLY>(
            &self.law,
            self.radius,
            &self.tangential,
            i,
            j,
            bodies,
            dt,
            state,
            pose,
        )
    }

    #[inline(always)]
    fn wall(
        &self,
        inward: Vector2<f64>,
        distance: f64,
        shear_force: f64,
        slip: Option<WallSlip>,
        body: Option<Body>,
    ) -> WallOutcome {
        let (law, radius) = match body {
            Some(body) if POLY => (self.law.between(Equivalent::of_wall(body)), body.radius),
            _ => (self.law, self.radius),
        };
        wall_contact_as::<L, WALL_FRICTION>(
            &law,
            radius,
            &self.tangential,
            inward,
            distance,
            shear_force,
            slip,
        )
    }
}

/// Work to do with the model of a law, whatever its variant.
pub trait WithModel {
    /// What the work returns.
    type Output;
    /// Does the work with `model`.
    fn apply<M: ContactModel>(self, model: M) -> Self::Output;
}

/// Hands `work` the variant of [`ContactModel`] that `law` and the springs `tangential` select
/// for elements of radius `radius`.
pub fn compose<L: NormalLaw, W: WithModel>(
    law: L,
    radius: f64,
    tangential: Tangential,
    work: W,
) -> W::Output {
    compose_as::<L, W, false>(law, radius, tangential, work)
}

/// [`compose`] for a polydisperse medium: `law` and `radius` are those of its constants, and
/// each contact takes the law between its elements.
pub fn compose_polydisperse<L: NormalLaw, W: WithModel>(
    law: L,
    radius: f64,
    tangential: Tangential,
    work: W,
) -> W::Output {
    compose_as::<L, W, true>(law, radius, tangential, work)
}

fn compose_as<L: NormalLaw, W: WithModel, const POLY: bool>(
    law: L,
    radius: f64,
    tangential: Tangential,
    work: W,
) -> W::Output {
    match (tangential.has_friction(), tangential.has_wall_friction()) {
        (false, false) => work.apply(Model::<L, false, false, POLY> {
            law,
            radius,
            tangential,
        }),
        (false, true) => work.apply(Model::<L, false, true, POLY> {
            law,
            radius,
            tangential,
        }),
        (true, false) => work.apply(Model::<L, true, false, POLY> {
            law,
            radius,
            tangential,
        }),
        (true, true) => work.apply(Model::<L, true, true, POLY> {
            law,
            radius,
            tangential,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::law::WithLaw;
    use crate::contact::laws::danylenko_mykulyak::tests::paper_law;
    use crate::contact::laws::danylenko_mykulyak::{DanylenkoMykulyak, HertzConstant, Variant};

    /// The element at `x` on the x axis, moving at `vx`, turned by `angle`, spinning at `spin`.
    fn at(x: f64, vx: f64, angle: f64, spin: f64) -> Element {
        Element {
            position: Vector2::new(x, 0.0001 * x),
            velocity: Vector2::new(vx, 0.3),
            angle,
            spin,
        }
    }

    /// A history of one pair under the paper's law `law`: pressed past yield, separated,
    /// turned, pressed again; and an element sliding into a wall and out. The forces, torques,
    /// dissipations and stored energies `model` gives along it.
    fn history<M: ContactModel>(model: &M, law: &DanylenkoMykulyak) -> Vec<String> {
        let deep = law.radius - 3.0 * law.yield_approach().min(1e-4);
        let steps: [(f64, f64); 6] = [
            (law.radius * 1.05, 0.0),
            (deep, 0.0),
            (law.radius - 0.2 * (law.radius - deep), 0.0),
            (law.radius * 1.02, 0.0),
            (law.radius * 1.02, 0.3),
            (deep, 0.3),
        ];
        let (mut state, mut pose) = (PairState::default(), None);
        let mut out = Vec::new();
        for (half, turn) in steps {
            let i = at(half, -1.0, turn, 3.0);
            let j = at(-half, 1.0, -turn, 5.0);
            let r = model
                .pair(&i, &j, None, Some(1e-7), &mut state, &mut pose)
                .unwrap();
            // What the pair does to the elements and the ledger (the bookkeeping of a feature
            // that is off, such as δ_m of an elastic law, is not kept at all).
            out.push(format!(
                "{:?} {:?} {:?} {:?} {:?} {:?}",
                r.force_on_i,
                r.torque,
                r.normal_force,
                r.normal_dissipation,
                r.friction_dissipation,
                model.pair_energy(r.approach, &state, None)
            ));
        }
        let mut shear = 0.0;
        for distance in [0.011, 0.0099, 0.0098, 0.0101] {
            let slip = WallSlip {
                velocity: Vector2::new(0.4, -1.0),
                spin: 7.0,
                mid_distance: distance,
                dt: 1e-7,
            };
            let wall = model.wall(Vector2::new(0.0, 1.0), distance, shear, Some(slip), None);
            shear = wall.shear_force;
            out.push(format!(
                "{wall:?} {}",
                model.wall_energy(law.radius - distance, None)
            ));
        }
        out
    }

    /// The chosen variant's features and its history.
    struct Chosen {
        law: DanylenkoMykulyak,
        tangential: Tangential,
    }

    impl WithLaw for Chosen {
        type Output = ([bool; 4], Vec<String>);
        fn apply<L: NormalLaw>(self, law: L) -> Self::Output {
            let (paper, tangential) = (self.law, self.tangential);
            compose(law, paper.radius, tangential, Features { paper })
        }
    }

    struct Features {
        paper: DanylenkoMykulyak,
    }

    impl WithModel for Features {
        type Output = ([bool; 4], Vec<String>);
        fn apply<M: ContactModel>(self, model: M) -> Self::Output {
            let plastic = M::Law::YIELDS;
            let memory = M::Law::RECALL == crate::contact::law::Recall::Pose;
            let flags = [plastic, M::FRICTION, memory, M::WALL_FRICTION];
            (flags, history(&model, &self.paper))
        }
    }

    #[test]
    fn a_variant_without_a_feature_computes_what_the_full_law_computes_with_it_off() {
        // A law with P_pl = ∞, C_k = 0 or no wall friction makes the full variant's plastic,
        // tangential and wall branches produce nothing; the variant compiled without them must
        // give the same forces, dissipations and energies to the bit, along a history that
        // exercises every feature. (With memory on and off the full variant does differ: the
        // memory test is eq. 6 itself, so only the chosen variant is compared there.)
        for p_pl in [f64::INFINITY, 1e9] {
            for friction in [0.0, 0.1] {
                for memory in [false, true] {
                    for wall_friction in [0.0, 0.3] {
                        let law = DanylenkoMykulyak {
                            memory,
                            hertz: HertzConstant::Paper.value(2.0e11, 0.29, 0.01),
                            ..paper_law(p_pl)
                        };
                        let tangential = Tangential {
                            shear_stiffness: 2.7e6,
                            friction,
                            wall_friction,
                        };
                        let (flags, chosen) = law.select(Chosen { law, tangential });
                        let plastic = law.is_plastic();
                        assert_eq!(
                            flags,
                            [
                                plastic,
                                tangential.has_friction(),
                                plastic && memory,
                                tangential.has_wall_friction()
                            ]
                        );
                        let radius = law.radius;
                        let full = if memory || !plastic {
                            history(
                                &Model::<Variant<true, true>, true, true> {
                                    law: Variant(law),
                                    radius,
                                    tangential,
                                },
                                &law,
                            )
                        } else {
                            history(
                                &Model::<Variant<true, false>, true, true> {
                                    law: Variant(law),
                                    radius,
                                    tangential,
                                },
                                &law,
                            )
                        };
                        assert_eq!(chosen, full, "{flags:?}");
                    }
                }
            }
        }
    }
}
