//! Polydisperse media (docs/model.md §16): a binary collision of unequal spheres against the
//! closed form of Hertz's law with the effective radius and the reduced mass; a polydisperse
//! `small` on both engines and on several threads, to the bit; its energy balance, of second
//! order in the step; the deposition of several radii; and the inputs refused.

mod common;

use std::sync::Arc;

use common::{assert_bad_input, completed, load, summary_without};
use dem2d::contact::laws::danylenko_mykulyak::HERTZ_TIME_FACTOR;
use dem2d::engine::reference::Reference;
use dem2d::engine::{Engine, Law, Placement, Sizes};
use dem2d::scene::packing::{bulk_fraction, check, generate};
use dem2d::scene::Scene;
use dem2d::studies::statistics::slope;

/// The elements of a uniform size distribution in `small`.
const POLY: &str = "packing.radius_distribution.uniform=[0.008,0.012]";

#[test]
fn a_head_on_collision_of_unequal_spheres_follows_hertz_with_the_effective_radius() {
    // The textbook constant is Hertz's F = (4/3)E*√R*·x^{3/2}; elastic and frictionless.
    let scene = load(
        "small",
        &[
            "contact.hertz_constant=\"textbook\"",
            "contact.p_pl=inf",
            "contact.friction=0",
        ],
    );
    let m = &scene.material;
    let radii = [0.01, 0.025];
    let [a, b] = radii.map(|r| scene.inertia_of(r));
    let sizes = Arc::new(Sizes {
        radius: radii.to_vec(),
        mass: vec![a.mass, b.mass],
        moment: vec![a.moment, b.moment],
    });
    let law = Law::builtin(
        scene.normal_law(),
        m.radius,
        scene.tangential(),
        Some(sizes),
    );
    // Closing at V = 2 m/s with no net momentum.
    let speed = 2.0;
    let total = a.mass + b.mass;
    let (effective_radius, reduced_mass) = (
        radii[0] * radii[1] / (radii[0] + radii[1]),
        a.mass * b.mass / total,
    );
    let modulus = m.youngs_modulus / (2.0 * (1.0 - m.poisson_ratio * m.poisson_ratio));
    let constant = 4.0 / 3.0 * modulus * effective_radius.sqrt();
    let max_overlap = (5.0 * reduced_mass * speed * speed / (4.0 * constant)).powf(0.4);
    let contact_time = 2.0 * HERTZ_TIME_FACTOR * max_overlap / speed;
    let dt = contact_time / 4000.0;
    let gap = 1e-6;
    let placements = [
        Placement {
            position: [0.0, 0.0],
            velocity: [speed * b.mass / total, 0.0],
            spin: 0.0,
        },
        Placement {
            position: [radii[0] + radii[1] + gap, 0.0],
            velocity: [-speed * a.mass / total, 0.0],
            spin: 0.0,
        },
    ];
    let mut engine = Reference::new(law, a, scene.engine_settings(dt), &placements, None).unwrap();
    let (mut first, mut last, mut deepest) = (None, 0.0, 0.0f64);
    for step in 0..20_000u32 {
        engine.step().unwrap();
        let core = engine.core();
        let pressing = core.pair(0, 1).is_some_and(|p| p.normal_force > 0.0);
        if pressing {
            first.get_or_insert(step);
            last = f64::from(step);
            deepest = deepest.max(core.pair(0, 1).unwrap().approach);
        } else if first.is_some() {
            break;
        }
    }
    let steps = last - f64::from(first.expect("they met")) + 1.0;
    // The paper's approach is the half overlap.
    assert!(
        (2.0 * deepest / max_overlap - 1.0).abs() < 1e-6,
        "{deepest}"
    );
    assert!((steps * dt / contact_time - 1.0).abs() < 1e-3, "{steps}");
    // Elastic: the relative speed is returned, and the momentum kept.
    let core = engine.core();
    let (va, vb) = (core.velocity(0)[0], core.velocity(1)[0]);
    assert!(((va - vb) / speed + 1.0).abs() < 1e-6, "{va} {vb}");
    assert!((a.mass * va + b.mass * vb).abs() < 1e-12 * total * speed);
}

/// `timeseries.csv` and `summary.json` (without what measures the machine, and what names
/// the engine) of `small` with `settings`, run into `out`.
fn run(settings: &[&str], out: &std::path::Path) -> (Vec<u8>, serde_json::Value) {
    completed("small", settings, out);
    let summary = summary_without(out, &["engine", "scene_hash", "neighbour_rebuilds"]);
    (std::fs::read(out.join("timeseries.csv")).unwrap(), summary)
}

#[test]
fn a_polydisperse_small_runs_to_the_bit_on_both_engines_and_any_threads() {
    let dir = tempfile::tempdir().unwrap();
    // 2400 elements make enough candidate pairs for two threads.
    let common = [
        POLY,
        "walls.friction=0.2",
        "run.t_end=1e-3",
        "packing.count=2400",
        "packing.width=0.8",
    ];
    let cases: [&[&str]; 3] = [
        &["run.engine=\"reference\"", "run.threads=1"],
        &["run.engine=\"rapier\"", "run.threads=1"],
        &["run.engine=\"reference\"", "run.threads=2"],
    ];
    let runs: Vec<_> = cases
        .iter()
        .enumerate()
        .map(|(k, case)| {
            let mut keys = common.to_vec();
            keys.extend_from_slice(case);
            run(&keys, &dir.path().join(k.to_string()))
        })
        .collect();
    for (case, other) in cases.iter().zip(&runs).skip(1) {
        assert!(runs[0].0 == other.0, "{case:?}: timeseries.csv differs");
        assert_eq!(runs[0].1, other.1, "{case:?}");
    }
    let packing = &runs[0].1["packing"];
    assert!(packing["radius_min"].as_f64().unwrap() >= 0.008);
    assert!(packing["radius_max"].as_f64().unwrap() <= 0.012);
    // The comparison takes the plastic branch and its memory through.
    let plastic = runs[0].1["plastic_pairs"].as_u64().unwrap();
    assert!(plastic > 0, "{plastic}");
}

#[test]
fn the_polydisperse_energy_balance_is_of_second_order() {
    let dir = tempfile::tempdir().unwrap();
    let steps: [f64; 3] = [8e-7, 4e-7, 2e-7];
    let errors: Vec<f64> = steps
        .iter()
        .map(|dt| {
            let step = format!("run.dt={dt:e}");
            let keys = [POLY, "run.engine=\"reference\"", "run.t_end=1.5e-3", &step];
            let (_, summary) = run(&keys, &dir.path().join(format!("{dt:e}")));
            summary["max_energy_error"].as_f64().unwrap()
        })
        .collect();
    let points: Vec<(f64, f64)> = steps
        .iter()
        .zip(&errors)
        .map(|(dt, error): (&f64, &f64)| (dt.ln(), error.ln()))
        .collect();
    let order = slope(&points).unwrap();
    assert!((1.8..2.3).contains(&order), "{errors:?}: order {order}");
}

#[test]
fn the_deposition_of_several_radii_is_inside_the_box_apart_and_without_crystals() {
    let scene = common::scene(&[POLY, "packing.count=3000", "packing.width=0.8"]);
    let packed = generate(&scene, std::path::Path::new("test.toml")).unwrap();
    assert_eq!(packed.radii.len(), 3000);
    assert!(packed.radii.iter().all(|r| (0.008..=0.012).contains(r)));
    let radii = dem2d::scene::packing::Radii {
        radius: scene.material.radius,
        radii: &packed.radii,
    };
    check(&packed.centres, 0.8, radii, |k| k.to_string()).unwrap();
    // Below the deposition of one size (0.82), as the radii frustrate the hexagonal order.
    let fraction = bulk_fraction(&packed.centres, radii, 0.8);
    assert!((0.78..0.815).contains(&fraction), "{fraction}");
    // Seeded: the same radii and centres again.
    let again = generate(&scene, std::path::Path::new("test.toml")).unwrap();
    assert_eq!((again.centres, again.radii), (packed.centres, packed.radii));
}

#[test]
fn a_packing_file_of_several_radii_runs_and_a_distribution_needs_the_deposition() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("packing.csv");
    std::fs::write(
        &file,
        "x,y,radius\n0.05,0.012,0.012\n0.2,0.02,0.02\n0.3,0.01,0.01\n",
    )
    .unwrap();
    let scene_file = dir.path().join("scene.toml");
    let text = std::fs::read_to_string("experiments/small.toml")
        .unwrap()
        .replace(
            "kind = \"deposition\"",
            "kind = \"file\"\nfile = \"packing.csv\"",
        )
        .replace("count = 500", "count = 3");
    std::fs::write(&scene_file, text).unwrap();
    let (scene, path) = Scene::load(scene_file.to_str().unwrap(), &[]).unwrap();
    let resolved = dem2d::scene::Resolved::new(&scene, &path).unwrap();
    assert_eq!(resolved.radii, vec![0.012, 0.02, 0.01]);
    // The piston rests on the top of the largest element.
    assert_eq!(resolved.initial_piston_y(), 0.04);
    assert_bad_input(
        &[
            "run",
            "small",
            "--set",
            "packing.kind=\"lattice\"",
            "--set",
            POLY,
        ],
        &["packing.radius_distribution", "deposition"],
    );
    assert_bad_input(
        &[
            "run",
            "small",
            "--set",
            "packing.radius_distribution.uniform=[0.012,0.008]",
        ],
        &["packing.radius_distribution", "r_min"],
    );
}
