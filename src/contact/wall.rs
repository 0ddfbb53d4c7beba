//! An element against a wall or the piston: the mirror law (docs/model.md §5, the paper's elastic walls).
//!
//! A plane with inward unit normal `n_w` is touched as the element would touch its mirror image:
//! with `dist` the distance of the centre from the plane, the approach is `δ_w = r − dist`, the
//! force on the element is the law's elastic [`NormalLaw::wall_force`] along `n_w` (the paper's:
//! `C·δ_w^{3/2}`), always elastic (no plastic memory) whatever the law. The walls are
//! frictionless unless the scene gives them a friction coefficient; then the contact carries a
//! spring as in [`super::tangential`] with slip velocity `w_t = v·t_w − (r − δ_w)·ω`,
//! `t_w = (−n_y, n_x)` (walls and piston do not move along their tangent), and the torque on the
//! element is `−(r − δ_w)·F_s`.

use nalgebra::Vector2;

use super::law::NormalLaw;
use super::tangential::{slip_velocity, tangential_force, Tangential};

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

/// Evaluates one element–plane contact of an element of radius `radius` whose centre lies
/// `distance` from the plane along the inward normal `inward`, under `law` and, with
/// `FRICTION`, the spring `tangential`; `shear_force` is the spring carried from the last step.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn wall_contact_as<L: NormalLaw, const FRICTION: bool>(
    law: &L,
    radius: f64,
    tangential: &Tangential,
    inward: Vector2<f64>,
    distance: f64,
    shear_force: f64,
    slip: Option<WallSlip>,
) -> WallOutcome {
    let approach = radius - distance;
    let normal_force = law.wall_force(approach);
    let tangent = Vector2::new(-inward.y, inward.x);
    let (shear, dissipation) = match slip {
        Some(slip) if FRICTION && (normal_force > 0.0 || shear_force != 0.0) => {
            // The lever arm r − δ_w is the centre's distance from the plane.
            let w = slip_velocity(slip.velocity.dot(&tangent), slip.mid_distance, slip.spin);
            let response = tangential_force(
                tangential,
                tangential.wall_friction,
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
    use crate::contact::law::NormalLaw;
    use crate::contact::laws::danylenko_mykulyak::tests::paper_law;
    use crate::contact::laws::danylenko_mykulyak::Variant;

    fn frictionless() -> Tangential {
        Tangential {
            shear_stiffness: 2.7e6,
            friction: 0.1,
            wall_friction: 0.0,
        }
    }

    #[test]
    fn wall_force_is_minus_gradient_of_wall_energy() {
        let law = Variant::<true, true>(paper_law(1e9));
        let approach = 2e-5;
        let h = 1e-9;
        let slope = (law.wall_energy(approach + h) - law.wall_energy(approach - h)) / (2.0 * h);
        assert!((slope / law.wall_force(approach) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn pushes_along_the_inward_normal() {
        let law = Variant::<true, true>(paper_law(1e9));
        let inward = Vector2::new(0.0, -1.0);
        let out =
            wall_contact_as::<_, false>(&law, 0.01, &frictionless(), inward, 0.0099, 0.0, None);
        assert!(out.force.y < 0.0 && out.force.x == 0.0);
        let apart =
            wall_contact_as::<_, false>(&law, 0.01, &frictionless(), inward, 0.011, 0.0, None);
        assert_eq!(apart.normal_force, 0.0);
    }
}
