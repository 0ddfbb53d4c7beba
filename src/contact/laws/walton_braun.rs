//! Walton & Braun (1986), `contact.law = "walton_braun"`: the linear hysteretic spring
//! (LIGGGHTS `model hooke/hysteresis` at a fixed unloading stiffness; docs/model.md §11).
//!
//! In the full overlap `x = 2δ`, with the loading stiffness `k_1` and the unloading stiffness
//! `k_2 ≥ k_1` (`contact.walton_braun.loading_stiffness`, `unloading_stiffness`, N/m):
//!
//! * virgin loading: `F = k_1·x`;
//! * unloading and reloading below the largest overlap `x_m`: `F = k_2·(x − x_p)` with the
//!   residual overlap `x_p = x_m·(1 − k_1/k_2)`, where the two lines meet;
//! * no force at or below `x_p`; the history is forgotten once the elements are apart.
//!
//! Loading to `x_m` does the work `½k_1x_m²`, of which unloading returns `½k_1²x_m²/k_2`: the
//! plastic work `D(x_m) = ½k_1x_m²(1 − k_1/k_2)` is booked to `E_pl`, and a head-on collision
//! leaves with `e = √(k_1/k_2)` at any speed. Walls and piston are the elastic mirror law
//! `F = k_1·2δ_w` (§5).

use serde::{Deserialize, Serialize};

use crate::contact::law::{
    Account, Branch, ElasticImpact, Equivalent, Normal, NormalLaw, NormalState, Recall,
};

/// `[contact.walton_braun]`: the law's keys.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Keys {
    /// Loading stiffness `k_1` (N/m, against the full overlap).
    pub loading_stiffness: f64,
    /// Unloading stiffness `k_2` (N/m), at least `k_1`.
    pub unloading_stiffness: f64,
}

impl Default for Keys {
    fn default() -> Self {
        Keys {
            loading_stiffness: 1.0e7,
            unloading_stiffness: 2.0e7,
        }
    }
}

impl super::Keys for Keys {
    type Law = WaltonBraun;

    fn check(&self) -> Result<(), (&'static str, String)> {
        let (k1, k2) = (self.loading_stiffness, self.unloading_stiffness);
        super::require(
            "contact.walton_braun.loading_stiffness",
            k1 > 0.0 && k1.is_finite(),
            "a finite stiffness > 0 N/m",
            k1,
        )?;
        let allowed = format!(
            "a finite stiffness ≥ loading_stiffness = {} N/m",
            crate::engine::short(k1)
        );
        super::require(
            "contact.walton_braun.unloading_stiffness",
            k2 >= k1 && k2.is_finite(),
            &allowed,
            k2,
        )
    }

    fn law(&self, _: &super::Elements) -> WaltonBraun {
        WaltonBraun {
            loading_stiffness: self.loading_stiffness,
            unloading_stiffness: self.unloading_stiffness,
        }
    }
}

/// The constants of the law, against the full overlap.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WaltonBraun {
    /// `k_1` (N/m).
    pub loading_stiffness: f64,
    /// `k_2` (N/m), at least `k_1`.
    pub unloading_stiffness: f64,
}

impl WaltonBraun {
    /// The residual overlap `x_p` (m) after loading to `x_m`.
    fn residual_overlap(&self, max_overlap: f64) -> f64 {
        max_overlap * (1.0 - self.loading_stiffness / self.unloading_stiffness)
    }

    /// The plastic work `D(x_m)` (J).
    pub fn plastic_work(&self, max_overlap: f64) -> f64 {
        0.5 * self.loading_stiffness
            * max_overlap
            * max_overlap
            * (1.0 - self.loading_stiffness / self.unloading_stiffness)
    }

    /// The restitution of a head-on collision, `√(k_1/k_2)`.
    pub fn restitution(&self) -> f64 {
        (self.loading_stiffness / self.unloading_stiffness).sqrt()
    }
}

impl NormalLaw for WaltonBraun {
    const NAME: &'static str = "walton_braun";
    type History = NormalState;
    const RECALL: Recall = Recall::UntilApart;
    const YIELDS: bool = true;
    const ACCOUNT: Option<Account> = Some(Account::Plastic);

    /// The stiffnesses are the scene's, in N/m, whatever the elements' size.
    fn between(&self, _: Equivalent) -> Self {
        *self
    }

    fn normal(&self, approach: f64, _: f64, _: Option<f64>, history: &mut NormalState) -> Normal {
        let overlap = 2.0 * approach;
        let max_overlap = 2.0 * history.max_approach;
        if overlap > max_overlap {
            let dissipation = self.plastic_work(overlap) - self.plastic_work(max_overlap);
            *history = NormalState {
                max_approach: approach,
                residual_approach: 0.5 * self.residual_overlap(overlap),
            };
            return Normal {
                force: self.loading_stiffness * overlap,
                branch: if self.unloading_stiffness > self.loading_stiffness {
                    Branch::Plastic
                } else {
                    Branch::Elastic
                },
                dissipation,
            };
        }
        if approach <= history.residual_approach {
            return Normal::APART;
        }
        Normal {
            force: self.unloading_stiffness * (overlap - 2.0 * history.residual_approach),
            branch: Branch::Reloading,
            dissipation: 0.0,
        }
    }

    fn stored_energy(&self, approach: f64, history: &NormalState) -> f64 {
        let elastic = 2.0 * (approach - history.residual_approach);
        if elastic > 0.0 {
            0.5 * self.unloading_stiffness * elastic * elastic
        } else {
            0.0
        }
    }

    fn wall_force(&self, wall_approach: f64) -> f64 {
        if wall_approach > 0.0 {
            2.0 * self.loading_stiffness * wall_approach
        } else {
            0.0
        }
    }

    fn wall_energy(&self, wall_approach: f64) -> f64 {
        // ∫ 2k_1δ_w dδ_w: the element alone moves.
        if wall_approach > 0.0 {
            self.loading_stiffness * wall_approach * wall_approach
        } else {
            0.0
        }
    }

    fn stiffness(&self, _: f64) -> f64 {
        2.0 * self.unloading_stiffness
    }

    fn elastic_impact(&self, mass: f64, normal_speed: f64) -> ElasticImpact {
        // m* ẍ = −k_1 x with m* = m/2: x_m = V/ω, half a period π/ω.
        let omega = (self.loading_stiffness / (0.5 * mass)).sqrt();
        let max_overlap = normal_speed / omega;
        ElasticImpact {
            max_approach: 0.5 * max_overlap,
            contact_time: std::f64::consts::PI / omega,
            peak_force: self.loading_stiffness * max_overlap,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loading_and_unloading_meet_at_the_peak_and_the_work_splits_into_stored_and_plastic() {
        let law = WaltonBraun {
            loading_stiffness: 3.0e7,
            unloading_stiffness: 6.0e7,
        };
        let mut history = NormalState::default();
        let peak = law.normal(1e-5, 0.0, None, &mut history);
        let mut probe = history;
        let just_below = law.normal(1e-5 * (1.0 - 1e-12), 0.0, None, &mut probe);
        assert!((just_below.force / peak.force - 1.0).abs() < 1e-9);
        let work = 0.5 * law.loading_stiffness * (2e-5f64).powi(2);
        let stored = law.stored_energy(1e-5, &history);
        assert!(((stored + peak.dissipation) / work - 1.0).abs() < 1e-12);
        assert!((stored / work - law.restitution().powi(2)).abs() < 1e-12);
        let mut probe = history;
        let at_rest = law.normal(history.residual_approach, 0.0, None, &mut probe);
        assert_eq!((at_rest.force, at_rest.branch), (0.0, Branch::Apart));
    }
}
