//! The engines at the edges of the parameter space: a plastic limit a thousand times below the
//! paper's, impacts at 100 and 1000 m/s, friction 10, and a million steps of an elastic gas
//! whose energy must not drift. Each either computes soundly or stops with a diagnosis.

mod common;

use common::{resolved, scene};

use std::sync::Arc;

use dem2d::engine::{build, Boundaries, Choice, Engine, Fault, Load, PistonDrive, Placement};
use dem2d::run::{run, StopReason};
use dem2d::studies::collide::{CollideError, Collider, Impact};

fn head_on(speed: f64) -> Impact {
    Impact {
        speed,
        angle_degrees: 0.0,
        spin: 0.0,
    }
}

#[test]
fn a_plastic_limit_of_a_megapascal_yields_every_loaded_pair_and_stops_at_the_overlap_limit() {
    let summary = run(
        &resolved("small", &["run.engine=\"reference\"", "contact.p_pl=1e6"]),
        &mut [],
    )
    .unwrap();
    assert!(summary.plastic_pair_fraction > 0.99, "{summary:?}");
    let StopReason::Fault(Fault::Overlap {
        approach_over_r,
        limit,
        ..
    }) = summary.stop_reason
    else {
        panic!("expected the overlap stop: {:?}", summary.stop_reason);
    };
    assert!(approach_over_r > limit && limit == 0.5);
    assert_eq!(summary.max_approach_over_r, approach_over_r);
    // Up to the stop the ledger balances as in any run.
    assert!(summary.max_energy_error < 1e-4, "{summary:?}");
}

#[test]
fn impacts_at_100_and_1000_m_s_are_computed_or_refused_with_a_diagnosis() {
    let steel = scene(&["material.youngs_modulus=2e11"]);
    let law = steel.contact_law();
    for speed in [100.0, 1000.0] {
        let report = Collider::new(&steel, head_on(speed))
            .unwrap()
            .collide(None)
            .unwrap();
        // Elastic: restitution and energy to the integrator's accuracy, δ_m in closed form.
        assert!((report.restitution - 1.0).abs() < 1e-8, "{report:?}");
        assert!(report.max_energy_error < 1e-6, "{report:?}");
        let expected = law.elastic_impact(steel.inertia().mass, speed).max_approach;
        assert!(
            (report.max_approach / expected - 1.0).abs() < 1e-4,
            "{report:?}"
        );
    }
    let plastic = scene(&["material.youngs_modulus=2e11", "contact.p_pl=1e9"]);
    let report = Collider::new(&plastic, head_on(100.0))
        .unwrap()
        .collide(None)
        .unwrap();
    assert!(report.yielded && report.restitution < 0.6, "{report:?}");
    assert!(report.energy_error.abs() < 1e-6, "{report:?}");
    // At 1000 m/s the plastic pair is pressed past half a radius: the run stops and says so.
    let stopped = Collider::new(&plastic, head_on(1000.0))
        .unwrap()
        .collide(None);
    assert!(
        matches!(stopped, Err(CollideError::Fault(Fault::Overlap { .. }))),
        "{stopped:?}"
    );
    // With the printed (ten times softer) modulus even the elastic law would cross the limit.
    let printed = Collider::new(&scene(&[]), head_on(1000.0));
    let Err(CollideError::Input(refused)) = printed else {
        panic!("expected a refusal");
    };
    assert!(refused.to_string().contains("--v0"), "{refused}");
}

#[test]
fn friction_ten_sticks_and_the_ledger_still_balances() {
    let sticky = run(
        &resolved(
            "small",
            &["run.engine=\"reference\"", "contact.friction=10"],
        ),
        &mut [],
    )
    .unwrap();
    let usual = run(&resolved("small", &["run.engine=\"reference\""]), &mut []).unwrap();
    assert!(sticky.stop_reason.completed(), "{sticky:?}");
    assert!(sticky.max_energy_error < 1e-4, "{sticky:?}");
    // Sticking contacts resist the piston: the massif deforms less.
    assert!(sticky.figures.max_strain < usual.figures.max_strain);
    assert!(sticky.ledger.friction > 0.0);
}

/// No drive: the piston is a free wall.
struct NoLoad;

impl Load for NoLoad {
    fn force(&self, _time: f64) -> f64 {
        0.0
    }
}

/// The relative energy error `(E − E_0)/E_0` every thousandth of one simulated second of an
/// elastic frictionless gas stepped at `dt`: twenty steel spheres in a 0.2 m box under a free
/// 1 kg piston, velocities up to 1 m/s, colliding hundreds of times with each other, the walls
/// and the piston (about 90 steps per contact at dt = 1 µs).
fn gas_energy_errors(dt: f64) -> Vec<f64> {
    let steel = scene(&[
        "material.youngs_modulus=2e11",
        "contact.friction=0",
        "contact.p_pl=inf",
    ]);
    let (law, inertia) = (steel.contact_law(), steel.inertia());
    let mut uniform = common::uniform(12345);
    let mut random = || uniform() * 2.0 - 1.0;
    let placements: Vec<Placement> = (0..20)
        .map(|k| Placement {
            position: [0.02 + 0.04 * (k % 5) as f64, 0.02 + 0.04 * (k / 5) as f64],
            velocity: [random(), random()],
            spin: 0.0,
        })
        .collect();
    let boundaries = Boundaries {
        width: 0.2,
        piston_y: 0.2,
        piston_mass: 1.0,
        piston_velocity: 0.0,
        drive: PistonDrive::Load(Arc::new(NoLoad)),
        gravity: None,
    };
    let mut engine: Box<dyn Engine> = build(
        Choice::Reference,
        law,
        inertia,
        steel.engine_settings(dt),
        &placements,
        Some(boundaries),
    )
    .unwrap();
    let initial = engine.core().ledger().total();
    let steps = (1.0 / dt).round() as u64;
    let mut errors = Vec::new();
    for step in 1..=steps {
        engine.step().unwrap();
        if step % (steps / 1000) == 0 {
            errors.push((engine.core().ledger().total() - initial) / initial);
        }
    }
    assert!(engine.core().pair_counts().0 > 50, "the gas collided");
    errors
}

#[test]
fn a_million_steps_of_an_elastic_frictionless_gas_keep_the_energy_without_drift() {
    let largest = |errors: &[f64]| errors.iter().fold(0.0f64, |m, e| m.max(e.abs()));
    let million = gas_energy_errors(1e-6);
    assert_eq!(million.len(), 1000);
    // Bounded: a leak of the law or the bookkeeping would grow with every collision.
    assert!(largest(&million) < 1e-4, "{:e}", largest(&million));
    // What error there is, is velocity Verlet's: halving the step cuts it at second order
    // (4×; 3× allows for the chaos that makes the two runs different collision sequences).
    let finer = gas_energy_errors(5e-7);
    let ratio = largest(&million) / largest(&finer);
    assert!(
        ratio > 3.0,
        "the error fell only {ratio:.2}× when dt was halved"
    );
}
