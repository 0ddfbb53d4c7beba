//! The command line as a user meets it: output shape, exit codes, one-line errors.

mod common;

use common::{assert_bad_input, dem2d};

#[test]
fn collide_prints_one_json_object_per_collision() {
    let out = dem2d(&[
        "collide",
        "--v0",
        "10",
        "--repeat",
        "2",
        "--set",
        "contact.p_pl=1e9",
        "--set",
        "material.youngs_modulus=2e11",
    ]);
    assert!(out.status.success());
    let stdout = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 2);
    for (k, line) in lines.iter().enumerate() {
        let report: serde_json::Value = serde_json::from_str(line).unwrap();
        assert_eq!(report["collision"], k + 1);
        for key in [
            "restitution",
            "tangential_restitution",
            "max_approach",
            "residual_approach",
            "contact_time",
            "max_force",
            "plastic_energy",
            "friction_energy",
            "energy_error",
            "spin_after",
            "dt",
            "steps",
        ] {
            assert!(report.get(key).is_some(), "missing {key}");
        }
    }
}

#[test]
fn bad_collide_input_exits_2_naming_the_key_and_range() {
    assert_bad_input(&["collide", "--v0", "0"], &["--v0"]);
    assert_bad_input(&["collide", "--v0", "-3"], &["> 0"]);
    assert_bad_input(&["collide", "--v0", "nan"], &["--v0"]);
    assert_bad_input(&["collide", "--v0", "1", "--angle", "90"], &["[0, 90)"]);
    assert_bad_input(&["collide", "--v0", "1", "--angle", "-1"], &["--angle"]);
    assert_bad_input(&["collide", "--v0", "1", "--spin", "inf"], &["--spin"]);
    assert_bad_input(&["collide", "--v0", "abc"], &["--v0"]);
    assert_bad_input(&["collide", "--v0", "1", "--repeat", "0"], &["--repeat"]);
    for (setting, key) in [
        ("material.radius=0", "material.radius"),
        ("material.youngs_modulus=-2e11", "material.youngs_modulus"),
        ("material.density=0", "material.density"),
        ("material.poisson_ratio=0.5", "material.poisson_ratio"),
        ("material.poisson_ratio=-1", "(-1, 0.5)"),
        ("contact.unknown=1", "unknown"),
        ("contact.p_pl=soft", "p_pl"),
        ("material.radius=big", "material.radius"),
        ("run.dt=-1", "run.dt"),
        ("run.dt=1e-3", "stability"),
        ("nokey", "KEY=VALUE"),
    ] {
        assert_bad_input(&["collide", "--v0", "1", "--set", setting], &[key]);
    }
}
