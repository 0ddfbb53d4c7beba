//! Property tests of the contact law over its whole input range (proptest).

use dem2d::contact::law::History;
use dem2d::contact::laws::danylenko_mykulyak::energy::plastic_dissipation;
use dem2d::contact::laws::danylenko_mykulyak::normal::{
    normal_force, residual_approach, NormalState,
};
use dem2d::contact::laws::danylenko_mykulyak::{evaluate, DanylenkoMykulyak, HertzConstant};
use dem2d::contact::pair::{Element, PairState};
use dem2d::contact::tangential::{tangential_force, Tangential};
use nalgebra::Vector2;
use proptest::prelude::*;

/// The paper's law and its springs, from soft to stiff, tiny to huge P_pl, and the elastic limit.
#[derive(Clone, Copy, Debug)]
struct Law {
    paper: DanylenkoMykulyak,
    springs: Tangential,
}

impl std::ops::Deref for Law {
    type Target = DanylenkoMykulyak;
    fn deref(&self) -> &DanylenkoMykulyak {
        &self.paper
    }
}

fn law() -> impl Strategy<Value = Law> {
    (
        1e6f64..1e13,
        -0.99f64..0.49,
        1e-4f64..1.0,
        prop_oneof![
            Just(f64::INFINITY),
            (6.0f64..12.0).prop_map(|e| 10f64.powf(e))
        ],
        1e3f64..1e9,
        0.0f64..1.0,
        any::<bool>(),
        any::<bool>(),
    )
        .prop_map(
            |(e, nu, radius, p_pl, shear, friction, textbook, memory)| Law {
                paper: DanylenkoMykulyak {
                    radius,
                    hertz: if textbook {
                        HertzConstant::Textbook
                    } else {
                        HertzConstant::Paper
                    }
                    .value(e, nu, radius),
                    plastic_limit: p_pl,
                    memory,
                },
                springs: Tangential {
                    shear_stiffness: shear,
                    friction,
                    wall_friction: 0.0,
                },
            },
        )
}

/// A state the law can reach: loaded once to δ_m (a fraction of r).
fn reached_state(law: &DanylenkoMykulyak, max_fraction: f64) -> NormalState {
    let max_approach = max_fraction * law.radius;
    normal_force(law, max_approach, NormalState::default()).state
}

proptest! {
    #[test]
    fn normal_force_is_finite_and_never_negative(
        law in law(),
        max_fraction in 0.0f64..0.5,
        fraction in -1.0f64..0.6,
    ) {
        let state = reached_state(&law, max_fraction);
        let response = normal_force(&law, fraction * law.radius, state);
        prop_assert!(response.force >= 0.0 && response.force.is_finite());
        prop_assert!(response.state.residual_approach >= 0.0);
        prop_assert!(response.state.residual_approach <= response.state.max_approach.max(0.0));
    }

    #[test]
    fn plastic_dissipation_is_non_negative_and_grows_with_max_approach(
        law in law(),
        a in 0.0f64..0.5,
        b in 0.0f64..0.5,
    ) {
        let (low, high) = (a.min(b) * law.radius, a.max(b) * law.radius);
        let (d_low, d_high) = (plastic_dissipation(&law, low), plastic_dissipation(&law, high));
        prop_assert!(d_low >= 0.0 && d_low.is_finite());
        prop_assert!(d_high >= d_low);
        if law.is_plastic() && high > law.yield_approach() {
            prop_assert!(residual_approach(&law, high) >= 0.0);
        }
    }

    #[test]
    fn friction_dissipates_unless_the_force_reverses_within_a_step(
        law in law(),
        previous_fraction in -1.0f64..1.0,
        normal in 0.0f64..1e6,
        slip in -100.0f64..100.0,
        dt in 1e-9f64..1e-4,
    ) {
        // A spring at most at its previous cap (here the current one) under any slip.
        let previous = previous_fraction * law.springs.friction * normal;
        let response = tangential_force(&law.springs, law.springs.friction, previous, normal, slip, dt);
        prop_assert!(response.force.abs() <= law.springs.friction * normal);
        prop_assert!(response.dissipation.is_finite());
        if response.force * previous >= 0.0 {
            let scale = (previous * previous + response.force * response.force)
                / law.springs.shear_stiffness;
            prop_assert!(response.dissipation >= -1e-12 * scale, "{response:?}");
        }
    }

    #[test]
    fn pair_evaluation_never_produces_nan(
        law in law(),
        separation in 0.01f64..2.5,
        direction in 0.0f64..std::f64::consts::TAU,
        velocity in prop::array::uniform4(-100.0f64..100.0),
        spins in prop::array::uniform2(-1e3f64..1e3),
        dt in prop_oneof![Just(None), (1e-9f64..1e-5).prop_map(Some)],
        previously_loaded in 0.0f64..0.4,
    ) {
        let offset = Vector2::new(direction.cos(), direction.sin()) * separation * law.radius;
        let i = Element {
            position: offset,
            velocity: Vector2::new(velocity[0], velocity[1]),
            angle: 0.3,
            spin: spins[0],
        };
        let j = Element {
            position: Vector2::zeros(),
            velocity: Vector2::new(velocity[2], velocity[3]),
            angle: -0.2,
            spin: spins[1],
        };
        let mut state = PairState {
            history: reached_state(&law, previously_loaded).values(),
            ..PairState::default()
        };
        // The centres are at least 0.01 r apart: the geometry is always defined.
        let out = evaluate(&law.paper, &law.springs, &i, &j, dt, &mut state, &mut None).unwrap();
        prop_assert!(out.force_on_i.x.is_finite() && out.force_on_i.y.is_finite());
        prop_assert!(out.torque.is_finite() && out.normal_force >= 0.0);
        prop_assert!(out.normal_dissipation >= 0.0 && out.friction_dissipation.is_finite());
        prop_assert!(state.shear_force.is_finite());
    }
}

/// A value for a scene key, as a user might type it: numbers of every size and sign, the
/// special floats, words, and TOML of the wrong kind.
fn typed_value() -> impl Strategy<Value = String> {
    prop_oneof![
        (-1e3f64..1e3).prop_map(|v| v.to_string()),
        prop::sample::select(vec![
            "0",
            "-0",
            "1e-300",
            "1e300",
            "-1e300",
            "inf",
            "-inf",
            "nan",
            "\"auto\"",
            "\"inf\"",
            "true",
            "\"\"",
            "[1, 2]",
            "{a = 1}",
            "\"sphere\"",
            "\"disc\"",
            "\"lattice\"",
            "\"loose\"",
            "\"file\"",
            "\"hook\"",
            "\"every_step\"",
            "\"fast\"",
            "3",
            "200",
            "0.5",
        ])
        .prop_map(String::from),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn no_scene_text_or_override_makes_the_program_panic(
        settings in prop::collection::vec(
            (prop::sample::select(vec![
                "material.youngs_modulus", "material.poisson_ratio", "material.density",
                "material.radius", "material.shape", "material.thickness", "contact.p_pl",
                "contact.hertz_constant", "contact.shear_stiffness", "contact.friction",
                "contact.memory", "walls.friction", "piston.f0", "piston.t_max", "piston.mass",
                "packing.kind", "packing.width", "packing.seed", "packing.fraction",
                "packing.jitter", "packing.height", "run.engine", "run.rapier_response",
                "run.rapier_pipeline", "run.accuracy", "run.dt", "run.t_end",
                "run.max_approach_over_r", "run.max_energy_error", "run.record_interval",
                "run.pressure_window", "record.pairs", "record.force_chains",
                "record.vtk_interval", "nonsense.key", "material",
            ]), typed_value()),
            0..6,
        ),
    ) {
        // Small scenes only, so that every accepted one resolves quickly.
        let mut overrides: Vec<String> = ["packing.count=40", "packing.width=0.2", "run.t_end=2e-5"]
            .map(String::from)
            .to_vec();
        overrides.extend(settings.iter().map(|(key, value)| format!("{key}={value}")));
        if let Ok(scene) = dem2d::scene::Scene::with_overrides(&overrides) {
            if scene.packing.count <= 40 && scene.packing.width <= 10.0 {
                if let Ok(resolved) = dem2d::scene::Resolved::in_memory(&scene) {
                    // And a short run of it, whatever it does, ends without a panic.
                    if resolved.total_steps() <= 3000 && resolved.scene.record.pairs
                        == dem2d::scene::PairSelection::default()
                    {
                        let _ = dem2d::run::run(&resolved, &mut []);
                    }
                }
            }
        }
    }
}
