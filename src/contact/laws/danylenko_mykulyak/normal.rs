//! Normal force: the elastic-plastic Hertz law, eqs. (2)–(6) of the paper.
//!
//! With the approach `δ` (half overlap, eq. 1), the pair's largest approach so far `δ_m` and its
//! residual plastic approach `δ_k` (both 0 for a fresh pair), and `δ_pl = (2π r P_pl / C)²`:
//!
//! | case | force `F_n` | state |
//! |---|---|---|
//! | `δ ≤ δ_k` | 0 (apart) | unchanged |
//! | `δ_k < δ ≤ δ_m` | `C (δ − δ_k)^{3/2}` (eq. 4, unloading and reloading) | unchanged |
//! | `δ > δ_m`, `δ < δ_pl` | `C δ^{3/2}` (eq. 2, virgin elastic) | `δ_m = δ` |
//! | `δ > δ_m`, `δ ≥ δ_pl` | `2π r P_pl δ` (eq. 3, virgin plastic) | `δ_m = δ`, `δ_k = δ − (2π r P_pl δ / C)^{2/3}` (eq. 5) |
//!
//! Our readings. Eq. (3) is printed as the constant `2π r P_pl δ_pl`; only the linear branch
//! `2π r P_pl δ` agrees with eq. (5) and keeps `F_n` continuous at `δ_pl` and at `δ_m` (note A).
//! Eq. (6) — the distance corrected by the previous plastic deformation — is the same shift by
//! `δ_k` as eq. (4): it is applied once, here, never twice. A remembered pair reloads elastically
//! along `C(δ − δ_k)^{3/2}` up to `δ_m`, then continues on the plastic branch.
//!
//! With `P_pl = ∞` the law is exactly eq. (2) and the state is left untouched.

use super::DanylenkoMykulyak;
use crate::contact::law::Branch;
pub use crate::contact::law::NormalState;

/// The normal force on a pair and its updated memory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalResponse {
    /// `F_n` (N), never negative.
    pub force: f64,
    /// The pair's state after this approach.
    pub state: NormalState,
    /// The branch taken.
    pub branch: Branch,
}

/// Residual approach `δ_k = δ_m − (2π r P_pl δ_m / C)^{2/3}` after plastic loading to `δ_m`
/// (eq. 5). Only meaningful for `δ_m ≥ δ_pl`.
pub fn residual_approach(law: &DanylenkoMykulyak, max_approach: f64) -> f64 {
    max_approach - (law.plastic_slope() * max_approach / law.hertz).powf(2.0 / 3.0)
}

/// Tangent stiffness `dF_n/dδ = (3/2)·C·√δ` (N/m) of the elastic Hertz branch (eq. 2) where it
/// carries the force `force`, i.e. at `δ = (F/C)^{2/3}`. Against the centre distance of a pair
/// (the full overlap 2δ) it is half that. The mirror law of a wall has the same form in `δ_w`.
pub fn hertz_stiffness(law: &DanylenkoMykulyak, force: f64) -> f64 {
    let approach = (force / law.hertz).powf(2.0 / 3.0);
    1.5 * law.hertz * approach.sqrt()
}

/// The Hertz force `C·x^{3/2}` (N) at an elastic overlap `x > 0` (m): eq. (2) at `x = δ`,
/// eq. (4) at `x = δ − δ_k`, and the mirror law of a wall at `x = δ_w`. Written once, here.
pub fn hertz_force(law: &DanylenkoMykulyak, overlap: f64) -> f64 {
    law.hertz * overlap * overlap.sqrt()
}

/// Evaluates the normal law at approach `δ` for a pair with memory `state`.
///
/// The force is continuous where the branches meet, at `δ_pl` (eq. 2 against eq. 3):
///
/// ```
/// use dem2d::contact::law::Branch;
/// use dem2d::contact::laws::danylenko_mykulyak::normal::{normal_force, NormalState};
/// use dem2d::contact::laws::danylenko_mykulyak::{DanylenkoMykulyak, HertzConstant};
///
/// let law = DanylenkoMykulyak {
///     radius: 0.01,
///     hertz: HertzConstant::Paper.value(2.0e11, 0.29, 0.01),
///     plastic_limit: 1.0e9,
///     memory: true,
/// };
/// let yield_approach = law.yield_approach();
/// let below = normal_force(&law, yield_approach * (1.0 - 1e-12), NormalState::default());
/// let above = normal_force(&law, yield_approach * (1.0 + 1e-12), NormalState::default());
/// assert_eq!((below.branch, above.branch), (Branch::Elastic, Branch::Plastic));
/// assert!((below.force / above.force - 1.0).abs() < 1e-10);
/// assert!((above.force / law.yield_force() - 1.0).abs() < 1e-10);
/// ```
pub fn normal_force(law: &DanylenkoMykulyak, approach: f64, state: NormalState) -> NormalResponse {
    if law.is_plastic() {
        normal_force_as::<true>(law, approach, state)
    } else {
        normal_force_as::<false>(law, approach, state)
    }
}

/// The branch of the elastic law (eq. 2) at approach `δ`: pressed while the elements overlap.
#[inline(always)]
pub fn elastic_branch(approach: f64) -> Branch {
    if approach > 0.0 {
        Branch::Elastic
    } else {
        Branch::Apart
    }
}

/// [`normal_force`] compiled for a law known to be plastic (`PLASTIC`, `P_pl` finite) or
/// elastic; the law's compiled variants ([`super::Variant`]) call it with their constant.
#[inline(always)]
pub fn normal_force_as<const PLASTIC: bool>(
    law: &DanylenkoMykulyak,
    approach: f64,
    state: NormalState,
) -> NormalResponse {
    let hertz = |overlap: f64| hertz_force(law, overlap);
    if !PLASTIC {
        // Without a branch on the sign of δ: `C·0·√0` is the +0 of the apart case, and a
        // candidate list is about half apart, half pressed, in no order a processor can predict.
        return NormalResponse {
            force: hertz(approach.max(0.0)),
            state,
            branch: elastic_branch(approach),
        };
    }
    if approach <= state.residual_approach {
        return NormalResponse {
            force: 0.0,
            state,
            branch: Branch::Apart,
        };
    }
    if approach <= state.max_approach {
        return NormalResponse {
            force: hertz(approach - state.residual_approach),
            state,
            branch: Branch::Reloading,
        };
    }
    if approach < law.yield_approach() {
        return NormalResponse {
            force: hertz(approach),
            state: NormalState {
                max_approach: approach,
                residual_approach: 0.0,
            },
            branch: Branch::Elastic,
        };
    }
    NormalResponse {
        force: law.plastic_slope() * approach,
        state: NormalState {
            max_approach: approach,
            residual_approach: residual_approach(law, approach),
        },
        branch: Branch::Plastic,
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::paper_law;
    use super::*;

    fn fresh() -> NormalState {
        NormalState::default()
    }

    #[test]
    fn continuous_at_yield_approach() {
        let law = paper_law(1e9);
        let yield_approach = law.yield_approach();
        let below = normal_force(&law, yield_approach * (1.0 - 1e-12), fresh());
        let at = normal_force(&law, yield_approach, fresh());
        assert_eq!(below.branch, Branch::Elastic);
        assert_eq!(at.branch, Branch::Plastic);
        assert!((below.force / at.force - 1.0).abs() < 1e-11);
        assert!((at.force / law.yield_force() - 1.0).abs() < 1e-12);
        // At δ_pl the residual approach is zero: the flat only starts to form there.
        assert!(at.state.residual_approach.abs() < 1e-12 * yield_approach);
    }

    #[test]
    fn continuous_at_max_approach() {
        let law = paper_law(1e9);
        let max_approach = 3.0 * law.yield_approach();
        let loaded = normal_force(&law, max_approach, fresh());
        assert_eq!(loaded.branch, Branch::Plastic);
        let unloading = normal_force(&law, max_approach * (1.0 - 1e-12), loaded.state);
        assert_eq!(unloading.branch, Branch::Reloading);
        assert!((unloading.force / loaded.force - 1.0).abs() < 1e-10);
        let beyond = normal_force(&law, max_approach * (1.0 + 1e-12), loaded.state);
        assert_eq!(beyond.branch, Branch::Plastic);
        assert!((beyond.force / loaded.force - 1.0).abs() < 1e-10);
    }

    #[test]
    fn unloading_reaches_zero_at_residual_approach() {
        let law = paper_law(1e9);
        let loaded = normal_force(&law, 5.0 * law.yield_approach(), fresh());
        let residual = loaded.state.residual_approach;
        assert!(residual > 0.0);
        assert_eq!(normal_force(&law, residual, loaded.state).force, 0.0);
        let just_above = normal_force(&law, residual * (1.0 + 1e-9), loaded.state);
        assert!(just_above.force > 0.0 && just_above.force < 1e-6 * loaded.force);
    }

    #[test]
    fn hertz_stiffness_is_the_slope_of_the_force() {
        let law = paper_law(f64::INFINITY);
        let approach = 3e-5;
        let h = 1e-9;
        let force = |a: f64| normal_force(&law, a, fresh()).force;
        let slope = (force(approach + h) - force(approach - h)) / (2.0 * h);
        assert!((hertz_stiffness(&law, force(approach)) / slope - 1.0).abs() < 1e-6);
    }

    #[test]
    fn plastic_branch_is_softer_than_hertz() {
        // docs/model.md §3: the plastic tangent 2π r P_pl is 2/3 of Hertz's tangent (3/2)Cδ^{1/2} at δ_pl.
        let law = paper_law(2e9);
        let hertz_tangent = 1.5 * law.hertz * law.yield_approach().sqrt();
        assert!((law.plastic_slope() / hertz_tangent - 2.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn infinite_limit_is_plain_hertz_and_keeps_no_state() {
        let law = paper_law(f64::INFINITY);
        let approach = 1e-4;
        let response = normal_force(&law, approach, fresh());
        // x·√x and powf(1.5) may differ in the last bit.
        assert!(
            (response.force / (law.hertz * approach.powf(1.5)) - 1.0).abs() < 4.0 * f64::EPSILON
        );
        assert_eq!(response.state, fresh());
    }
}
