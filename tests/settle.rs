//! The settling phase (`[settle]`, docs/model.md §17): a packing of enough friction comes to
//! rest under its weight and stays at rest once the run starts, on either engine to the bit;
//! one that does not settle says so; a settle without gravity is refused.

mod common;

use common::{assert_bad_input, completed};

/// `small` under gravity, unloaded, with `settings`: the summary of a run of 2 ms.
fn at_rest(settings: &[&str]) -> dem2d::run::Summary {
    at_rest_in(settings, tempfile::tempdir().unwrap().path())
}

/// [`at_rest`], run into `dir`.
fn at_rest_in(settings: &[&str], dir: &std::path::Path) -> dem2d::run::Summary {
    let mut keys = vec![
        "gravity=[0,-9.81]",
        "contact.friction=0.5",
        "walls.friction=0.5",
        "piston.f0=0",
        "run.t_end=2e-3",
        "run.engine=\"reference\"",
    ];
    keys.extend_from_slice(settings);
    completed("small", &keys, dir)
}

#[test]
fn a_settled_packing_rests_under_its_weight() {
    let settled = at_rest(&["settle.time=0.1"]);
    let report = settled.settle.as_ref().expect("a settle ran");
    assert!(
        report.settled && report.unbalanced_ratio < 1e-3,
        "{report:?}"
    );
    assert!(report.time < 0.1 && report.top_drop > 0.0, "{report:?}");
    assert!(settled.warnings.is_empty(), "{:?}", settled.warnings);
    // The geometric packing falls into its contacts when the run starts; the settled one
    // barely moves: its kinetic energy after 2 ms is a small part of the unsettled one's.
    let unsettled = at_rest(&[]);
    assert!(unsettled.settle.is_none());
    let (moving, resting) = (unsettled.ledger.kinetic, settled.ledger.kinetic);
    assert!(resting < 1e-2 * moving, "{resting} against {moving}");
    assert!(
        settled.max_energy_error < 1e-4,
        "{}",
        settled.max_energy_error
    );
}

#[test]
fn a_packing_that_does_not_settle_says_so() {
    let summary = at_rest(&["settle.time=1e-4"]);
    assert!(!summary.settle.as_ref().unwrap().settled);
    assert!(
        summary.warnings.iter().any(|w| w.contains("settle.time")),
        "{:?}",
        summary.warnings
    );
}

#[test]
fn a_settle_needs_gravity_and_its_ranges() {
    assert_bad_input(
        &["run", "small", "--set", "settle.time=0.01"],
        &["settle.time", "gravity"],
    );
    assert_bad_input(
        &[
            "run",
            "small",
            "--set",
            "gravity=[0,-9.81]",
            "--set",
            "settle.damping=1.5",
        ],
        &["settle.damping", "(0, 1)"],
    );
}

#[test]
fn both_engines_start_from_the_same_settled_packing_to_the_bit() {
    // The settle runs on the reference engine; each engine then seeds its contacts from it.
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("reference"), dir.path().join("rapier"));
    let settle = "settle.time=0.1";
    at_rest_in(&[settle], &a);
    at_rest_in(&[settle, "run.engine=\"rapier\""], &b);
    let series = |dir: &std::path::Path| std::fs::read(dir.join("timeseries.csv")).unwrap();
    assert!(
        series(&a) == series(&b),
        "timeseries.csv differs between the engines"
    );
}
