//! The Rapier engine against the reference: same physics, Rapier's traps avoided.

use std::path::Path;

use dem2d::engine::rapier::Rapier;
use dem2d::engine::{build, Engine, EngineKind, Fault, Placement};
use dem2d::harness::collide::{Collider, Impact};
use dem2d::harness::compare::compare;
use dem2d::harness::run::{prepare, run, Prepared};
use dem2d::scene::Scene;

fn load(name: &str, settings: &[&str]) -> Scene {
    let settings: Vec<String> = settings.iter().map(|s| s.to_string()).collect();
    Scene::load(name, &settings).unwrap().0
}

fn prepared(settings: &[&str]) -> Prepared {
    prepare(
        &load("small", settings),
        Path::new("experiments/small.toml"),
    )
    .unwrap()
}

#[test]
fn both_engines_agree_to_round_off_over_the_first_steps() {
    let dir = tempfile::tempdir().unwrap();
    let prepared = prepared(&[]);
    // Until t = 1000 dt: a coupling bug (a missed half kick, a force one step late, Rapier's
    // response left on) shows as differences of 1e-9 m and more within 10 steps.
    let dt = prepared.scene.run.dt.or(f64::NAN);
    let mut short = Prepared {
        scene: prepared.scene.clone(),
        centres: prepared.centres.clone(),
        origin: prepared.origin.clone(),
    };
    short.scene.run.t_end = 1000.5 * dt;
    let report = compare(&short, dir.path(), false).unwrap();
    assert!(report.completed());
    assert_eq!(report.positions.len(), 3);
    // Measured: 0, 0 and 2.8e-16 m after 10, 100 and 1000 steps.
    for p in &report.positions {
        assert!(p.max_difference <= 1e-14, "{p:?}");
    }
    assert!(report.pressure_curve < 1e-9, "{}", report.pressure_curve);
    for (name, difference) in &report.energies {
        assert!(*difference < 1e-9, "{name}: {difference}");
    }
    assert!(dir.path().join("compare.json").exists());
}

#[test]
fn collide_gives_the_same_results_through_both_engines() {
    let impacts = [(5.0, 0.0, 0.0), (10.0, 30.0, 5.0), (2.0, 60.0, -40.0)];
    for (speed, angle_degrees, spin) in impacts {
        let impact = Impact {
            speed,
            angle_degrees,
            spin,
        };
        let mut reports = Vec::new();
        for engine in ["reference", "rapier"] {
            let scene = Scene::with_overrides(&[
                "material.youngs_modulus=2e11".into(),
                "contact.p_pl=1e9".into(),
                format!("run.engine={engine}"),
            ])
            .unwrap();
            let mut collider = Collider::new(&scene, impact).unwrap();
            let first = collider.collide(None).unwrap();
            let second = collider.collide(None).unwrap();
            reports.push(serde_json::to_value([first, second]).unwrap());
        }
        for (a, b) in reports[0]
            .as_array()
            .unwrap()
            .iter()
            .zip(reports[1].as_array().unwrap())
        {
            for (key, x) in a.as_object().unwrap() {
                let y = &b[key];
                match (x.as_f64(), y.as_f64()) {
                    (Some(x), Some(y)) => {
                        let scale = x.abs().max(y.abs()).max(1e-300);
                        // Measured: 1e-15 relative; energies near zero at 1e-12 of their scale.
                        assert!(
                            (x - y).abs() / scale < 1e-9 || (x - y).abs() < 1e-12,
                            "{key}: {x} vs {y}"
                        );
                    }
                    _ => assert_eq!(x.is_array(), y.is_array(), "{key}"),
                }
            }
        }
    }
}

fn free_element(speed: f64, dt: f64) -> Box<dyn Engine> {
    let scene = Scene::default();
    let settings = scene.engine_settings(dt);
    let placement = Placement {
        position: [0.0, 0.0],
        velocity: [speed, 0.0],
        spin: 0.0,
    };
    build(
        EngineKind::Rapier,
        scene.contact_law(),
        scene.inertia(),
        settings,
        &[placement],
        None,
    )
    .unwrap()
}

#[test]
fn an_element_faster_than_rapiers_default_cap_is_not_clamped() {
    // Rapier's default caps speeds at 400·length_unit m/s, 4 m/s with length_unit = r.
    let (speed, dt) = (50.0, 1e-7);
    let mut engine = free_element(speed, dt);
    for _ in 0..100 {
        engine.step().unwrap();
    }
    let core = engine.core();
    assert_eq!(core.velocity(0), [speed, 0.0]);
    assert!((core.position(0)[0] / (speed * 100.0 * dt) - 1.0).abs() < 1e-12);
}

#[test]
fn a_step_beyond_the_prediction_margin_is_refused() {
    // 1000 m/s × 1 µs = 1 mm per step: 2 × 1.25 × 1 mm exceeds the 2 mm prediction distance.
    let mut engine = free_element(1000.0, 1e-6);
    assert!(matches!(engine.step(), Err(Fault::Margin { .. })));
}

#[test]
fn a_nan_velocity_stops_the_rapier_engine() {
    // Rapier quarantines such a body silently; the engine checks the quarantine and its own state.
    let mut engine = free_element(f64::NAN, 1e-7);
    match engine.step() {
        Err(Fault::NotFinite { element, .. }) => assert_eq!(element, 0),
        other => panic!("expected a non-finite fault, got {:?}", other.err()),
    }
}

#[test]
fn the_pair_list_misses_no_contact() {
    let prepared = prepared(&[]);
    let scene = &prepared.scene;
    let law = scene.contact_law();
    let placements: Vec<Placement> = prepared
        .centres
        .iter()
        .map(|&position| Placement {
            position,
            velocity: [0.0; 2],
            spin: 0.0,
        })
        .collect();
    let boundaries = dem2d::engine::Boundaries {
        width: scene.packing.width,
        piston_y: dem2d::scene::packing::top_of(&prepared.centres) + law.radius,
        piston_mass: scene.piston.mass.or(f64::NAN),
        drive: dem2d::harness::piston::Drive {
            amplitude: scene.piston.f0,
            duration: scene.piston.t_max,
        },
    };
    let settings = scene.engine_settings(scene.run.dt.or(f64::NAN));
    let mut engine = Rapier::new(
        law,
        scene.inertia(),
        settings,
        &placements,
        Some(boundaries),
    )
    .unwrap();
    let (mut checked_pairs, mut checked_walls) = (0, 0);
    for step in 0..4000 {
        engine.step().unwrap();
        if step % 50 != 0 {
            continue;
        }
        let core = engine.core();
        for i in 0..core.len() {
            let [xi, yi] = core.position(i);
            for j in i + 1..core.len() {
                let [xj, yj] = core.position(j);
                if (xi - xj).hypot(yi - yj) < 2.0 * law.radius {
                    assert!(
                        core.pair(i as u32, j as u32).is_some(),
                        "({i}, {j}) at step {step}"
                    );
                    checked_pairs += 1;
                }
            }
            let (piston_y, _) = core.piston();
            let distances = [xi, boundaries.width - xi, yi, piston_y - yi];
            for (wall, distance) in distances.iter().enumerate() {
                if *distance < law.radius {
                    let listed = engine
                        .wall_candidates()
                        .binary_search(&(i as u32, wall as u8));
                    assert!(listed.is_ok(), "element {i}, wall {wall} at step {step}");
                    checked_walls += 1;
                }
            }
        }
    }
    assert!(
        checked_pairs > 10_000 && checked_walls > 1000,
        "{checked_pairs} {checked_walls}"
    );
}

#[test]
fn hook_and_solver_groups_give_identical_runs() {
    let dir = tempfile::tempdir().unwrap();
    let mut files = Vec::new();
    for response in ["hook", "solver_groups"] {
        let prepared = prepared(&["run.t_end=1e-3", &format!("run.rapier_response={response}")]);
        let out = dir.path().join(response);
        let summary = run(&prepared, &out, false).unwrap();
        assert!(summary.completed());
        files.push(std::fs::read(out.join("timeseries.csv")).unwrap());
    }
    assert_eq!(files[0], files[1]);
}
