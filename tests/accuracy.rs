//! `run.accuracy` keeps its promises on every named experiment and on pulses far shorter than
//! the paper's (issue 23): the automatic step resolves the drive as well as the contacts.

mod common;

use std::path::Path;

use common::resolved;
use dem2d::run::run;
use dem2d::scene::experiments;

const ACCURACIES: [(&str, f64); 3] = [("fast", 0.4), ("default", 0.05), ("fine", 0.025)];

#[test]
fn every_named_experiment_steps_at_its_accuracys_fraction_of_the_stability_estimate() {
    // The pulse bound t_max/200 never sets the step of a named experiment: their runs are the
    // bits they were before it.
    for (name, _) in experiments() {
        for (accuracy, fraction) in ACCURACIES {
            let prepared = resolved(&name, &[&format!("run.accuracy=\"{accuracy}\"")]);
            let expected = format!("auto: {fraction} × the stability estimate");
            assert!(
                prepared.dt_reason.starts_with(&expected),
                "{name} at {accuracy}: {}",
                prepared.dt_reason
            );
            let per_pulse = prepared.scene.piston.t_max / prepared.dt;
            assert!(per_pulse > 300.0, "{name} at {accuracy}: {per_pulse}");
        }
    }
}

#[test]
fn fast_keeps_its_energy_error_or_says_it_did_not_on_every_named_experiment() {
    // Measured: 2.9e-4 (paper-flat) to 6.7e-4 (paper-steel), and 1.03e-3 on paper-literal's
    // first packing (0.70-0.87e-3 on its next three): that run carries the warning.
    for (name, _) in experiments() {
        let prepared = resolved(
            &name,
            &["run.accuracy=\"fast\"", "run.engine=\"reference\""],
        );
        let summary = run(&prepared, &mut []).unwrap();
        assert!(summary.stop_reason.completed(), "{name}: {summary:?}");
        let kept = summary.max_energy_error < 1e-3;
        assert_eq!(summary.warnings.is_empty(), kept, "{name}: {summary:?}");
        if !kept {
            assert!(summary.warnings[0].contains("run.accuracy = \"fast\""));
        }
    }
}

#[test]
fn a_short_pulse_is_resolved_at_every_accuracy() {
    // A 10 µs pulse, a 200th of the paper's: the stability estimate alone would give it 2 steps
    // at "fast" (measured before: exit 3 after 2 steps), 21 at "default".
    let mut errors = Vec::new();
    for (accuracy, _) in ACCURACIES {
        let prepared = resolved(
            "small",
            &[
                &format!("run.accuracy=\"{accuracy}\""),
                "run.engine=\"reference\"",
                "piston.t_max=1e-5",
                "run.t_end=5e-5",
            ],
        );
        let steps_per_pulse = (1e-5 / prepared.dt).round();
        let expected = if accuracy == "fine" { 400.0 } else { 200.0 };
        assert_eq!(steps_per_pulse, expected, "{accuracy}");
        assert!(prepared.dt_reason.contains("piston.t_max/"), "{accuracy}");
        let summary = run(&prepared, &mut []).unwrap();
        assert!(summary.stop_reason.completed(), "{accuracy}: {summary:?}");
        assert!(summary.ledger.external_work > 0.0);
        errors.push(summary.max_energy_error);
    }
    assert!(errors.iter().all(|&e| e < 1e-3), "{errors:?}");
    // Second order: twice the steps, a quarter of the error (measured 2.5e-5 and 6.2e-6).
    let ratio = errors[1] / errors[2];
    assert!((3.5..4.5).contains(&ratio), "{errors:?}");
}

#[test]
fn a_pulse_between_two_steps_is_refused_or_resolved() {
    // A 1 ns pulse fell between two steps: W_ext 0 and exit 0. The automatic step now gives it
    // 200 steps; a given step that gives it fewer than 20 is refused, naming both keys.
    let prepared = resolved("small", &["piston.t_max=1e-9"]);
    assert_eq!((1e-9 / prepared.dt).round(), 200.0);
    common::assert_bad_input(
        &[
            "run",
            "small",
            "--set",
            "piston.t_max=1e-5",
            "--set",
            "run.dt=9e-7",
            "--out",
            Path::new("/nonexistent/run").to_str().unwrap(),
        ],
        &["run.dt", "piston.t_max", "20"],
    );
}
