//! A pair turning rigidly as one body has no slip (eq. 9 with lever arm r − δ): its spring must
//! stay unloaded, through the engine's half-step velocities and mid-step geometry.

use dem2d::contact::laws::danylenko_mykulyak::evaluate;
use dem2d::contact::pair::{Element, PairState};
use dem2d::scene::Scene;
use nalgebra::Vector2;

#[test]
fn rigidly_corotating_pair_feels_no_tangential_force() {
    let scene = Scene::default();
    let (law, springs) = (scene.contact.paper_law(&scene.material), scene.tangential());
    let (omega, dt) = (300.0, 1e-7);
    let distance = 2.0 * (law.radius - 2e-5);
    // Element i at angle Ωt on a circle of radius d/2 about the origin, j opposite.
    let at = |time: f64, sign: f64| {
        Vector2::new((omega * time).cos(), (omega * time).sin()) * (sign * 0.5 * distance)
    };
    let (mut state, mut pose) = (PairState::default(), None);
    let mut cap = 0.0;
    for step in 1..=2000 {
        let (before, after) = ((step - 1) as f64 * dt, step as f64 * dt);
        let element = |sign: f64| Element {
            position: at(after, sign),
            // The half-step velocity of Verlet is the chord velocity.
            velocity: (at(after, sign) - at(before, sign)) / dt,
            angle: omega * after,
            spin: omega,
        };
        let out = evaluate(
            &law,
            &springs,
            &element(1.0),
            &element(-1.0),
            Some(dt),
            &mut state,
            &mut pose,
        )
        .unwrap();
        cap = springs.friction * out.normal_force;
    }
    // Without the rotation term the spring would load by C_s·Ωd·dt ≈ 1.6e-3 N per step. What is
    // left is the discrete slip of Verlet's chord: relative velocity Ωd·sin φ/φ against the
    // mid-step lever arm (d/2)·cos φ, φ = Ωdt/2, so w = Ωd(sin φ/φ − cos φ) ≈ Ωd·φ²/3.
    let phi = 0.5 * omega * dt;
    let residual_slip = omega * distance * phi * phi / 3.0;
    let expected = -2000.0 * springs.shear_stiffness * residual_slip * dt;
    assert!(cap > 1.0 && expected.abs() < 1e-7 * cap);
    let ratio = state.shear_force / expected;
    // Measured: 1e-6 apart; round-off of the chord differences sets the bound.
    assert!(
        (ratio - 1.0).abs() < 1e-4,
        "{} vs {expected}",
        state.shear_force
    );
}
