//! The contact model an engine calls: the pair law, the wall contact and the stored energy, as
//! one [`ContactModel`] compiled for each combination of the features a scene turns on.
//!
//! | feature | on when | what it adds |
//! |---|---|---|
//! | plasticity | `P_pl` finite | eqs. (3), (5): the plastic branch, `δ_m`, `δ_k`, `D(δ_m)` |
//! | memory | plastic and `contact.memory` | eq. (6): the flat kept across separation |
//! | friction | `C_k > 0` and `C_s > 0` | eqs. (7)–(9): the tangential spring between elements |
//! | wall friction | `walls.friction > 0` and `C_s > 0` | the same spring against walls and piston |
//!
//! [`Model`] carries the features as constants, so a feature that is off is absent from the
//! compiled force pass: an elastic frictionless scene evaluates Hertz's `C δ^{3/2}` (eq. 2) and
//! nothing else. [`with_model`] picks the variant of a [`ContactLaw`] once and hands it to a
//! [`WithModel`] visitor, which the engine's force pass implements. Every variant computes
//! exactly what [`super::pair::evaluate`] and [`super::wall::wall_contact`] compute for the
//! same law, operation for operation, so the choice changes the speed and never a bit of the
//! result.

use nalgebra::Vector2;

use super::energy::{spring_energy, stored_normal_energy, wall_energy};
use super::pair::{evaluate_as, CentresCoincide, Element, PairOutcome, PairState, Pose};
use super::wall::{wall_contact_as, WallOutcome, WallSlip};
use super::ContactLaw;

/// The contact law of one scene, with its features fixed at compile time.
pub trait ContactModel: Copy + Send + Sync {
    /// Plastic branch and memory of `δ_m`, `δ_k` (eqs. 3, 5).
    const PLASTIC: bool;
    /// Tangential spring between elements (eqs. 7–9).
    const FRICTION: bool;
    /// Flat remembered across separation (eq. 6); only with `PLASTIC`.
    const MEMORY: bool;
    /// Tangential spring against walls and piston.
    const WALL_FRICTION: bool;

    /// The constants.
    fn law(&self) -> &ContactLaw;

    /// One pair over a step of length `dt` (`None` at the initial evaluation), as
    /// [`super::pair::evaluate`].
    fn pair(
        &self,
        i: &Element,
        j: &Element,
        dt: Option<f64>,
        state: &mut PairState,
        pose: &mut Pose,
    ) -> Result<PairOutcome, CentresCoincide>;

    /// One element against a plane, as [`super::wall::wall_contact`].
    fn wall(
        &self,
        inward: Vector2<f64>,
        distance: f64,
        shear_force: f64,
        slip: Option<WallSlip>,
    ) -> WallOutcome;

    /// Elastic energy stored in a pair at approach `δ` (J): normal (eq. 4) and spring.
    fn pair_energy(&self, approach: f64, state: &PairState) -> f64 {
        let normal = stored_normal_energy(self.law(), approach, state.normal);
        if Self::FRICTION {
            normal + spring_energy(self.law(), state.shear_force)
        } else {
            normal
        }
    }

    /// Elastic energy of an element–plane contact at approach `δ_w` (J), its spring aside.
    fn wall_energy(&self, wall_approach: f64) -> f64 {
        wall_energy(self.law(), wall_approach)
    }

    /// Energy of a tangential spring carrying `F_s` (J).
    fn spring_energy(&self, shear_force: f64) -> f64 {
        spring_energy(self.law(), shear_force)
    }
}

/// The variant of [`ContactModel`] with the given features.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Model<
    const PLASTIC: bool,
    const FRICTION: bool,
    const MEMORY: bool,
    const WALL_FRICTION: bool,
> {
    /// The constants.
    pub law: ContactLaw,
}

impl<const PLASTIC: bool, const FRICTION: bool, const MEMORY: bool, const WALL_FRICTION: bool>
    ContactModel for Model<PLASTIC, FRICTION, MEMORY, WALL_FRICTION>
{
    const PLASTIC: bool = PLASTIC;
    const FRICTION: bool = FRICTION;
    const MEMORY: bool = MEMORY;
    const WALL_FRICTION: bool = WALL_FRICTION;

    fn law(&self) -> &ContactLaw {
        &self.law
    }

    #[inline(always)]
    fn pair(
        &self,
        i: &Element,
        j: &Element,
        dt: Option<f64>,
        state: &mut PairState,
        pose: &mut Pose,
    ) -> Result<PairOutcome, CentresCoincide> {
        evaluate_as::<PLASTIC, FRICTION, MEMORY>(&self.law, i, j, dt, state, pose)
    }

    #[inline(always)]
    fn wall(
        &self,
        inward: Vector2<f64>,
        distance: f64,
        shear_force: f64,
        slip: Option<WallSlip>,
    ) -> WallOutcome {
        wall_contact_as::<WALL_FRICTION>(&self.law, inward, distance, shear_force, slip)
    }
}

/// Which features a law turns on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Features {
    /// `P_pl` is finite.
    pub plastic: bool,
    /// Elements carry tangential springs.
    pub friction: bool,
    /// Plastic flats are remembered across separation (only when plastic).
    pub memory: bool,
    /// Walls and piston carry tangential springs.
    pub wall_friction: bool,
}

impl Features {
    /// The features of `law`.
    pub fn of(law: &ContactLaw) -> Self {
        let plastic = law.is_plastic();
        Features {
            plastic,
            friction: law.has_friction(),
            memory: plastic && law.memory,
            wall_friction: law.has_wall_friction(),
        }
    }
}

/// Work to do with the model of a law, whatever its variant.
pub trait WithModel {
    /// What the work returns.
    type Output;
    /// Does the work with `model`.
    fn apply<M: ContactModel>(self, model: M) -> Self::Output;
}

/// Hands `work` the variant of [`ContactModel`] that `law` selects.
pub fn with_model<W: WithModel>(law: &ContactLaw, work: W) -> W::Output {
    let law = *law;
    let f = Features::of(&law);
    macro_rules! pick {
        ($($p:literal $f:literal $m:literal $w:literal),* $(,)?) => {
            match (f.plastic, f.friction, f.memory, f.wall_friction) {
                $(($p, $f, $m, $w) => work.apply(Model::<$p, $f, $m, $w> { law }),)*
                (false, _, true, _) => unreachable!("memory is on only with plasticity"),
            }
        };
    }
    pick!(
        false false false false,
        false false false true,
        false true false false,
        false true false true,
        true false false false,
        true false false true,
        true false true false,
        true false true true,
        true true false false,
        true true false true,
        true true true false,
        true true true true,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::tests::paper_law;

    /// The element at `x` on the x axis, moving at `vx`, turned by `angle`, spinning at `spin`.
    fn at(x: f64, vx: f64, angle: f64, spin: f64) -> Element {
        Element {
            position: Vector2::new(x, 0.0001 * x),
            velocity: Vector2::new(vx, 0.3),
            angle,
            spin,
        }
    }

    /// A history of one pair: pressed past yield, separated, turned, pressed again; and an
    /// element sliding into a wall and out. The forces, torques, dissipations and stored
    /// energies `model` gives along it.
    fn history<M: ContactModel>(model: &M) -> Vec<String> {
        let law = model.law();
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
                .pair(&i, &j, Some(1e-7), &mut state, &mut pose)
                .unwrap();
            // What the pair does to the elements and the ledger (the bookkeeping of a feature
            // that is off, such as δ_m of an elastic law, is not kept at all).
            out.push(format!(
                "{:?} {:?} {:?} {:?} {:?} {:?}",
                r.force_on_i,
                r.torque,
                r.normal_force,
                r.plastic_dissipation,
                r.friction_dissipation,
                model.pair_energy(r.approach, &state)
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
            let wall = model.wall(Vector2::new(0.0, 1.0), distance, shear, Some(slip));
            shear = wall.shear_force;
            out.push(format!(
                "{wall:?} {}",
                model.wall_energy(law.radius - distance)
            ));
        }
        out
    }

    struct History;

    impl WithModel for History {
        type Output = ([bool; 4], Vec<String>);
        fn apply<M: ContactModel>(self, model: M) -> Self::Output {
            let flags = [M::PLASTIC, M::FRICTION, M::MEMORY, M::WALL_FRICTION];
            (flags, history(&model))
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
                        let law = ContactLaw {
                            friction,
                            memory,
                            wall_friction,
                            hertz: crate::contact::HertzConstant::Paper.value(2.0e11, 0.29, 0.01),
                            ..paper_law(p_pl)
                        };
                        let (flags, chosen) = with_model(&law, History);
                        let f = Features::of(&law);
                        assert_eq!(flags, [f.plastic, f.friction, f.memory, f.wall_friction]);
                        let full = if memory || !f.plastic {
                            history(&Model::<true, true, true, true> { law })
                        } else {
                            history(&Model::<true, true, false, true> { law })
                        };
                        assert_eq!(chosen, full, "{f:?}");
                    }
                }
            }
        }
    }
}
