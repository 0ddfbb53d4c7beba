//! The time step (docs/model.md §6): the stability estimate of velocity Verlet for a scene, and the automatic step.
//!
//! Velocity Verlet is stable for `ω_max·dt < 2`. A contact whose force is `F` has normal
//! stiffness `κ = dF_n/dδ̃ = (3/4)·C·√δ` with `δ = (F/C)^{2/3}` (eq. 2 in the full overlap δ̃ = 2δ);
//! on the relative coordinate (reduced mass m/2) that is `ω² = 2κ/m`. An element pressed by `z`
//! such contacts has, by Gershgorin's bound, `ω² ≤ 2zκ/m`. The tangential spring acts on the
//! slip with effective mass `1/(2(1/m + r²/I))`, `ω_t² = 2zC_s(1/m + r²/I)`. We take `z = 6`
//! (hexagonal coordination) and, as an upper bound of any contact force, the whole piston force
//! `f_0` on one contact (walls alike: the mirror law gives the same ω). The piston of mass M
//! rests on about `n = W/2r` elements sharing its load: `ω_p² = n·κ_w(f_0/n)/M` with the
//! mirror-law stiffness `κ_w = dF/dδ_w = (3/2)C√δ_w`. The estimate is `dt_crit = 2/max(ω, ω_t,
//! ω_p)`; the automatic step is `dt_crit/20` (ω·dt ≤ 0.1), and not more than a hundredth of the
//! run.

use super::Inertia;
use crate::contact::normal::hertz_stiffness;
use crate::contact::ContactLaw;

/// Coordination number of the bound.
const NEIGHBOURS: f64 = 6.0;

/// `2/ω_max` (s) for contacts carrying up to `max_force` (N).
pub fn stability_limit(law: &ContactLaw, inertia: &Inertia, max_force: f64) -> f64 {
    // Against the centre distance (the full overlap 2δ).
    let stiffness = 0.5 * hertz_stiffness(law, max_force);
    let normal = 2.0 * NEIGHBOURS * stiffness / inertia.mass;
    let tangential = if law.has_friction() || law.has_wall_friction() {
        let radius = law.radius;
        2.0 * NEIGHBOURS
            * law.shear_stiffness
            * (1.0 / inertia.mass + radius * radius / inertia.moment)
    } else {
        0.0
    };
    2.0 / normal.max(tangential).sqrt()
}

/// The automatic step (s) under the stability estimate `limit`: `limit/20`, at most
/// `duration/100`.
pub fn automatic(limit: f64, duration: f64) -> f64 {
    (0.05 * limit).min(0.01 * duration)
}

/// The piston as the stability estimate sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Piston {
    /// Mass M (kg).
    pub mass: f64,
    /// Elements sharing its load, `W/2r`.
    pub contacts: f64,
}

impl Piston {
    /// `2/ω_p` (s) for the piston carrying `load` (N) on its contacts.
    pub fn stability_limit(&self, law: &ContactLaw, load: f64) -> f64 {
        let stiffness = hertz_stiffness(law, load / self.contacts);
        2.0 / (self.contacts * stiffness / self.mass).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;

    #[test]
    fn a_single_hertz_contact_at_the_load_is_below_the_limit() {
        // One element between two walls under f0: ω² = 2κ_w/m with κ_w = (3/2)C√δ_w, well
        // inside the bound for six neighbours.
        let scene = Scene::default();
        let (law, inertia) = (scene.contact_law(), scene.inertia());
        let omega = (2.0 * hertz_stiffness(&law, scene.piston.f0) / inertia.mass).sqrt();
        assert!(stability_limit(&law, &inertia, scene.piston.f0) < 2.0 / omega);
    }
}
