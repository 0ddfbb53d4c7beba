//! The law of Danylenko & Mykulyak (2009), `contact.law = "danylenko_mykulyak"` (the default):
//! Hertz's elastic law up to the plasticity limit, a linear plastic branch past it, elastic
//! unloading along a flat of residual depth `δ_k`, and the flat remembered across separation
//! while the elements do not turn it away (eqs. 2–6; docs/model.md §3).
//!
//! * [`normal`]: the force, eqs. (2)–(5);
//! * [`memory`]: the rotation test of eq. (6);
//! * [`energy`]: the stored energy and the plastic dissipation `D(δ_m)` of the ledger.
//!
//! The law is compiled as one of three [`Variant`]s, chosen once from its constants: elastic
//! (`P_pl = ∞`, Hertz's `C δ^{3/2}` alone, evaluated in packed runs), plastic without memory,
//! and plastic with the memory of eq. (6).

pub mod energy;
pub mod memory;
pub mod normal;

use serde::{Deserialize, Serialize};

use self::energy::{plastic_dissipation, stored_normal_energy, wall_energy};
use self::normal::{hertz_force, hertz_stiffness, normal_force_as, NormalState};
use crate::contact::law::{
    Account, Branch, ElasticImpact, Equivalent, Normal, NormalLaw, Recall, WithLaw,
};
use crate::contact::model::{compose, ContactModel, WithModel};
use crate::contact::pair::{
    CentresCoincide, Element, PairOutcome, PairState, Pose, SeparationPose,
};
use crate::contact::tangential::Tangential;

/// Which constant multiplies `δ^{3/2}` (docs/model.md §2, note C).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HertzConstant {
    /// `C = (√2/3)·E/(1−ν²)·√r`, applied to the half overlap exactly as printed.
    Paper,
    /// `2√2·C`: the textbook Hertz force of two spheres written in the half overlap.
    Textbook,
}

impl HertzConstant {
    /// The Hertz constant `C` (N/m^{3/2}) of two equal elements of radius `r` (eq. 2).
    pub fn value(self, youngs_modulus: f64, poisson_ratio: f64, radius: f64) -> f64 {
        let paper = std::f64::consts::SQRT_2 / 3.0 * youngs_modulus
            / (1.0 - poisson_ratio * poisson_ratio)
            * radius.sqrt();
        match self {
            HertzConstant::Paper => paper,
            HertzConstant::Textbook => 2.0 * std::f64::consts::SQRT_2 * paper,
        }
    }
}

/// The constants of the paper's law and what follows from them.
///
/// `plastic_limit = f64::INFINITY` is the exact elastic Hertz law: the yield approach is then
/// infinite, no branch of [`normal`] past `δ_pl` is ever taken and no pair needs plastic memory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DanylenkoMykulyak {
    /// Element radius `r` (m).
    pub radius: f64,
    /// Hertz constant `C` (N/m^{3/2}).
    pub hertz: f64,
    /// Plasticity limit `P_pl` (Pa), possibly infinite.
    pub plastic_limit: f64,
    /// Whether a pair remembers its plastic flat across separation (eq. 6).
    pub memory: bool,
}

impl DanylenkoMykulyak {
    /// Slope `2π r P_pl` (N/m) of the plastic branch (eq. 3, note A); infinite when elastic.
    pub fn plastic_slope(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.radius * self.plastic_limit
    }

    /// Yield approach `δ_pl = (2π r P_pl / C)²` (m), where the plastic branch begins.
    pub fn yield_approach(&self) -> f64 {
        (self.plastic_slope() / self.hertz).powi(2)
    }

    /// Yield force `F_pl = C·δ_pl^{3/2} = (2π r P_pl)³/C²` (N), docs/model.md §8.
    pub fn yield_force(&self) -> f64 {
        self.plastic_slope().powi(3) / (self.hertz * self.hertz)
    }

    /// The law of the same material between two equal elements of radius `radius` (m): `C`
    /// grows as `√r` (eq. 2), and the plastic slope and the yield approach follow from it and
    /// `r` (docs/model.md §16).
    #[inline(always)]
    pub fn between(&self, radius: f64) -> Self {
        DanylenkoMykulyak {
            radius,
            hertz: self.hertz * (radius / self.radius).sqrt(),
            ..*self
        }
    }

    /// True when the law can yield, i.e. `P_pl` is finite.
    pub fn is_plastic(&self) -> bool {
        self.plastic_limit.is_finite()
    }

    /// Hands `work` the variant these constants select.
    pub fn select<W: WithLaw>(self, work: W) -> W::Output {
        match (self.is_plastic(), self.memory) {
            (false, _) => work.apply(Variant::<false, false>(self)),
            (true, false) => work.apply(Variant::<true, false>(self)),
            (true, true) => work.apply(Variant::<true, true>(self)),
        }
    }
}

/// Evaluates the pair (i, j) under the paper's law `law` and the springs `tangential`, in the
/// variant they select: what the engines compute for it ([`crate::contact::pair::evaluate_as`]).
#[allow(clippy::too_many_arguments)]
pub fn evaluate(
    law: &DanylenkoMykulyak,
    tangential: &Tangential,
    i: &Element,
    j: &Element,
    dt: Option<f64>,
    state: &mut PairState,
    pose: &mut Pose,
) -> Result<PairOutcome, CentresCoincide> {
    struct Once<'a> {
        radius: f64,
        tangential: Tangential,
        i: &'a Element,
        j: &'a Element,
        dt: Option<f64>,
        state: &'a mut PairState,
        pose: &'a mut Pose,
    }
    impl WithModel for Once<'_> {
        type Output = Result<PairOutcome, CentresCoincide>;
        fn apply<M: ContactModel>(self, model: M) -> Self::Output {
            model.pair(self.i, self.j, None, self.dt, self.state, self.pose)
        }
    }
    impl WithLaw for Once<'_> {
        type Output = Result<PairOutcome, CentresCoincide>;
        fn apply<L: NormalLaw>(self, law: L) -> Self::Output {
            compose(law, self.radius, self.tangential, self)
        }
    }
    law.select(Once {
        radius: law.radius,
        tangential: *tangential,
        i,
        j,
        dt,
        state,
        pose,
    })
}

/// The paper's law compiled with plasticity (`PLASTIC`: `P_pl` finite) and the memory of
/// eq. (6) (`MEMORY`, only with `PLASTIC`) on or off: what is off is not in the code.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variant<const PLASTIC: bool, const MEMORY: bool>(pub DanylenkoMykulyak);

/// `∫_0^1 dx/√(1 − x^{5/2}) = (2/5)·B(2/5, 1/2)`: the Hertz contact time is
/// `t_c = 4·HERTZ_TIME_FACTOR·δ_m/V` for relative speed V.
pub const HERTZ_TIME_FACTOR: f64 = 1.471_61;

impl<const PLASTIC: bool, const MEMORY: bool> NormalLaw for Variant<PLASTIC, MEMORY> {
    const NAME: &'static str = "danylenko_mykulyak";
    type History = NormalState;
    const RECALL: Recall = match (PLASTIC, MEMORY) {
        (false, _) => Recall::Nothing,
        (true, false) => Recall::UntilApart,
        (true, true) => Recall::Pose,
    };
    const PACKED: bool = !PLASTIC;
    const YIELDS: bool = PLASTIC;
    const ACCOUNT: Option<Account> = if PLASTIC {
        Some(Account::Plastic)
    } else {
        None
    };

    #[inline(always)]
    fn normal(&self, approach: f64, _: f64, _: Option<f64>, history: &mut NormalState) -> Normal {
        let law = &self.0;
        let response = normal_force_as::<PLASTIC>(law, approach, *history);
        let dissipation = if PLASTIC && response.branch == Branch::Plastic {
            plastic_dissipation(law, response.state.max_approach)
                - plastic_dissipation(law, history.max_approach)
        } else {
            0.0
        };
        *history = response.state;
        Normal {
            force: response.force,
            branch: response.branch,
            dissipation,
        }
    }

    #[inline(always)]
    fn packed_force(&self, approach: f64) -> f64 {
        // Without a branch on the sign of δ: `C·0·√0` is the +0 of the apart case.
        hertz_force(&self.0, approach.max(0.0))
    }

    #[inline(always)]
    fn stored_energy(&self, approach: f64, history: &NormalState) -> f64 {
        stored_normal_energy(&self.0, approach, *history)
    }

    #[inline(always)]
    fn between(&self, equivalent: Equivalent) -> Self {
        Variant(self.0.between(equivalent.radius))
    }

    fn recall(
        &self,
        history: NormalState,
        then: SeparationPose,
        now: SeparationPose,
        radii: [f64; 2],
    ) -> NormalState {
        memory::recall(&self.0, history, then, now, radii)
    }

    #[inline(always)]
    fn keeps_pose(&self, history: &NormalState) -> bool {
        history.residual_approach > 0.0
    }

    #[inline(always)]
    fn wall_force(&self, wall_approach: f64) -> f64 {
        if wall_approach > 0.0 {
            hertz_force(&self.0, wall_approach)
        } else {
            0.0
        }
    }

    fn wall_energy(&self, wall_approach: f64) -> f64 {
        wall_energy(&self.0, wall_approach)
    }

    fn stiffness(&self, force: f64) -> f64 {
        // The plastic branch and unloading along a flat are never stiffer than Hertz's curve
        // at the same force (docs/model.md §3).
        hertz_stiffness(&self.0, force)
    }

    fn yield_force(&self) -> f64 {
        self.0.yield_force()
    }

    fn elastic_impact(&self, mass: f64, normal_speed: f64) -> ElasticImpact {
        // `m δ̈ = −Cδ^{3/2}` in the half overlap: `δ_m = (5 m V²/(16 C))^{2/5}`.
        let law = &self.0;
        let max_approach =
            (5.0 * mass * normal_speed * normal_speed / (16.0 * law.hertz)).powf(0.4);
        ElasticImpact {
            max_approach,
            contact_time: 4.0 * HERTZ_TIME_FACTOR * max_approach / normal_speed,
            peak_force: hertz_force(law, max_approach),
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The paper's constants (E = 2e10 Pa printed) with a given plasticity limit.
    pub fn paper_law(plastic_limit: f64) -> DanylenkoMykulyak {
        DanylenkoMykulyak {
            radius: 0.01,
            hertz: HertzConstant::Paper.value(2.0e10, 0.29, 0.01),
            plastic_limit,
            memory: true,
        }
    }

    #[test]
    fn paper_hertz_constant_matches_model_scale() {
        // docs/model.md §8: C ≈ 1.029e9 N/m^{3/2} with the printed constants.
        let c = HertzConstant::Paper.value(2.0e10, 0.29, 0.01);
        assert!((c / 1.029e9 - 1.0).abs() < 1e-3, "C = {c}");
        let textbook = HertzConstant::Textbook.value(2.0e10, 0.29, 0.01);
        assert!((textbook / c - 2.0 * 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn yield_force_is_hertz_at_yield_approach() {
        let law = paper_law(1e9);
        let via_hertz = law.hertz * law.yield_approach().powf(1.5);
        assert!((law.yield_force() / via_hertz - 1.0).abs() < 1e-12);
        // docs/model.md §8: about 2.3e5 N at P_pl = 1e9 with E = 2e10.
        assert!((law.yield_force() / 2.3e5 - 1.0).abs() < 0.02);
    }

    #[test]
    fn elastic_law_never_yields() {
        let law = paper_law(f64::INFINITY);
        assert!(!law.is_plastic());
        assert_eq!(law.yield_approach(), f64::INFINITY);
    }
}
