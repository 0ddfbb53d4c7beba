//! The chain experiment (`chain-impact`, the paper's reference 4): a column of touching elements
//! struck at the top. The column stays single file; the elastic chain carries a solitary wave
//! at one speed, which scales as the sixth root of its force (the Hertzian chain's exact
//! scaling), and closes its energy balance at second order; with plasticity the wave decays
//! to the yield force and travels on at the elastic speed of that force.

mod common;

use std::path::Path;

use common::{completed, resolved, succeed};
use dem2d::engine::Core;
use dem2d::output::wave::Speeds;
use dem2d::run::{run, Observer, OutputError, Summary};
use dem2d::studies::statistics::slope;

/// Fails the run's test at the first step an element leaves the column's axis or turns.
struct SingleFile {
    axis: f64,
    steps: u64,
}

impl Observer for SingleFile {
    fn step(&mut self, core: &Core) -> Result<(), OutputError> {
        for k in 0..core.len() {
            assert_eq!(core.position(k)[0], self.axis, "element {k} left the axis");
            assert_eq!(core.velocity(k)[0], 0.0, "element {k} moves sideways");
            assert_eq!(core.spin(k), 0.0, "element {k} spins");
        }
        self.steps += 1;
        Ok(())
    }
}

/// `chain-impact` with `settings` run into `out`: its summary and `wave.json`'s speeds.
fn chain(settings: &[&str], out: &Path) -> (Summary, Speeds, Vec<Vec<f64>>) {
    let summary = completed("chain-impact", settings, out);
    let text = std::fs::read_to_string(out.join("wave.json")).unwrap();
    let columns = dem2d::output::record::read_columns(
        &out.join("wave.csv"),
        &["depth", "peak_force", "peak_time"],
    )
    .unwrap();
    (summary, serde_json::from_str(&text).unwrap(), columns)
}

#[test]
fn the_column_stays_single_file_elastic_and_plastic() {
    for p_pl in ["inf", "1e9"] {
        let p_pl = format!("contact.p_pl={p_pl}");
        let resolved = resolved("chain-impact", &[&p_pl, "run.t_end=2e-3"]);
        let mut watch = SingleFile {
            axis: 0.01,
            steps: 0,
        };
        let summary = run(&resolved, &mut [&mut watch]).unwrap();
        assert_eq!(watch.steps, summary.steps);
        assert!(summary.ledger.rotational == 0.0 && summary.ledger.friction == 0.0);
    }
}

#[test]
fn the_elastic_wave_keeps_its_speed_and_its_force() {
    let dir = tempfile::tempdir().unwrap();
    let (summary, speeds, columns) = chain(&[], dir.path());
    assert_eq!(summary.plastic_pairs, 0);
    // The speed over each half of the fitted span, to 0.1 %.
    let spread = (speeds.speed_first / speeds.speed_second - 1.0).abs();
    assert!(spread < 1e-3, "{speeds:?}");
    // The wave's shape: the peak force of every contact of the span, to 0.1 % of their mean.
    let [first, last] = speeds.span;
    let peaks = &columns[1][first..=last];
    let mean = peaks.iter().sum::<f64>() / peaks.len() as f64;
    for (k, peak) in peaks.iter().enumerate() {
        assert!(
            (peak / mean - 1.0).abs() < 1e-3,
            "contact {}: {peak} N",
            first + k
        );
    }
}

#[test]
fn the_solitary_wave_speed_scales_as_the_sixth_root_of_its_force() {
    // F = A·Δ^{3/2}: the equations of motion keep their form when the overlaps scale by λ and
    // time by λ^{-1/4}, so a wave λ^{3/2} times stronger is λ^{1/4} times faster.
    let dir = tempfile::tempdir().unwrap();
    let waves: Vec<(f64, f64)> = ["piston.velocity=-2", "piston.velocity=-10"]
        .iter()
        .enumerate()
        .map(|(k, strike)| {
            let (_, speeds, columns) = chain(&[strike], &dir.path().join(k.to_string()));
            let [first, last] = speeds.span;
            let peaks = &columns[1][first..=last];
            (peaks.iter().sum::<f64>() / peaks.len() as f64, speeds.speed)
        })
        .collect();
    let ((f_slow, v_slow), (f_fast, v_fast)) = (waves[0], waves[1]);
    // The automatic step scales with the contact time, so the two runs are the same discrete
    // system rescaled: the ratio holds to round-off (1.4e-12 measured).
    let expected = (f_fast / f_slow).powf(1.0 / 6.0);
    assert!(
        (v_fast / v_slow / expected - 1.0).abs() < 1e-10,
        "{v_fast} / {v_slow} against {expected}"
    );
}

#[test]
fn the_elastic_chain_closes_its_energy_balance_at_second_order() {
    // The error is set by the striker's impact and the wave's start, a few events: the order is
    // the least-squares slope of log error against log dt over four halvings of the step.
    let dir = tempfile::tempdir().unwrap();
    let steps: [f64; 4] = [1.4e-6, 7e-7, 3.5e-7, 1.75e-7];
    let errors: Vec<f64> = steps
        .iter()
        .enumerate()
        .map(|(k, dt)| {
            let dt = format!("run.dt={dt}");
            let (summary, _, _) = chain(&[&dt], &dir.path().join(k.to_string()));
            assert_eq!(summary.ledger.external_work, 0.0);
            summary.max_energy_error
        })
        .collect();
    let points: Vec<(f64, f64)> = steps
        .iter()
        .zip(&errors)
        .map(|(dt, e)| (dt.log2(), e.log2()))
        .collect();
    let order = slope(&points).unwrap();
    assert!(order >= 1.8, "order {order}, errors {errors:?}");
    assert!(errors[3] < 1e-4, "{errors:?}");
}

#[test]
fn a_plastic_wave_decays_to_the_yield_force_and_runs_on_at_its_elastic_speed() {
    let dir = tempfile::tempdir().unwrap();
    let (_, elastic_speeds, elastic_columns) = chain(&[], &dir.path().join("elastic"));
    let (plastic, speeds, columns) = chain(&["contact.p_pl=1e9"], &dir.path().join("plastic"));
    let yield_force = plastic.yield_force;
    // From three fifths down the column the wave carries the yield force, to 0.2 %.
    let [_, last] = speeds.span;
    let from = 3 * columns[1].len() / 5;
    for (k, &peak) in columns[1].iter().enumerate().take(last + 1).skip(from) {
        assert!(
            (peak / yield_force - 1.0).abs() < 2e-3,
            "contact {k}: {peak} N"
        );
    }
    // And runs at the elastic wave's speed scaled to that force, to 0.5 %.
    let [first, end] = elastic_speeds.span;
    let peaks = &elastic_columns[1][first..=end];
    let force = peaks.iter().sum::<f64>() / peaks.len() as f64;
    let expected = elastic_speeds.speed * (yield_force / force).powf(1.0 / 6.0);
    assert!(
        (speeds.speed_second / expected - 1.0).abs() < 5e-3,
        "{} against {expected}",
        speeds.speed_second
    );
    // The plastic flats take most of the striker's ½·m·v², m one element's mass, v = 10 m/s.
    let mass = 4.0 / 3.0 * std::f64::consts::PI * 0.01f64.powi(3) * 7.8e3;
    assert!(
        plastic.ledger.plastic > 0.8 * 0.5 * mass * 100.0,
        "{plastic:?}"
    );
}

#[test]
fn the_chain_sweep_draws_the_wave_at_every_value() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    succeed(&[
        "sweep",
        "chain-impact",
        "--quiet",
        "--set",
        "run.t_end=6e-3",
        "--out",
        out.to_str().unwrap(),
    ]);
    // Each value's line is labelled with the speed its wave was measured at.
    let svg = std::fs::read_to_string(out.join("wave-peaks.svg")).unwrap();
    for value in [
        "P_pl → ∞",
        "P_pl = 10⁹ Pa",
        "P_pl = 5·10⁸ Pa",
        "P_pl = 3·10⁸ Pa",
    ] {
        let label = svg
            .lines()
            .find(|line| line.contains(value))
            .unwrap_or_else(|| panic!("{value}"));
        assert!(label.contains(" m/s"), "{label}");
    }
    assert!(!svg.contains("no wave"));
}
