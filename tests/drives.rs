//! The piston's drives and starts beyond eq. (10), and gravity, against their closed forms: a
//! striker flies free until it meets the top, a pressed piston is where its profile puts it on
//! every engine, and a projectile under gravity follows its parabola, which velocity Verlet
//! integrates exactly.

mod common;

use std::path::Path;

use common::resolved;
use dem2d::engine::Stroke;
use dem2d::output::observers::run_folder;
use dem2d::output::record::read_rows;
use dem2d::run::drive::Press;
use dem2d::run::interrupt::Cancel;
use dem2d::run::row::Row;
use dem2d::run::Summary;
use dem2d::scene::{Profile, Resolved};

fn run(resolved: &Resolved, out: &Path) -> Summary {
    let summary = run_folder(resolved, out, false, &mut [], &Cancel::new()).unwrap();
    assert!(summary.stop_reason.completed(), "{summary:?}");
    summary
}

fn rows(out: &Path) -> Vec<Row> {
    let text = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    read_rows(&out.join("timeseries.csv"), text.lines().count() - 1).unwrap()
}

#[test]
fn a_striker_flies_free_from_its_gap_until_it_meets_the_top() {
    let dir = tempfile::tempdir().unwrap();
    let (gap, speed) = (0.004, 5.0);
    let settings = [
        "piston.f0=0",
        "piston.velocity=-5",
        "piston.start_gap=0.004",
        "run.t_end=2e-3",
        "run.record_interval=1e-5",
    ];
    let resolved = resolved("small", &settings);
    let top = resolved.initial_piston_y();
    assert_eq!(resolved.piston_start_y(), top + gap);
    let summary = run(&resolved, dir.path());
    let rows = rows(dir.path());
    let meets = gap / speed;
    let mut touched = false;
    for row in &rows {
        if row.t < 0.99 * meets {
            // In flight: nothing pushes on it; the strain is measured from the packing's top.
            let y = top + gap - speed * row.t;
            assert!(
                (row.piston_y - y).abs() < 1e-12,
                "{} at {}",
                row.piston_y,
                row.t
            );
            assert_eq!(row.piston_velocity, -speed);
            assert_eq!(row.pressure, 0.0);
            assert!((row.strain - (top - y) / top).abs() < 1e-12);
        }
        touched |= row.pressure > 0.0;
        if row.pressure > 0.0 {
            assert!(
                row.t > meets,
                "pressed at {} before it can meet the top",
                row.t
            );
        }
    }
    assert!(touched);
    // Nothing drives it: its kinetic energy is all the energy there is.
    let mass = resolved.piston_mass;
    assert_eq!(rows[0].ledger.piston, 0.5 * mass * speed * speed);
    assert_eq!(summary.ledger.external_work, 0.0);
    assert!(
        summary.max_energy_error < 1e-5,
        "{}",
        summary.max_energy_error
    );
    assert!(rows.last().unwrap().piston_velocity > -speed);
}

#[test]
fn a_piston_dropped_under_gravity_has_its_balance_checked() {
    // Nothing drives it and nothing moves at t = 0: the weight's release is the balance's scale.
    let dir = tempfile::tempdir().unwrap();
    let settings = [
        "gravity=[0, -9.81]",
        "piston.f0=0",
        "piston.start_gap=0.005",
        "run.t_end=0.05",
    ];
    let summary = run(&resolved("small", &settings), dir.path());
    assert_eq!(summary.ledger.external_work, 0.0);
    assert!(summary.touched_pairs > 0);
    assert!(
        summary.max_energy_error > 0.0 && summary.max_energy_error < 1e-3,
        "{}",
        summary.max_energy_error
    );
}

#[test]
fn a_pressed_piston_is_where_its_profile_puts_it_on_every_engine() {
    let dir = tempfile::tempdir().unwrap();
    for profile in [Profile::Sin2, Profile::Constant] {
        let name = match profile {
            Profile::Sin2 => "sin2",
            Profile::Constant => "constant",
        };
        let press = Press {
            speed: 4.0,
            duration: 2.2e-3,
            profile,
        };
        let mut series = Vec::new();
        for engine in [
            &["run.engine=\"reference\""][..],
            &["run.engine=\"rapier\""],
            &[
                "run.engine=\"rapier\"",
                "run.rapier_pipeline=\"every_step\"",
            ],
        ] {
            let mut settings = vec![
                "piston.drive=\"velocity\"".to_string(),
                "piston.speed=4".into(),
                format!("piston.profile=\"{name}\""),
                "run.t_end=3e-3".into(),
                "run.record_interval=2e-5".into(),
            ];
            settings.extend(engine.iter().map(|s| s.to_string()));
            let settings: Vec<&str> = settings.iter().map(String::as_str).collect();
            let resolved = resolved("small", &settings);
            let out = dir.path().join(format!("{name}-{}", series.len()));
            let summary = run(&resolved, &out);
            let start = resolved.piston_start_y();
            let rows = rows(&out);
            for row in &rows {
                let y = start - press.descent(row.t);
                assert!(
                    (row.piston_y - y).abs() < 1e-15,
                    "{name} {engine:?} at {}",
                    row.t
                );
                assert_eq!(row.piston_velocity, 0.0 - press.speed(row.t));
            }
            // The drive holds the piston after t_max: it did all its work by then.
            let held = rows.iter().filter(|r| r.t > 2.2e-3).count();
            assert!(held > 10);
            assert!(summary.ledger.external_work > 0.0);
            assert!(
                summary.max_energy_error < 1e-4,
                "{}",
                summary.max_energy_error
            );
            series.push(std::fs::read(out.join("timeseries.csv")).unwrap());
        }
        // Rapier's skin pipeline steps as the reference does: the same bits.
        assert!(series[0] == series[1], "{name}: the engines differ");
    }
}

#[test]
fn a_projectile_under_gravity_follows_its_parabola() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("one.csv");
    let (x0, y0, vx, vy) = (0.1, 0.2, 0.3, 0.5);
    std::fs::write(&file, format!("x,y,vx,vy\n{x0},{y0},{vx},{vy}\n")).unwrap();
    let g = [0.4, -9.81];
    let settings = [
        "packing.kind=\"file\"".to_string(),
        format!("packing.file=\"{}\"", file.display()),
        "packing.count=1".into(),
        format!("gravity=[{}, {}]", g[0], g[1]),
        "piston.f0=0".into(),
        "piston.start_gap=0.5".into(),
        "run.t_end=0.2".into(),
        "run.record_interval=0.01".into(),
        "run.engine=\"reference\"".into(),
    ];
    let settings: Vec<&str> = settings.iter().map(String::as_str).collect();
    let resolved = resolved("small", &settings);
    let out = dir.path().join("run");
    let summary = run(&resolved, &out);
    let rows = rows(&out);
    assert!(rows.len() >= 21, "{}", rows.len());
    let start = resolved.piston_start_y();
    let (mass, piston_mass) = (resolved.inertia().mass, resolved.piston_mass);
    for row in &rows {
        let t = row.t;
        // Exact but for each step's rounding, a few ulps a step.
        let rounding = (t / resolved.dt + 1.0) * 4.0 * f64::EPSILON;
        // The piston falls too, free: y_p = y_p(0) + g t²/2.
        let piston = start + 0.5 * g[1] * t * t;
        assert!((row.piston_y - piston).abs() < rounding * start, "{t}");
        assert!(
            (row.piston_velocity - g[1] * t).abs() < rounding * 9.81 * t.max(resolved.dt),
            "{t}"
        );
        // Velocity Verlet is exact under a constant force: the element's velocity and height
        // (through E_g) are the parabola's.
        let kinetic = 0.5 * mass * ((vx + g[0] * t).powi(2) + (vy + g[1] * t).powi(2));
        assert!(
            (row.ledger.kinetic - kinetic).abs() < rounding * kinetic,
            "{t}"
        );
        let (x, y) = (
            x0 + vx * t + 0.5 * g[0] * t * t,
            y0 + vy * t + 0.5 * g[1] * t * t,
        );
        let potential = -mass * (g[0] * x + g[1] * y) - piston_mass * g[1] * piston;
        let e_g = row.ledger.gravity.unwrap();
        assert!(
            (e_g - potential).abs() < rounding * potential.abs(),
            "{t}: {e_g} against {potential}"
        );
        let total = rows[0].ledger.total();
        assert!(
            (row.ledger.total() - total).abs() < rounding * total.abs(),
            "{t}"
        );
    }
    assert_eq!(summary.touched_pairs, 0);
}
