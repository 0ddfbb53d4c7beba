//! The paper's law's energies for the ledger (docs/model.md §7, the paper's Fig. 2); the
//! tangential spring's are in [`crate::contact::tangential`].
//!
//! The work of the normal force along the centre distance is `F_n·dδ̃ = 2F_n·dδ`, so
//!
//! * stored elastic energy of a pair: `E_el = (4/5)·C·(δ − δ_k)^{5/2}` for `δ > δ_k`, else 0
//!   (`2∫C x^{3/2} dx` along eq. 4);
//! * plastic dissipation after loading to `δ_m`: the virgin loading work
//!   `(4/5)Cδ_pl^{5/2} + 2π r P_pl (δ_m² − δ_pl²)` minus what elastic unloading from `δ_m` returns,
//!   `(4/5)C(δ_m − δ_k)^{5/2}`. With `x = δ_m/δ_pl ≥ 1` and eq. (5) this is
//!   `D(δ_m) = C δ_pl^{5/2} · (x² − 1/5 − (4/5)·x^{5/3})`, a function of `δ_m` alone, 0 at `x = 1`
//!   and increasing; it is 0 below `δ_pl`. It is evaluated with `k = 2π r P_pl = C√δ_pl` as
//!   `k δ_m² − k δ_pl²/5 − (4/5)·F·(F/C)^{2/3}` with `F = kδ_m`, which neither overflows nor
//!   underflows into `0·∞` for a tiny P_pl;
//! * wall (mirror) contact: `E_w = (2/5)·C·δ_w^{5/2}` (the element alone moves by `dδ_w`).

use super::normal::NormalState;
use super::DanylenkoMykulyak;

/// Elastic energy (J) stored in a pair at approach `δ`: `(4/5)C(δ − δ_k)^{5/2}`.
///
/// Without a branch on the sign of `δ − δ_k` (`C·0·0·√0` is the +0 of a pair apart): the ledger
/// sums it over every candidate, about half of them apart in no predictable order.
pub fn stored_normal_energy(law: &DanylenkoMykulyak, approach: f64, state: NormalState) -> f64 {
    let elastic = (approach - state.residual_approach).max(0.0);
    0.8 * law.hertz * elastic * elastic * elastic.sqrt()
}

/// Plastic dissipation `D(δ_m)` (J) of a pair loaded to `δ_m`; 0 below `δ_pl` and when elastic.
pub fn plastic_dissipation(law: &DanylenkoMykulyak, max_approach: f64) -> f64 {
    let yield_approach = law.yield_approach();
    if max_approach.is_nan() || max_approach <= yield_approach {
        return 0.0;
    }
    // At δ_m the force is F = kδ_m = C(δ_m − δ_k)^{3/2}; unloading returns (4/5)·F·(F/C)^{2/3}.
    let k = law.plastic_slope();
    let force = k * max_approach;
    let returned = 0.8 * force * (force / law.hertz).powf(2.0 / 3.0);
    k * (max_approach * max_approach - 0.2 * yield_approach * yield_approach) - returned
}

/// Elastic energy (J) of an element pressed `δ_w` into a wall: `(2/5)C δ_w^{5/2}`.
pub fn wall_energy(law: &DanylenkoMykulyak, wall_approach: f64) -> f64 {
    if wall_approach > 0.0 {
        0.4 * law.hertz * wall_approach * wall_approach * wall_approach.sqrt()
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::super::normal::{normal_force, residual_approach};
    use super::super::tests::paper_law;
    use super::*;

    /// `2∫F_n dδ` along the virgin curve by the trapezoidal rule on a fine grid.
    fn loading_work(law: &DanylenkoMykulyak, max_approach: f64) -> f64 {
        let n = 200_000;
        let h = max_approach / n as f64;
        let force = |a: f64| normal_force(law, a, NormalState::default()).force;
        let inner: f64 = (1..n).map(|k| force(k as f64 * h)).sum();
        2.0 * h * (inner + 0.5 * force(max_approach))
    }

    #[test]
    fn plastic_dissipation_is_loading_work_minus_elastic_return() {
        let law = paper_law(1e9);
        for factor in [1.5, 3.0, 10.0] {
            let max_approach = factor * law.yield_approach();
            let state = NormalState {
                max_approach,
                residual_approach: residual_approach(&law, max_approach),
            };
            let returned = stored_normal_energy(&law, max_approach, state);
            let expected = loading_work(&law, max_approach) - returned;
            let d = plastic_dissipation(&law, max_approach);
            assert!(
                (d / expected - 1.0).abs() < 1e-6,
                "x = {factor}: {d} vs {expected}"
            );
        }
    }

    #[test]
    fn plastic_dissipation_starts_at_zero_and_grows() {
        let law = paper_law(2e9);
        let yield_approach = law.yield_approach();
        assert_eq!(plastic_dissipation(&law, yield_approach), 0.0);
        assert_eq!(plastic_dissipation(&law, 0.5 * yield_approach), 0.0);
        let mut previous = 0.0;
        for k in 1..100 {
            let d = plastic_dissipation(&law, yield_approach * (1.0 + 0.1 * k as f64));
            assert!(d > previous);
            previous = d;
        }
        assert_eq!(plastic_dissipation(&paper_law(f64::INFINITY), 1.0), 0.0);
    }

    #[test]
    fn a_vanishing_plastic_limit_gives_finite_dissipation() {
        for p_pl in [1e-60, 1e-200] {
            let law = paper_law(p_pl);
            let d = plastic_dissipation(&law, 1e-3);
            assert!(d.is_finite() && d >= 0.0, "{p_pl}: {d}");
        }
    }

    #[test]
    fn stored_energy_is_work_of_the_unloading_force() {
        // d E_el / dδ = 2 F_n on the unloading branch.
        let law = paper_law(1e9);
        let max_approach = 4.0 * law.yield_approach();
        let state = normal_force(&law, max_approach, NormalState::default()).state;
        let approach = 0.5 * (max_approach + state.residual_approach);
        let h = 1e-6 * approach;
        let slope = (stored_normal_energy(&law, approach + h, state)
            - stored_normal_energy(&law, approach - h, state))
            / (2.0 * h);
        let force = normal_force(&law, approach, state).force;
        assert!((slope / (2.0 * force) - 1.0).abs() < 1e-8);
    }
}
