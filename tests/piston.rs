//! The piston experiment on the reference engine: energy balance, packings, pair history,
//! the paper's scenes, determinism.

mod common;

use std::path::Path;

use common::load;

use dem2d::engine::reference::Reference;
use dem2d::engine::{Engine, Placement};
use dem2d::output::observers::run_folder;
use dem2d::run::interrupt::Cancel;
use dem2d::run::{StopReason, Summary, ENERGY_CHECK_STEPS};
use dem2d::scene::packing::{check, generate, Radii};
use dem2d::scene::{Resolved, Scene};
use dem2d::studies::statistics::slope;

fn run_in(scene: &Scene, out: &Path) -> Summary {
    let resolved = Resolved::new(scene, Path::new("experiments/scene.toml")).unwrap();
    run_folder(&resolved, out, false, &mut [], &Cancel::new()).unwrap()
}

/// The largest energy errors of the `small` scene with `settings` at `factors` × its automatic
/// step; each run must pass `check`.
fn energy_errors(settings: &[&str], factors: &[f64], check: impl Fn(&Summary) -> bool) -> Vec<f64> {
    let auto_dt = Resolved::new(&load("small", settings), Path::new("small.toml"))
        .unwrap()
        .dt;
    let dir = tempfile::tempdir().unwrap();
    factors
        .iter()
        .map(|factor| {
            let dt = format!("run.dt={}", auto_dt * factor);
            let mut with_dt = settings.to_vec();
            with_dt.push(&dt);
            let summary = run_in(&load("small", &with_dt), dir.path());
            assert!(
                summary.stop_reason.completed() && check(&summary),
                "{summary:?}"
            );
            summary.max_energy_error
        })
        .collect()
}

/// The `small` scene with `settings` at 4, 2 and 1 × its automatic step: each run must pass
/// `check`, and its largest energy error must fall at second order in dt.
fn assert_energy_balance_of_order_two(settings: &[&str], check: impl Fn(&Summary) -> bool) {
    let errors = energy_errors(settings, &[4.0, 2.0, 1.0], check);
    for pair in errors.windows(2) {
        let order = (pair[0] / pair[1]).log2();
        assert!(order >= 1.8, "order {order}, errors {errors:?}");
    }
}

/// As [`assert_energy_balance_of_order_two`], for a run whose error is set by a few events (a
/// striker's impact, a press that starts or stops at once): each halving of dt is one sample of the order, so the order is the
/// least-squares slope of log error against log dt over five steps, 8 to 0.5 × the automatic.
fn assert_fitted_energy_balance_of_order_two(settings: &[&str], check: impl Fn(&Summary) -> bool) {
    let factors = [8.0, 4.0, 2.0, 1.0, 0.5];
    let errors = energy_errors(settings, &factors, check);
    let points: Vec<(f64, f64)> = factors
        .iter()
        .zip(&errors)
        .map(|(f, e)| (f.log2(), e.log2()))
        .collect();
    let order = slope(&points).unwrap();
    assert!(order >= 1.8, "order {order}, errors {errors:?}");
}

#[test]
fn energy_balance_of_the_small_scene_converges_as_dt_squared() {
    assert_energy_balance_of_order_two(&[], |s| s.plastic_pairs > 0 && s.ledger.friction > 0.0);
}

#[test]
fn energy_balance_with_frictional_walls_converges_as_dt_squared() {
    // Frictionless elements in a box whose walls and piston have friction: every joule of E_d
    // is dissipated at a wall, and the balance must hold at second order as between elements.
    let settings = [
        "run.engine=reference",
        "contact.friction=0",
        "walls.friction=0.3",
    ];
    assert_energy_balance_of_order_two(&settings, |s| s.ledger.friction > 0.0);
}

#[test]
fn energy_balance_of_the_velocity_drive_converges_as_dt_squared() {
    // The drive's work is the elements' push over each step and the piston's own kinetic
    // energy: with a smooth profile and one that starts and stops at once.
    for profile in ["sin2", "constant"] {
        let profile = format!("piston.profile=\"{profile}\"");
        let settings = ["piston.drive=\"velocity\"", "piston.speed=8", &profile];
        assert_fitted_energy_balance_of_order_two(&settings, |s| {
            s.plastic_pairs > 0 && s.ledger.external_work > 0.0
        });
    }
}

#[test]
fn energy_balance_of_a_striker_converges_as_dt_squared() {
    // No drive: the piston launched at 5 m/s from 2 mm above the top, its kinetic energy the
    // scale of the balance.
    let settings = [
        "piston.f0=0",
        "piston.velocity=-5",
        "piston.start_gap=0.002",
    ];
    assert_fitted_energy_balance_of_order_two(&settings, |s| {
        s.plastic_pairs > 0 && s.ledger.external_work == 0.0
    });
}

#[test]
fn energy_balance_under_gravity_converges_as_dt_squared() {
    // The weight of the elements and of the piston, sideways too, with the force drive and
    // with the velocity drive.
    for drive in [
        &["gravity=[1.5, -9.81]"][..],
        &[
            "gravity=[0, -9.81]",
            "piston.drive=\"velocity\"",
            "piston.speed=8",
        ],
    ] {
        assert_energy_balance_of_order_two(drive, |s| {
            s.plastic_pairs > 0 && s.ledger.gravity.is_some()
        });
    }
}

#[test]
fn every_packing_kind_stays_inside_the_box_without_overlaps() {
    for kind in ["deposition", "loose", "lattice"] {
        for seed in [1, 7] {
            let scene = load(
                "small",
                &[
                    &format!("packing.kind={kind}"),
                    &format!("packing.seed={seed}"),
                ],
            );
            let centres = generate(&scene, Path::new("small.toml")).unwrap().centres;
            assert_eq!(centres.len(), scene.packing.count);
            check(
                &centres,
                scene.packing.width,
                Radii::one(scene.material.radius),
                |k| k.to_string(),
            )
            .unwrap();
        }
    }
}

#[test]
fn a_flat_top_keeps_the_count_and_puts_a_whole_row_within_a_diameter_of_the_top() {
    // Elements whose centres lie within 2r of the highest: a rough deposition has half a row of
    // them, a flat one a whole row (W/2r = 20 in `small`).
    let near_the_piston = |top: &str| {
        let scene = load("small", &[&format!("packing.top=\"{top}\"")]);
        let centres = generate(&scene, Path::new("small.toml")).unwrap().centres;
        assert_eq!(centres.len(), scene.packing.count);
        let r = scene.material.radius;
        check(&centres, scene.packing.width, Radii::one(r), |k| {
            k.to_string()
        })
        .unwrap();
        let top = dem2d::scene::packing::top_of(&centres, Radii::one(0.0));
        centres.iter().filter(|c| top - c[1] < 2.0 * r).count()
    };
    let (rough, flat) = (near_the_piston("rough"), near_the_piston("flat"));
    assert!(flat >= 20 && rough < 20, "rough {rough}, flat {flat}");
}

#[test]
fn a_packing_file_is_read_and_its_faults_are_named_by_line() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| {
        std::fs::write(dir.path().join(name), text).unwrap();
    };
    write(
        "good.csv",
        "id,x,y\n0,0.01,0.01\n1,0.03,0.01\n2,0.02,0.0274\n",
    );
    write("overlap.csv", "x,y\n0.01,0.01\n0.025,0.01\n");
    write("outside.csv", "x,y\n0.01,0.01\n0.5,0.01\n");
    write("noheader.csv", "y,vx\n0.01,0.01\n");
    write("unknown.csv", "x,y,a\n0.01,0.01,1\n");
    let scene = |file: &str, count: usize| {
        let settings = [
            "packing.kind=file".to_string(),
            format!("packing.file=\"{file}\""),
            format!("packing.count={count}"),
            "packing.width=0.1".to_string(),
        ];
        Scene::with_overrides(&settings).unwrap()
    };
    let centres = generate(&scene("good.csv", 3), &dir.path().join("scene.toml"))
        .unwrap()
        .centres;
    assert_eq!(centres[2], [0.02, 0.0274]);
    for (file, count, expected) in [
        ("overlap.csv", 2, "line 2 and line 3 overlap"),
        ("outside.csv", 2, "line 3"),
        ("noheader.csv", 1, "no `x` column"),
        ("unknown.csv", 1, "the header names `a`"),
        ("good.csv", 4, "packing.count"),
        ("missing.csv", 1, "cannot read"),
    ] {
        let message = generate(&scene(file, count), &dir.path().join("scene.toml"))
            .unwrap_err()
            .to_string();
        assert!(message.contains(expected), "{file}: {message}");
        assert!(message.contains(file), "{file}: {message}");
    }
}

/// Two elements pressed into a plastic, frictional contact and left to evolve; a third, far
/// away, moves at `spectator_speed` and forces neighbour-list rebuilds when it is fast.
fn pressed_pair(spectator_speed: f64) -> Reference {
    let scene = load("small", &["contact.p_pl=1e9"]);
    let (law, inertia) = (scene.contact_law(), scene.inertia());
    let settings = scene.engine_settings(2e-8);
    let placements = [
        Placement {
            position: [0.0, 0.0],
            velocity: [4.0, 1.0],
            spin: 30.0,
        },
        Placement {
            position: [0.02, 0.0],
            velocity: [-4.0, -1.0],
            spin: 0.0,
        },
        Placement {
            position: [5.0, 5.0],
            velocity: [spectator_speed, 0.0],
            spin: 0.0,
        },
    ];
    let mut engine = Reference::new(law, inertia, settings, &placements, None).unwrap();
    for _ in 0..2000 {
        engine.step().unwrap();
    }
    engine
}

#[test]
fn pair_history_survives_neighbour_list_rebuilds() {
    let calm = pressed_pair(0.0);
    let busy = pressed_pair(5e3);
    assert_eq!(calm.neighbour_rebuilds(), 1);
    assert!(
        busy.neighbour_rebuilds() > 100,
        "{}",
        busy.neighbour_rebuilds()
    );
    let (calm, busy) = (calm.core(), busy.core());
    let (a, b) = (
        calm.pair_state(0, 1).unwrap(),
        busy.pair_state(0, 1).unwrap(),
    );
    assert!(a.history[1] > 0.0 && a.shear_force != 0.0, "{a:?}");
    assert_eq!(a, b);
    assert_eq!(calm.position(0), busy.position(0));
}

#[test]
fn a_remembered_flat_outlives_the_neighbour_list() {
    let mut engine = pressed_pair(0.0);
    while engine.core().pair_state(0, 1).is_some_and(|s| s.touching) {
        engine.step().unwrap();
    }
    let flat = engine.core().pair_state(0, 1).unwrap().history;
    // The paper's history: δ_m, δ_k.
    assert!(flat[1] > 0.0);
    // Far apart: the pair leaves the list but keeps its memory.
    let [x0, y0] = engine.core().position(0);
    let [x1, y1] = engine.core().position(1);
    let apart = [
        Placement {
            position: [x0 - 1.0, y0],
            velocity: [0.0; 2],
            spin: 0.0,
        },
        Placement {
            position: [x1 + 1.0, y1],
            velocity: [0.0; 2],
            spin: 0.0,
        },
        Placement {
            position: engine.core().position(2),
            velocity: [0.0; 2],
            spin: 0.0,
        },
    ];
    engine.relaunch(&apart).unwrap();
    assert!(engine.core().pair(0, 1).is_none());
    assert_eq!(engine.core().pair_state(0, 1).unwrap().history, flat);
}

#[test]
fn printed_constants_cannot_yield_while_steel_at_one_gigapascal_does() {
    let dir = tempfile::tempdir().unwrap();
    // On the reference engine, which is faster; the engines agree (tests/rapier.rs).
    let literal = run_in(
        &load("paper-literal", &["run.engine=reference"]),
        &dir.path().join("literal"),
    );
    assert!(literal.stop_reason.completed() && literal.touched_pairs > 10_000);
    assert_eq!(literal.plastic_pair_fraction, 0.0);
    // docs/model.md §8: the yield force exceeds f0 itself.
    assert!(literal.yield_force > 2e5);
    let steel = run_in(
        &load("paper-steel", &["contact.p_pl=1e9", "run.engine=reference"]),
        &dir.path().join("steel"),
    );
    assert!(steel.stop_reason.completed());
    assert!(
        steel.plastic_pair_fraction > 0.01,
        "{}",
        steel.plastic_pair_fraction
    );
    assert!(steel.ledger.plastic > 0.0);
    // Every plastic pair is counted once in the depth histogram, and the top tenth yields most.
    assert_eq!(
        steel.yield_depths.iter().sum::<usize>(),
        steel.plastic_pairs
    );
    assert!(
        steel.yield_depths[0] > 0 && steel.yield_depths[9] == 0,
        "{:?}",
        steel.yield_depths
    );
}

/// The summary without the figures that measure the machine rather than the run.
fn deterministic_summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
    let object = value.as_object_mut().unwrap();
    object.remove("wall_seconds").unwrap();
    object.remove("particle_steps_per_second").unwrap();
    object.remove("rapier_step_seconds").unwrap();
    object.remove("phase_seconds").unwrap();
    value
}

#[test]
fn same_scene_and_seed_give_identical_files() {
    let dir = tempfile::tempdir().unwrap();
    let scene = load("small", &["run.t_end=1e-3"]);
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    run_in(&scene, &a);
    run_in(&scene, &b);
    for file in ["scene.toml", "timeseries.csv"] {
        assert_eq!(
            std::fs::read(a.join(file)).unwrap(),
            std::fs::read(b.join(file)).unwrap(),
            "{file}"
        );
    }
    assert_eq!(deterministic_summary(&a), deterministic_summary(&b));
    // The resolved scene.toml reruns the same run.
    let rerun = Scene::load(a.join("scene.toml").to_str().unwrap(), &[])
        .unwrap()
        .0;
    let c = dir.path().join("c");
    run_in(&rerun, &c);
    assert_eq!(
        std::fs::read(a.join("timeseries.csv")).unwrap(),
        std::fs::read(c.join("timeseries.csv")).unwrap()
    );
}

#[test]
fn the_accuracy_knob_scales_the_automatic_step_and_says_why() {
    let dt = |accuracy: &str| {
        let scene = load("small", &[&format!("run.accuracy={accuracy}")]);
        Resolved::new(&scene, Path::new("small.toml")).unwrap()
    };
    let (fast, default, fine) = (dt("fast"), dt("default"), dt("fine"));
    assert!((fast.dt / default.dt - 8.0).abs() < 1e-12);
    assert!((default.dt / fine.dt - 2.0).abs() < 1e-12);
    assert!(
        fast.dt_reason.contains("run.accuracy = \"fast\""),
        "{}",
        fast.dt_reason
    );
    let dir = tempfile::tempdir().unwrap();
    let summary = run_in(
        &load("small", &["run.accuracy=fast", "run.engine=reference"]),
        dir.path(),
    );
    assert!(summary.stop_reason.completed());
    assert!(
        summary.max_energy_error < 1e-3,
        "{}",
        summary.max_energy_error
    );
    assert_eq!(summary.dt_reason, fast.dt_reason);
}

#[test]
fn deposition_fills_boxes_one_or_two_elements_wide() {
    // A box exactly one diameter wide stacks the elements; slightly wider ones let them roll
    // onto a wall, which must stop them, not let them roll past it.
    for width in ["0.02", "0.021", "0.0396", "0.03999", "0.04"] {
        let scene = load(
            "small",
            &[&format!("packing.width={width}"), "packing.count=6"],
        );
        let centres = generate(&scene, Path::new("small.toml")).unwrap().centres;
        assert_eq!(centres.len(), 6, "width {width}");
        check(
            &centres,
            scene.packing.width,
            Radii::one(scene.material.radius),
            |k| format!("{k}"),
        )
        .unwrap();
    }
}

#[test]
fn the_energy_balance_is_checked_between_sparse_rows() {
    // Rows only at t = 0 and t_end: a balance past the limit must still stop the run within
    // ENERGY_CHECK_STEPS steps of the first check past 5 % of t_max (issue 23).
    let dir = tempfile::tempdir().unwrap();
    let scene = load(
        "small",
        &[
            "run.engine=reference",
            "run.record_interval=3e-3",
            "run.max_energy_error=1e-9",
        ],
    );
    let resolved = Resolved::new(&scene, Path::new("experiments/small.toml")).unwrap();
    let summary = run_folder(&resolved, dir.path(), false, &mut [], &Cancel::new()).unwrap();
    let checked_from = (0.05 * scene.piston.t_max / resolved.dt).ceil() as u64;
    let first_check = checked_from.div_ceil(ENERGY_CHECK_STEPS) * ENERGY_CHECK_STEPS;
    assert!(
        matches!(summary.stop_reason, StopReason::EnergyError { .. }),
        "{:?}",
        summary.stop_reason
    );
    assert!(
        summary.steps.is_multiple_of(ENERGY_CHECK_STEPS),
        "{}",
        summary.steps
    );
    assert!(summary.steps < resolved.total_steps(), "{}", summary.steps);
    assert!(
        summary.steps >= first_check,
        "{} {first_check}",
        summary.steps
    );
    assert!(summary.max_energy_error > 1e-9);
}

/// `summary.json` reads back into a `Summary` that writes the same file, every number to its
/// bits, under the paper's law and under one with a viscous account.
#[test]
fn a_summary_reads_back_to_the_file_it_was_written_as() {
    for law in ["danylenko_mykulyak", "viscoelastic_hertz"] {
        let dir = tempfile::tempdir().unwrap();
        let setting = format!("contact.law=\"{law}\"");
        run_in(
            &load("small", &["run.t_end=3e-4", "packing.count=100", &setting]),
            dir.path(),
        );
        let path = dir.path().join("summary.json");
        let written = std::fs::read_to_string(&path).unwrap();
        let summary = Summary::read(&path).unwrap();
        // What a paper cites the run by: the program, and the experiment, whatever the threads.
        let scene = Scene::from_toml(
            &std::fs::read_to_string(dir.path().join("scene.toml")).unwrap(),
            "scene.toml",
            &[],
        )
        .unwrap();
        assert_eq!(summary.scene_hash, scene.hash());
        assert!(summary.scene_hash.starts_with("sha256:") && summary.scene_hash.len() == 71);
        let mut threaded = scene.clone();
        threaded.run.threads = dem2d::scene::Setting::Value(7.0);
        threaded.run.checkpoint_interval = 1e-4;
        assert_eq!(threaded.hash(), scene.hash());
        let mut later = scene.clone();
        later.run.t_end *= 2.0;
        assert_ne!(later.hash(), scene.hash());
        assert_eq!(summary.version, env!("CARGO_PKG_VERSION"));
        if let Some(commit) = &summary.commit {
            let hash = commit.trim_end_matches("-dirty");
            assert!(
                hash.len() == 40 && hash.chars().all(|c| c.is_ascii_hexdigit()),
                "{commit}"
            );
        }
        let again = serde_json::to_string_pretty(&summary).unwrap();
        assert_eq!(again.trim_end(), written.trim_end(), "{law}");
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("summary.json");
    std::fs::write(&path, "{\"stop_reason\": \"finished\"}").unwrap();
    let refused = Summary::read(&path).unwrap_err().to_string();
    assert!(refused.contains("summary.json"), "{refused}");
}

/// `run.relax` carries a run past `t_end` with the load over until the medium is at rest or the
/// relaxation is spent; without it the run is the one it always was.
#[test]
fn a_relaxation_runs_on_after_the_load_until_the_medium_is_at_rest_or_its_time_is_spent() {
    let dir = tempfile::tempdir().unwrap();
    let base = ["run.engine=\"reference\"", "packing.count=100"];
    let plain = run_in(&load("small", &base), &dir.path().join("plain"));
    let mut spent = base.to_vec();
    spent.push("run.relax=1e-3");
    let spent = run_in(&load("small", &spent), &dir.path().join("spent"));
    // Undamped, the medium does not come to rest within a millisecond: the run takes it all.
    assert!(spent.stop_reason.completed() && !spent.at_rest, "{spent:?}");
    assert!((spent.time - 4e-3).abs() < 2.0 * spent.dt, "{}", spent.time);
    // The same run to t_end: the relaxation changes nothing before it.
    assert_eq!(
        spent.residual_strain.to_bits(),
        plain.residual_strain.to_bits()
    );
    let rows = |name: &str| {
        let text = std::fs::read_to_string(dir.path().join(name).join("timeseries.csv")).unwrap();
        text.lines().map(String::from).collect::<Vec<_>>()
    };
    let (plain_rows, spent_rows) = (rows("plain"), rows("spent"));
    assert!(spent_rows.len() > plain_rows.len());
    assert_eq!(
        spent_rows[..plain_rows.len() - 1],
        plain_rows[..plain_rows.len() - 1]
    );
    // A threshold the medium is below at once ends the run at the first row after t_end.
    let mut rest = base.to_vec();
    rest.extend(["run.relax=1e-3", "run.rest_energy=0.99"]);
    let rested = run_in(&load("small", &rest), &dir.path().join("rested"));
    assert!(
        rested.stop_reason.completed() && rested.at_rest,
        "{rested:?}"
    );
    assert!(
        rested.time > 3e-3 && rested.time < 3.2e-3,
        "{}",
        rested.time
    );
    assert!(rested.rest_kinetic_fraction < 0.99);
    // The load must be over.
    let refused = load_err("small", &["run.relax=1e-3", "run.t_end=1e-3"]);
    assert!(
        refused.contains("run.relax") && refused.contains("piston.t_max"),
        "{refused}"
    );
}

fn load_err(name: &str, settings: &[&str]) -> String {
    let settings: Vec<String> = settings.iter().map(|s| s.to_string()).collect();
    Scene::load(name, &settings).unwrap_err().to_string()
}
