//! The golden baseline: the time series of `small` under every variant of the paper's law the
//! scene can turn on, and under each peer law, on both engines; the force and torque on every
//! element of a 100-element scene and its ledger after its last step, for every variant and
//! law, in one file (`forces.txt`); binary collisions. Each is compared to the bit with the
//! files in `tests/golden/`.
//! It is the net under restructuring (issue 18): a change that moves one bit of what the law
//! computes fails here, naming the variant, the engine and the first row that differs.
//!
//! The files were written by this test from the code at the commit that added them; after a
//! change that is meant to move the numbers (a new reading of an equation, a fixed bug), write
//! them again with `DEM2D_BLESS=1 cargo test --release --test golden` and say why in the commit.

mod common;

use std::path::{Path, PathBuf};

use common::resolved;
use dem2d::engine::ledger::{columns, Extra};
use dem2d::engine::Core;
use dem2d::output::observers::run_folder;
use dem2d::run::interrupt::Cancel;
use dem2d::run::{run, Observer, OutputError};
use dem2d::scene::Scene;
use dem2d::studies::collide::{Collider, Impact};

/// The law's variants: what the scene turns on or off; and the other laws.
const VARIANTS: [(&str, &[&str]); 10] = [
    ("full-law", &[]),
    ("elastic", &["contact.p_pl=inf"]),
    ("frictionless", &["contact.friction=0"]),
    ("hertz-only", &["contact.p_pl=inf", "contact.friction=0"]),
    ("no-memory", &["contact.memory=false"]),
    ("wall-friction", &["walls.friction=0.3"]),
    ("discs", &["material.shape=\"disc\""]),
    ("thornton-ning", &["contact.law=\"thornton_ning\""]),
    ("walton-braun", &["contact.law=\"walton_braun\""]),
    (
        "viscoelastic-hertz",
        &["contact.law=\"viscoelastic_hertz\""],
    ),
];

/// Where the golden files are.
fn golden(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(name)
}

/// `text` is the golden file `name`'s (or becomes it, with `DEM2D_BLESS` set); else the first
/// line that differs.
fn check(name: &str, what: &str, text: &str) -> Result<(), String> {
    let path = golden(name);
    if std::env::var_os("DEM2D_BLESS").is_some() {
        std::fs::write(&path, text).unwrap();
        return Ok(());
    }
    let expected = std::fs::read_to_string(&path).map_err(|e| format!("{name}: {e}"))?;
    if expected == text {
        return Ok(());
    }
    let line = expected
        .lines()
        .zip(text.lines())
        .position(|(a, b)| a != b)
        .map_or("the length".to_string(), |k| format!("line {}", k + 1));
    Err(format!("{what}: {line} differs from {}", path.display()))
}

/// The series of `small` to 3 ms, a row every 0.1 ms, with `variant` and `settings`.
fn series(variant: &[&str], settings: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let mut all = vec!["run.record_interval=1e-4"];
    all.extend_from_slice(variant);
    all.extend_from_slice(settings);
    let summary = run_folder(
        &resolved("small", &all),
        dir.path(),
        false,
        &mut [],
        &Cancel::new(),
    )
    .unwrap();
    assert!(summary.stop_reason.completed(), "{all:?}");
    std::fs::read_to_string(dir.path().join("timeseries.csv")).unwrap()
}

#[test]
fn every_variant_of_the_law_gives_the_golden_series_on_both_engines() {
    let engines: [(&str, &[&str]); 3] = [
        ("reference", &["run.engine=\"reference\"", "run.threads=1"]),
        ("rapier", &["run.engine=\"rapier\"", "run.threads=1"]),
        (
            "reference on 2 threads",
            &["run.engine=\"reference\"", "run.threads=2"],
        ),
    ];
    let mut failures = Vec::new();
    for (name, variant) in VARIANTS {
        for (engine, settings) in engines {
            let text = series(variant, settings);
            let what = format!("{name} on {engine}");
            failures.extend(check(&format!("{name}.csv"), &what, &text).err());
            if std::env::var_os("DEM2D_BLESS").is_some() {
                break;
            }
        }
    }
    // Rapier stepping its own bodies: the same physics, its own rounding.
    let text = series(
        &[],
        &[
            "run.engine=\"rapier\"",
            "run.rapier_pipeline=\"every_step\"",
        ],
    );
    failures.extend(check("full-law-every-step.csv", "every-step pipeline", &text).err());
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// What the last step left: every element's force and torque, and the ledger, each f64 as Rust
/// writes it (the shortest text that reads back to the same bits).
#[derive(Default)]
struct LastForces(String);

impl Observer for LastForces {
    fn step(&mut self, core: &Core) -> Result<(), OutputError> {
        let mut text = format!("step {}\n", core.steps());
        let ledger = core.ledger();
        for column in columns(Extra::of(&ledger)) {
            text += &format!("{} {:?}\n", column.name, (column.value)(&ledger));
        }
        for k in 0..core.len() {
            let [fx, fy] = core.force(k);
            text += &format!("{k} {fx:?} {fy:?} {:?}\n", core.torque(k));
        }
        self.0 = text;
        Ok(())
    }
}

#[test]
fn every_variant_of_the_law_gives_the_golden_forces_torques_and_ledger() {
    // 100 elements, 10 across, loaded into the plastic range: f0 keeps `small`'s load per width.
    let scene = [
        "packing.count=100",
        "packing.width=0.2",
        "piston.f0=2e4",
        "run.t_end=1.5e-3",
        "run.engine=\"reference\"",
        "run.threads=1",
    ];
    let mut text = String::new();
    for (name, variant) in VARIANTS {
        let mut all = scene.to_vec();
        all.extend_from_slice(variant);
        let mut last = LastForces::default();
        let summary = run(&resolved("small", &all), &mut [&mut last]).unwrap();
        assert!(summary.stop_reason.completed(), "{name}");
        text += &format!("# {name}: {}\n{}", variant.join(" "), last.0);
    }
    check("forces.txt", "forces, torques and ledger", &text).unwrap();
}

#[test]
fn binary_collisions_give_the_golden_reports() {
    // Plastic, frictional impacts: head-on, oblique with spin, and again with the memory.
    let scene = Scene::with_overrides(&[
        "material.youngs_modulus=2e11".into(),
        "contact.p_pl=1e9".into(),
        "run.engine=\"reference\"".into(),
    ])
    .unwrap();
    let mut lines = Vec::new();
    for (speed, angle_degrees, spin) in [(5.0, 0.0, 0.0), (10.0, 30.0, 5.0)] {
        let impact = Impact {
            speed,
            angle_degrees,
            spin,
        };
        let mut collider = Collider::new(&scene, impact).unwrap();
        for _ in 0..2 {
            let report = collider.collide(None).unwrap();
            lines.push(serde_json::to_string(&report).unwrap());
        }
    }
    let text = lines.join("\n") + "\n";
    check("collisions.jsonl", "binary collisions", &text).unwrap();
    // The peers' laws: one oblique impact with spin each.
    let mut lines = Vec::new();
    for law in ["thornton_ning", "walton_braun", "viscoelastic_hertz"] {
        let scene = Scene::with_overrides(&[
            "material.youngs_modulus=2e11".into(),
            format!("contact.law=\"{law}\""),
            "run.engine=\"reference\"".into(),
        ])
        .unwrap();
        let impact = Impact {
            speed: 5.0,
            angle_degrees: 30.0,
            spin: 5.0,
        };
        let report = Collider::new(&scene, impact)
            .unwrap()
            .collide(None)
            .unwrap();
        lines.push(serde_json::to_string(&report).unwrap());
    }
    let text = lines.join("\n") + "\n";
    check(
        "peer-collisions.jsonl",
        "binary collisions of the peers' laws",
        &text,
    )
    .unwrap();
}
