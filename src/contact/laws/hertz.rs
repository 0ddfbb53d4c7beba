//! Hertz's elastic law of two equal spheres in the full overlap `x = 2δ`, which the peers' laws
//! share (docs/model.md §10): `F = C*·x^{3/2}` with `C* = (4/3)·E*·√R*`, `E* = E/(2(1 − ν²))`,
//! `R* = r/2`; the stored energy `(2/5)·C*·x^{5/2}`; the mirror law of a plane at `x = 2δ_w`,
//! whose energy is half a pair's (the element alone moves); the tangent `(3/2)·C*·√x`; and the
//! head-on impact of reduced mass `m* = m/2` at speed V, `x_m = (5m*V²/(4C*))^{2/5}`, lasting
//! `2·HERTZ_TIME_FACTOR·x_m/V`.

use super::danylenko_mykulyak::HERTZ_TIME_FACTOR;
use crate::contact::law::ElasticImpact;

/// `C*` of two equal spheres (N/m^{3/2}).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hertz {
    /// `C* = (4/3)·E*·√R*`.
    pub constant: f64,
}

impl Hertz {
    /// Two spheres of radius `radius` (m), Young's modulus `youngs_modulus` (Pa) and Poisson's
    /// ratio `poisson_ratio`.
    pub fn of_spheres(youngs_modulus: f64, poisson_ratio: f64, radius: f64) -> Self {
        Hertz::of_contact(
            effective_modulus(youngs_modulus, poisson_ratio),
            0.5 * radius,
        )
    }

    /// A contact of effective modulus `E*` (Pa) and effective radius `R*` (m).
    pub fn of_contact(effective_modulus: f64, effective_radius: f64) -> Self {
        Hertz {
            constant: 4.0 / 3.0 * effective_modulus * effective_radius.sqrt(),
        }
    }

    /// The force (N) at the full overlap `x ≥ 0` (m).
    pub fn force(&self, overlap: f64) -> f64 {
        self.constant * overlap * overlap.sqrt()
    }

    /// The energy (J) stored at the full overlap `x ≥ 0`: `∫F dx`.
    pub fn energy(&self, overlap: f64) -> f64 {
        0.4 * self.force(overlap) * overlap
    }

    /// The mirror law's force (N) at wall approach `δ_w`, `+0` when apart.
    pub fn wall_force(&self, wall_approach: f64) -> f64 {
        if wall_approach > 0.0 {
            self.force(2.0 * wall_approach)
        } else {
            0.0
        }
    }

    /// The mirror law's energy (J) at wall approach `δ_w`: `∫F dδ_w`, half a pair's.
    pub fn wall_energy(&self, wall_approach: f64) -> f64 {
        if wall_approach > 0.0 {
            0.5 * self.energy(2.0 * wall_approach)
        } else {
            0.0
        }
    }

    /// The full overlap (m) at which the force is `force`.
    pub fn overlap_at(&self, force: f64) -> f64 {
        (force / self.constant).powf(2.0 / 3.0)
    }

    /// The tangent `dF/dδ = 2·dF/dx` (N/m, against the paper's approach) where the force is
    /// `force`.
    pub fn stiffness(&self, force: f64) -> f64 {
        2.0 * 1.5 * self.constant * self.overlap_at(force).sqrt()
    }

    /// The head-on elastic impact of two spheres of mass `mass` at `normal_speed`.
    pub fn impact(&self, mass: f64, normal_speed: f64) -> ElasticImpact {
        let max_overlap =
            (5.0 * 0.5 * mass * normal_speed * normal_speed / (4.0 * self.constant)).powf(0.4);
        ElasticImpact {
            max_approach: 0.5 * max_overlap,
            contact_time: 2.0 * HERTZ_TIME_FACTOR * max_overlap / normal_speed,
            peak_force: self.force(max_overlap),
        }
    }
}

/// `E* = E/(2(1 − ν²))` of two equal spheres (Pa).
pub fn effective_modulus(youngs_modulus: f64, poisson_ratio: f64) -> f64 {
    youngs_modulus / (2.0 * (1.0 - poisson_ratio * poisson_ratio))
}
