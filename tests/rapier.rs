//! The Rapier engine against the reference: same physics, Rapier's traps avoided.

use std::path::Path;

use std::sync::Arc;

mod common;

use dem2d::engine::rapier::{Options, Pipeline, Rapier, Response};
use dem2d::engine::{build, Choice, Engine, Fault, Placement};
use dem2d::output::observers::run_folder;
use dem2d::run::interrupt::Cancel;
use dem2d::scene::{Resolved, Scene};
use dem2d::studies::collide::{Collider, Impact};
use dem2d::studies::compare::compare;

fn load(name: &str, settings: &[&str]) -> Scene {
    let settings: Vec<String> = settings.iter().map(|s| s.to_string()).collect();
    Scene::load(name, &settings).unwrap().0
}

fn prepared(settings: &[&str]) -> Resolved {
    Resolved::new(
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
    let mut short = prepared.clone();
    short.scene.run.t_end = 1000.5 * prepared.dt;
    let report = compare(&short, dir.path(), false, &Cancel::new()).unwrap();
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
        assert_same_reports(&reports[0], &reports[1]);
    }
}

/// Every field equal: numbers to 1e-9 relative (measured: 1e-15), the energy errors (already
/// relative, small differences of large energies) to 1e-12 absolute, everything else exactly.
fn assert_same_reports(a: &serde_json::Value, b: &serde_json::Value) {
    match (a, b) {
        (serde_json::Value::Array(a), serde_json::Value::Array(b)) => {
            assert_eq!(a.len(), b.len());
            a.iter().zip(b).for_each(|(a, b)| assert_same_reports(a, b));
        }
        (serde_json::Value::Object(a), serde_json::Value::Object(b)) => {
            assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
            for (key, x) in a {
                let y = &b[key];
                if key.ends_with("energy_error") {
                    let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
                    assert!((x - y).abs() < 1e-12, "{key}: {x} vs {y}");
                } else {
                    assert_same_reports(x, y);
                }
            }
        }
        (serde_json::Value::Number(x), serde_json::Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!((x - y).abs() <= 1e-9 * x.abs().max(y.abs()), "{x} vs {y}");
        }
        _ => assert_eq!(a, b),
    }
}

/// Rapier stepping the bodies itself, with the default response.
const EVERY_STEP: Options = Options {
    response: Response::Sensors,
    pipeline: Pipeline::EveryStep,
};

fn free_element(speed: f64, dt: f64) -> Box<dyn Engine> {
    let scene = Scene::default();
    let settings = scene.engine_settings(dt);
    let placement = Placement {
        position: [0.0, 0.0],
        velocity: [speed, 0.0],
        spin: 0.0,
    };
    build(
        Choice::Rapier(EVERY_STEP),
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
        Err(Fault::NotFinite { what, .. }) => assert!(what.starts_with("element 0"), "{what}"),
        other => panic!("expected a non-finite fault, got {:?}", other.err()),
    }
}

#[test]
fn the_pair_list_misses_no_contact() {
    // The fast scene in its box under a resting piston: after every step, every pair closer
    // than 2r and every element closer than r to a plane must be among Rapier's candidates.
    let (scene, placements, dt) = fast_loose_scene();
    let law = scene.contact_law();
    let centres: Vec<[f64; 2]> = placements.iter().map(|p| p.position).collect();
    let boundaries = dem2d::engine::Boundaries {
        width: scene.packing.width,
        piston_y: dem2d::scene::packing::top_of(
            &centres,
            dem2d::scene::packing::Radii::one(law.radius()),
        ),
        piston_mass: 1.0,
        piston_velocity: 0.0,
        drive: dem2d::engine::PistonDrive::Load(Arc::new(dem2d::run::drive::Drive {
            amplitude: 0.0,
            duration: scene.piston.t_max,
        })),
        gravity: None,
    };
    let width = boundaries.width;
    let settings = scene.engine_settings(dt);
    let mut engine = Rapier::new(
        law.clone(),
        scene.inertia(),
        settings,
        Options::default(),
        &placements,
        Some(boundaries),
    )
    .unwrap();
    let (mut checked_pairs, mut checked_walls) = (0, 0);
    for step in 0..40 {
        engine.step().unwrap();
        let core = engine.core();
        let (piston_y, _) = core.piston();
        for i in 0..core.len() {
            let [xi, yi] = core.position(i);
            for j in i + 1..core.len() {
                let [xj, yj] = core.position(j);
                if (xi - xj).hypot(yi - yj) < 2.0 * law.radius() {
                    assert!(
                        core.pair(i as u32, j as u32).is_some(),
                        "({i}, {j}) at step {step}"
                    );
                    checked_pairs += 1;
                }
            }
            let distances = [xi, width - xi, yi, piston_y - yi];
            for (wall, distance) in distances.iter().enumerate() {
                if *distance < law.radius() {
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
        checked_pairs > 100 && checked_walls > 20,
        "{checked_pairs} {checked_walls}"
    );
}

/// A loose, soft packing with every element moving at up to 1.4 m/s (spinning up to 10 rad/s)
/// and a step in which the fastest moves 0.35 of the prediction distance (the check allows 0.4).
fn fast_loose_scene() -> (Scene, Vec<Placement>, f64) {
    let scene = load(
        "small",
        &[
            "packing.kind=loose",
            "packing.fraction=0.3",
            "material.youngs_modulus=1e6",
        ],
    );
    let centres = dem2d::scene::packing::generate(&scene, Path::new("small.toml"))
        .unwrap()
        .centres;
    let mut uniform = common::uniform(7);
    let mut next = || uniform() * 2.0 - 1.0;
    let placements = centres
        .iter()
        .map(|&position| Placement {
            position,
            velocity: [next(), next()],
            spin: 10.0 * next(),
        })
        .collect();
    let dt = 0.35 * scene.engine_settings(1.0).margin / 2f64.sqrt();
    (scene, placements, dt)
}

#[test]
fn fast_elements_near_the_margin_limit_meet_the_same_contacts_in_both_engines() {
    // A candidate list that is incomplete or one step stale would change the forces, and the
    // engines, whose candidate lists are found independently, would part at once.
    let (scene, placements, dt) = fast_loose_scene();
    let responses = [Response::Hook, Response::SolverGroups, Response::Sensors];
    let pipelines = [Pipeline::Skin, Pipeline::EveryStep];
    let options = pipelines
        .into_iter()
        .flat_map(|pipeline| responses.map(|response| Options { response, pipeline }));
    let choices = std::iter::once(Choice::Reference).chain(options.map(Choice::Rapier));
    let mut engines: Vec<Box<dyn Engine>> = choices
        .map(|choice| {
            let settings = scene.engine_settings(dt);
            build(
                choice,
                scene.contact_law(),
                scene.inertia(),
                settings,
                &placements,
                None,
            )
            .unwrap()
        })
        .collect();
    let mut contacts = 0;
    for _ in 0..30 {
        for engine in engines.iter_mut() {
            engine.step().unwrap();
        }
        let reference = engines[0].core();
        contacts += reference.contacts().0;
        for rapier in &engines[1..] {
            for k in 0..reference.len() {
                let (a, b) = (reference.position(k), rapier.core().position(k));
                assert!((a[0] - b[0]).hypot(a[1] - b[1]) < 1e-12, "element {k}");
            }
        }
    }
    assert!(contacts > 100, "{contacts}");
}

#[test]
fn every_way_of_switching_the_response_off_gives_identical_runs() {
    let dir = tempfile::tempdir().unwrap();
    for pipeline in ["skin", "every_step"] {
        let mut files = Vec::new();
        for response in ["hook", "solver_groups", "sensors"] {
            let prepared = prepared(&[
                "run.t_end=1e-3",
                &format!("run.rapier_response={response}"),
                &format!("run.rapier_pipeline={pipeline}"),
            ]);
            let out = dir.path().join(format!("{pipeline}-{response}"));
            let summary = run_folder(&prepared, &out, false, &mut [], &Cancel::new()).unwrap();
            assert!(summary.stop_reason.completed());
            files.push(std::fs::read(out.join("timeseries.csv")).unwrap());
        }
        assert_eq!(files[0], files[1], "{pipeline}");
        assert_eq!(files[0], files[2], "{pipeline}");
    }
}

#[test]
fn the_skin_pipeline_writes_the_reference_engines_files_byte_for_byte() {
    // Our velocity Verlet on Rapier's candidates, kept within the margin: the reference's
    // candidates, forces and sums, so the whole time series is the same to the last bit, for
    // every variant of the law.
    let dir = tempfile::tempdir().unwrap();
    let variants: [&[&str]; 3] = [
        &[],
        &["contact.p_pl=inf", "contact.friction=0"],
        &["walls.friction=0.3", "contact.memory=false"],
    ];
    for (k, variant) in variants.iter().enumerate() {
        let mut files = Vec::new();
        for engine in ["reference", "rapier"] {
            let mut settings = vec!["run.t_end=1.5e-3"];
            settings.extend_from_slice(variant);
            let engine = format!("run.engine={engine}");
            settings.push(&engine);
            let out = dir.path().join(format!("{k}-{engine}"));
            let summary =
                run_folder(&prepared(&settings), &out, false, &mut [], &Cancel::new()).unwrap();
            assert!(summary.stop_reason.completed());
            files.push(std::fs::read(out.join("timeseries.csv")).unwrap());
        }
        assert!(files[0] == files[1], "{variant:?}");
    }
}

#[test]
fn rapiers_rotation_clamp_stops_the_every_step_pipeline_and_cannot_touch_the_skin() {
    // Rapier's solver turns a body by at most π/4 a step and would silently slow it.
    let spin = 1e9;
    let mut outcomes = Vec::new();
    for pipeline in ["every_step", "skin"] {
        let scene = Scene::with_overrides(&[
            "run.engine=rapier".into(),
            format!("run.rapier_pipeline={pipeline}"),
        ])
        .unwrap();
        let impact = Impact {
            speed: 1.0,
            angle_degrees: 0.0,
            spin,
        };
        outcomes.push(Collider::new(&scene, impact).unwrap().collide(None));
    }
    assert!(
        matches!(
            outcomes[0],
            Err(dem2d::studies::collide::CollideError::Fault(
                Fault::Rotation { .. }
            ))
        ),
        "{:?}",
        outcomes[0]
    );
    let skin = outcomes[1].as_ref().unwrap();
    for after in skin.spin_after {
        assert!((after / spin - 1.0).abs() < 1e-3, "{after}");
    }
}

#[test]
fn a_long_run_writes_the_same_files_on_both_engines() {
    // By t = 0.27 s the piston has flown off and elements follow it up, far above the packing;
    // the planes must still hold them, on Rapier as in the reference (issue 23). Every file but
    // the plots' titles and the summary's timings is the same to the byte.
    let dir = tempfile::tempdir().unwrap();
    let mut outputs = Vec::new();
    for engine in ["reference", "rapier"] {
        let out = dir.path().join(engine);
        let engine = format!("run.engine={engine}");
        let prepared = prepared(&["run.t_end=0.5", &engine]);
        let summary = run_folder(&prepared, &out, false, &mut [], &Cancel::new()).unwrap();
        assert!(summary.stop_reason.completed(), "{engine}");
        let timeseries = std::fs::read(out.join("timeseries.csv")).unwrap();
        outputs.push((timeseries, summary.max_energy_error, summary.total));
    }
    assert!(outputs[0] == outputs[1]);
}
