//! An element against a wall or the piston: the mirror law (docs/model.md §5, the paper's elastic walls).
//!
//! A plane with inward unit normal `n_w` is touched as the element would touch its mirror image:
//! with `dist` the distance of the centre from the plane, the approach is `δ_w = r − dist`, the
//! force on the element `F = C·δ_w^{3/2}·n_w`, always elastic (no plastic memory). The walls are
//! frictionless unless the scene gives them a friction coefficient; then the contact carries a
//! spring as in [`super::tangential`] with slip velocity `w_t = v·t_w − (r − δ_w)·ω`,
//! `t_w = (−n_y, n_x)` (walls and piston do not move along their tangent), and the torque on the
//! element is `−(r − δ_w)·F_s`.

use nalgebra::Vector2;

use super::normal::hertz_force;
use super::tangential::{slip_velocity, tangential_force};
use super::ContactLaw;

/// The element's side of one element–plane contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallOutcome {
    /// Force on the element (N); the plane receives its opposite.
    pub force: Vector2<f64>,
    /// Torque on the element (N·m).
    pub torque: f64,
    /// Normal force magnitude (N).
    pub normal_force: f64,
    /// Tangential spring force after the step (N), along `t_w`.
    pub shear_force: f64,
    /// Friction dissipation of the step (J).
    pub friction_dissipation: f64,
}

/// The motion of the element over the step, needed only when the wall has friction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallSlip {
    /// Half-step velocity of the element (m/s).
    pub velocity: Vector2<f64>,
    /// Half-step angular velocity (rad/s).
    pub spin: f64,
    /// Distance of the centre from the plane at mid-step (m).
    pub mid_distance: f64,
    /// Time step (s).
    pub dt: f64,
}

/// Normal force of the mirror law at wall approach `δ_w` (m): `C δ_w^{3/2}`, 0 if apart.
pub fn wall_normal_force(law: &ContactLaw, wall_approach: f64) -> f64 {
    if wall_approach > 0.0 {
        hertz_force(law, wall_approach)
    } else {
        0.0
    }
}

/// Evaluates one element–plane contact whose centre lies `distance` from the plane along the
/// inward normal `inward`; `shear_force` is the spring carried from the last step.
pub fn wall_contact(
    law: &ContactLaw,
    inward: Vector2<f64>,
    distance: f64,
    shear_force: f64,
    slip: Option<WallSlip>,
) -> WallOutcome {
    if law.has_wall_friction() {
        wall_contact_as::<true>(law, inward, distance, shear_force, slip)
    } else {
        wall_contact_as::<false>(law, inward, distance, shear_force, slip)
    }
}

/// [`wall_contact`] compiled with or without wall friction (`FRICTION`).
#[inline(always)]
pub fn wall_contact_as<const FRICTION: bool>(
    law: &ContactLaw,
    inward: Vector2<f64>,
    distance: f64,
    shear_force: f64,
    slip: Option<WallSlip>,
) -> WallOutcome {
    let approach = law.radius - distance;
    let normal_force = wall_normal_force(law, approach);
    let tangent = Vector2::new(-inward.y, inward.x);
    let (shear, dissipation) = match slip {
        Some(slip) if FRICTION && (normal_force > 0.0 || shear_force != 0.0) => {
            // The lever arm r − δ_w is the centre's distance from the plane.
            let w = slip_velocity(slip.velocity.dot(&tangent), slip.mid_distance, slip.spin);
            let response = tangential_force(
                law,
                law.wall_friction,
                shear_force,
                normal_force,
                w,
                slip.dt,
            );
            (response.force, response.dissipation)
        }
        _ => (shear_force, 0.0),
    };
    WallOutcome {
        force: inward * normal_force + tangent * shear,
        torque: -distance * shear,
        normal_force,
        shear_force: shear,
        friction_dissipation: dissipation,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::energy::wall_energy;
    use crate::contact::tests::paper_law;

    #[test]
    fn wall_force_is_minus_gradient_of_wall_energy() {
        let law = paper_law(1e9);
        let approach = 2e-5;
        let h = 1e-9;
        let slope = (wall_energy(&law, approach + h) - wall_energy(&law, approach - h)) / (2.0 * h);
        assert!((slope / wall_normal_force(&law, approach) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn pushes_along_the_inward_normal() {
        let law = paper_law(1e9);
        let inward = Vector2::new(0.0, -1.0);
        let out = wall_contact(&law, inward, 0.0099, 0.0, None);
        assert!(out.force.y < 0.0 && out.force.x == 0.0);
        let apart = wall_contact(&law, inward, 0.011, 0.0, None);
        assert_eq!(apart.normal_force, 0.0);
    }
}
