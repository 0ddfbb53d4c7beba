//! `run.threads`: the force pass on any number of threads gives the files of the pass on one, to
//! the last bit: on both engines and both Rapier pipelines, with the full law and the Hertz-only
//! one, in runs that complete, stop at the piston, or stop in the first block.

mod common;

use common::{resolved, summary_without};

use std::path::Path;

use dem2d::engine::{build, Choice, Fault, Placement, Settings};
use dem2d::output::observers::run_folder;
use dem2d::run::interrupt::Cancel;
use dem2d::scene::Scene;

/// `summary.json` without the fields that measure the machine.
fn summary(dir: &Path) -> serde_json::Value {
    summary_without(dir, &[])
}

#[test]
fn any_number_of_threads_writes_the_same_files() {
    // 2400 elements make about 7000 candidate pairs: enough blocks for three threads.
    let scene = [
        "packing.count=2400",
        "packing.width=0.8",
        "run.t_end=1e-3",
        "walls.friction=0.2",
    ];
    let stopping = [
        "packing.count=2400",
        "packing.width=0.8",
        "contact.p_pl=1e6",
    ];
    // The Hertz-only variant of the law, with no torques to gather.
    let hertz = [
        "packing.count=2400",
        "packing.width=0.8",
        "run.t_end=1e-3",
        "contact.p_pl=inf",
        "contact.friction=0",
    ];
    let skin = ["run.engine=\"reference\"", "run.engine=\"rapier\""];
    let every_step = [skin[1], "run.rapier_pipeline=\"every_step\""];
    let cases: [(&[&str], &[&str], bool); 6] = [
        (&scene, &skin[..1], true),
        (&scene, &skin[1..], true),
        (&scene, &every_step, true),
        (&stopping, &skin[..1], false),
        (&stopping, &skin[1..], false),
        (&hertz, &skin[..1], true),
    ];
    for (settings, engine, completes) in cases {
        let dir = tempfile::tempdir().unwrap();
        let runs: Vec<_> = [1, 2, 3]
            .iter()
            .map(|threads| {
                let threads_key = format!("run.threads={threads}");
                let mut keys = settings.to_vec();
                keys.extend(engine);
                keys.push(&threads_key);
                let out = dir.path().join(format!("threads-{threads}"));
                let result = run_folder(
                    &resolved("small", &keys),
                    &out,
                    false,
                    &mut [],
                    &Cancel::new(),
                )
                .unwrap();
                assert_eq!(result.stop_reason.completed(), completes, "{result:?}");
                out
            })
            .collect();
        for out in &runs[1..] {
            assert!(
                std::fs::read(runs[0].join("timeseries.csv")).unwrap()
                    == std::fs::read(out.join("timeseries.csv")).unwrap(),
                "{engine:?}: {} differs from one thread",
                out.display()
            );
            let (one, many) = (summary(&runs[0]), summary(out));
            assert_eq!(one, many, "{engine:?}");
        }
    }
}

#[test]
fn a_pass_that_stops_in_an_early_block_leaves_the_same_state_on_any_number_of_threads() {
    // The full law of `small`, and Hertz's law alone (whose pass takes the pairs in runs).
    for settings in [&[][..], &["contact.friction=0", "contact.p_pl=inf"][..]] {
        stops_alike(settings);
    }
}

fn stops_alike(settings: &[&str]) {
    // 3000 elements on a square lattice, just touching, with small random velocities, so that
    // every block holds pairs whose state changes each step; elements 0 and 1, in the first
    // block, are sent at each other fast enough to pass the overlap limit.
    let (scene, _) = Scene::load(
        "small",
        &settings.iter().map(|s| s.to_string()).collect::<Vec<_>>(),
    )
    .unwrap();
    let (law, inertia) = (scene.contact_law(), scene.inertia());
    let r = law.radius();
    let mut uniform = common::uniform(7);
    let mut random = || uniform() - 0.5;
    let placements: Vec<Placement> = (0..3000)
        .map(|k| {
            let (column, row) = ((k % 60) as f64, (k / 60) as f64);
            let fast = match k {
                0 => 1000.0,
                1 => -1000.0,
                _ => 0.0,
            };
            Placement {
                position: [r + 1.999 * r * column, r + 1.999 * r * row],
                velocity: [fast + 0.1 * random(), 0.1 * random()],
                spin: 0.0,
            }
        })
        .collect();
    let stopped: Vec<_> = [1, 2, 3]
        .iter()
        .map(|&threads| {
            let settings = Settings {
                threads,
                ..scene.engine_settings(1e-7)
            };
            let mut engine = build(
                Choice::Reference,
                law.clone(),
                inertia,
                settings,
                &placements,
                None,
            )
            .unwrap();
            let fault = (0..10_000)
                .find_map(|_| engine.step().err())
                .expect("the fast pair overlaps past the limit");
            let core = engine.core();
            (
                fault,
                core.ledger(),
                core.pairs().to_vec(),
                core.pair_counts(),
            )
        })
        .collect();
    assert!(
        matches!(stopped[0].0, Fault::Overlap { ref what, .. } if what == "elements 0 and 1"),
        "{:?}",
        stopped[0].0
    );
    for other in &stopped[1..] {
        assert!(
            other == &stopped[0],
            "the state after the stop depends on the threads ({settings:?})"
        );
    }
}
