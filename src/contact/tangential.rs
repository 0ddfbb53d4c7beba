//! Tangential force: an incremental spring capped by Coulomb friction, eqs. (7)–(9).
//!
//! Slip velocity of i relative to j at the contact point, along `t = (−n_y, n_x)` (eq. 9, our
//! reading, note B): `w_t = (v_i − v_j)·t − (r − δ)(ω_i + ω_j)`. The printed (9) has
//! `ω_i × ω_j`, identically zero in 2D; the lever arm of each element is `r − δ`.
//!
//! Each contact carries a scalar `F_s`, the force on i along `t`, zero at first touch. Per step
//! the trial force is `F* = F_s − C_s·w_t·dt` (eq. 7 integrated over the step). If
//! `|F*| ≤ C_k·F_n` the contact sticks and `F_s = F*`; otherwise it slides and
//! `F_s = sign(F*)·C_k·F_n` (eq. 8; our reading: friction opposes slip, so the cap keeps the
//! sign of the trial force — the printed (8) points along the slip, opposite to (7)).
//! The torque on each of i and j is `τ = −(r − δ)·F_s`, so the pair receives power `F_s·w_t`.

use super::energy::friction_dissipation;
use super::ContactLaw;

/// Slip velocity `w_t` (m/s): `relative_velocity·t − lever_arm·spin_sum` (eq. 9, note B).
///
/// For a wall contact pass the element's own velocity and spin (the walls do not move along
/// their tangent).
pub fn slip_velocity(relative_tangential_velocity: f64, lever_arm: f64, spin_sum: f64) -> f64 {
    relative_tangential_velocity - lever_arm * spin_sum
}

/// The tangential force after one step and what the step dissipated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TangentialResponse {
    /// `F_s` (N), the force on i along `t`.
    pub force: f64,
    /// True when the Coulomb cap clipped the trial force (eq. 8).
    pub sliding: bool,
    /// Friction dissipation of the step (J), see [`friction_dissipation`].
    pub dissipation: f64,
}

/// Advances the spring from `previous` under slip velocity `w_t` over `dt`, capped at
/// `friction·normal_force` (eqs. 7–8).
pub fn tangential_force(
    law: &ContactLaw,
    friction: f64,
    previous: f64,
    normal_force: f64,
    slip_velocity: f64,
    dt: f64,
) -> TangentialResponse {
    let trial = previous - law.shear_stiffness * slip_velocity * dt;
    let cap = friction * normal_force;
    let (force, sliding) = if trial.abs() <= cap {
        (trial, false)
    } else {
        (cap.copysign(trial), true)
    };
    TangentialResponse {
        force,
        sliding,
        dissipation: friction_dissipation(law, previous, force, slip_velocity, dt),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::tests::paper_law;

    #[test]
    fn sticks_below_the_cap_and_slides_above() {
        let law = paper_law(1e9);
        let stick = tangential_force(&law, 0.1, 0.0, 100.0, 1.0, 1e-6);
        assert!(!stick.sliding);
        assert!((stick.force + 2.7).abs() < 1e-12);
        assert_eq!(stick.dissipation.abs(), 0.0);
        let slide = tangential_force(&law, 0.1, 0.0, 10.0, 10.0, 1e-6);
        assert!(slide.sliding);
        assert_eq!(slide.force, -1.0);
        assert!(slide.dissipation > 0.0);
    }

    #[test]
    fn frictionless_contact_releases_its_spring() {
        let law = paper_law(1e9);
        let released = tangential_force(&law, 0.1, 2.0, 0.0, 0.0, 1e-6);
        assert_eq!(released.force, 0.0);
        let stored = 4.0 / (2.0 * law.shear_stiffness);
        assert!((released.dissipation / stored - 1.0).abs() < 1e-12);
    }

    #[test]
    fn rigid_corotation_has_no_slip() {
        // Two elements in contact turning rigidly at Ω about their midpoint: the relative velocity
        // is Ω·d along t and both spins are Ω, so w_t = Ω(d − 2(r − δ)) = 0 because d = 2(r − δ).
        let (radius, approach, omega) = (0.01, 3e-5, 17.0);
        let distance = 2.0 * (radius - approach);
        let w = slip_velocity(omega * distance, radius - approach, 2.0 * omega);
        assert!(w.abs() < 1e-15, "{w}");
    }
}
