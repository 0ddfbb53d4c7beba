//! Visco-elastic Hertz with Tsuji's dashpot, `contact.law = "viscoelastic_hertz"`: the law of
//! the paper's own earlier work (its references 1–3) and LAMMPS's `pair granular hertz/material
//! … damping tsuji` (docs/model.md §12).
//!
//! In the full overlap `x = 2δ`, with `E* = E/(2(1 − ν²))`, `R* = r/2`, `m* = m/2` and
//! `C* = (4/3)·E*·√R*`:
//!
//! * elastic part `F_e = C*·x^{3/2}`;
//! * dashpot `F_v = α·√(m*·C*·√x)·ẋ` (Tsuji et al. 1992: the damping of a spring whose secant
//!   stiffness is `C*√x`), with the dimensionless `α` = `contact.viscoelastic_hertz.alpha`;
//! * `F_n = max(F_e + F_v, 0)`: the elements never pull (LAMMPS's `limit_damping`).
//!
//! `ẋ = 2δ̇` is the half-step approach rate at mid-step, as the pair pass gives it. Both parts
//! scale alike with the impact speed, so a head-on collision has one restitution at every speed
//! (without the clamp, `α = √5·|ln e|/√(ln²e + π²)` would give back `e` to about 3·10⁻⁵; the
//! clamp raises it: `bench/peers/NOTES.md`). The history is the dashpot force `F_v` applied at
//! the last evaluation (`F_n − F_e`), so that the viscous loss of a step is booked as the
//! integrator does it: `½(F_v,old + F_v,new)·ẋ·dt`, into the ledger's own column `E_visc`.
//! Walls and piston are elastic (Hertz's mirror law, §5).

use serde::{Deserialize, Serialize};

use super::hertz::{effective_modulus, Hertz};
use crate::contact::law::{
    Account, Branch, ElasticImpact, Equivalent, History, Normal, NormalLaw, Recall,
};

/// `[contact.viscoelastic_hertz]`: the law's keys.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Keys {
    /// Tsuji's dimensionless damping coefficient `α`; 0 is elastic Hertz.
    pub alpha: f64,
}

impl Default for Keys {
    fn default() -> Self {
        Keys { alpha: 0.5 }
    }
}

impl super::Keys for Keys {
    type Law = ViscoelasticHertz;

    fn check(&self) -> Result<(), (&'static str, String)> {
        super::require(
            "contact.viscoelastic_hertz.alpha",
            self.alpha >= 0.0 && self.alpha.is_finite(),
            "a finite number ≥ 0",
            self.alpha,
        )
    }

    fn law(&self, elements: &super::Elements) -> ViscoelasticHertz {
        ViscoelasticHertz::new(
            elements.youngs_modulus,
            elements.poisson_ratio,
            elements.radius,
            elements.mass,
            self.alpha,
        )
    }
}

/// The constants of the law, in the full overlap.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViscoelasticHertz {
    /// `E*` (Pa).
    effective_modulus: f64,
    /// Tsuji's `α`.
    alpha: f64,
    /// The elastic part.
    hertz: Hertz,
    /// `α·√(m*·C*)` (kg^{1/2}·N^{1/2}/m^{3/4}), the dashpot per `x^{1/4}·ẋ`.
    damping: f64,
}

/// The dashpot force (N) a pair applied at its last evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Dashpot {
    /// `F_v` as applied, `F_n − F_e`.
    pub force: f64,
}

impl History for Dashpot {
    fn from_values([force, _]: [f64; 2]) -> Self {
        Dashpot { force }
    }
    fn values(self) -> [f64; 2] {
        [self.force, 0.0]
    }
}

impl ViscoelasticHertz {
    /// The law of two equal spheres of radius `radius` (m) and mass `mass` (kg), Young's
    /// modulus `youngs_modulus` (Pa), Poisson's ratio `poisson_ratio`, Tsuji's `alpha`.
    pub fn new(
        youngs_modulus: f64,
        poisson_ratio: f64,
        radius: f64,
        mass: f64,
        alpha: f64,
    ) -> Self {
        ViscoelasticHertz::of_contact(
            effective_modulus(youngs_modulus, poisson_ratio),
            0.5 * radius,
            0.5 * mass,
            alpha,
        )
    }

    /// The law of a contact of effective modulus `E*` (Pa), effective radius `R*` (m) and
    /// reduced mass `m*` (kg).
    fn of_contact(
        effective_modulus: f64,
        effective_radius: f64,
        reduced_mass: f64,
        alpha: f64,
    ) -> Self {
        let hertz = Hertz::of_contact(effective_modulus, effective_radius);
        ViscoelasticHertz {
            effective_modulus,
            alpha,
            hertz,
            damping: alpha * (reduced_mass * hertz.constant).sqrt(),
        }
    }

    /// The elastic force `C*·x^{3/2}` (N) at the full overlap `x > 0`.
    fn elastic(&self, overlap: f64) -> f64 {
        self.hertz.force(overlap)
    }
}

impl NormalLaw for ViscoelasticHertz {
    const NAME: &'static str = "viscoelastic_hertz";
    type History = Dashpot;
    const RECALL: Recall = Recall::UntilApart;
    const RATE: bool = true;
    const ACCOUNT: Option<Account> = Some(Account::Viscous);

    fn between(&self, equivalent: Equivalent) -> Self {
        ViscoelasticHertz::of_contact(
            self.effective_modulus,
            0.5 * equivalent.radius,
            0.5 * equivalent.mass,
            self.alpha,
        )
    }

    fn normal(&self, approach: f64, rate: f64, dt: Option<f64>, history: &mut Dashpot) -> Normal {
        let overlap = 2.0 * approach;
        let closing = 2.0 * rate;
        let (force, dashpot) = if overlap > 0.0 {
            let elastic = self.elastic(overlap);
            let force = (elastic + self.damping * overlap.sqrt().sqrt() * closing).max(0.0);
            (force, force - elastic)
        } else {
            (0.0, 0.0)
        };
        let dissipation = dt.map_or(0.0, |dt| 0.5 * (history.force + dashpot) * closing * dt);
        history.force = dashpot;
        Normal {
            force,
            branch: if force > 0.0 {
                Branch::Elastic
            } else {
                Branch::Apart
            },
            dissipation,
        }
    }

    fn stored_energy(&self, approach: f64, _: &Dashpot) -> f64 {
        self.hertz.energy(2.0 * approach.max(0.0))
    }

    fn wall_force(&self, wall_approach: f64) -> f64 {
        self.hertz.wall_force(wall_approach)
    }

    fn wall_energy(&self, wall_approach: f64) -> f64 {
        self.hertz.wall_energy(wall_approach)
    }

    fn stiffness(&self, force: f64) -> f64 {
        self.hertz.stiffness(force)
    }

    fn elastic_impact(&self, mass: f64, normal_speed: f64) -> ElasticImpact {
        self.hertz.impact(mass, normal_speed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn without_damping_it_is_hertz_and_the_stored_energy_is_its_work() {
        let law = ViscoelasticHertz::new(2.0e11, 0.29, 0.01, 0.0327, 0.0);
        let mut history = Dashpot::default();
        let out = law.normal(1e-6, 3.0, Some(1e-8), &mut history);
        assert_eq!(out.dissipation, 0.0);
        assert!((out.force / (law.hertz.constant * (2e-6f64).powf(1.5)) - 1.0).abs() < 1e-12);
        let h = 1e-12;
        let slope = (law.stored_energy(1e-6 + h, &history) - law.stored_energy(1e-6 - h, &history))
            / (2.0 * h);
        assert!((slope / (2.0 * out.force) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn the_dashpot_opposes_the_motion_and_never_pulls() {
        let law = ViscoelasticHertz::new(2.0e11, 0.29, 0.01, 0.0327, 0.5);
        let mut history = Dashpot::default();
        let closing = law.normal(1e-6, 1.0, Some(1e-8), &mut history);
        assert!(closing.force > law.elastic(2e-6) && history.force > 0.0);
        assert!(closing.dissipation > 0.0);
        let opening = law.normal(1e-6, -1.0, Some(1e-8), &mut history);
        assert!(opening.force < law.elastic(2e-6) && history.force < 0.0);
        let pulling = law.normal(1e-9, -100.0, Some(1e-8), &mut history);
        assert_eq!(pulling.force, 0.0);
        assert_eq!(history.force, -law.elastic(2e-9));
    }
}
