//! What a run records on request: pair histories (the paper's Fig. 3) and force chains.

use std::process::Command;

#[test]
fn the_auto_pair_yields_in_several_contacts_and_its_flat_grows_between_them() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let status = Command::new(env!("CARGO_BIN_EXE_dem2d"))
        .args(["run", "small", "--engine", "reference", "--quiet"])
        .args([
            "--set",
            "record.pairs=\"auto\"",
            "--set",
            "record.force_chains=true",
        ])
        .args(["--out", out.to_str().unwrap()])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    // The resolved scene names the pair the first run chose.
    let scene: toml::Table =
        toml::from_str(&std::fs::read_to_string(out.join("scene.toml")).unwrap()).unwrap();
    let pair = scene["record"]["pairs"].as_array().unwrap()[0]
        .as_array()
        .unwrap();
    let (i, j) = (pair[0].as_integer().unwrap(), pair[1].as_integer().unwrap());
    assert!(out.join(format!("pair-{i}-{j}.svg")).exists());
    let svg = std::fs::read_to_string(out.join("forces.svg")).unwrap();
    assert!(svg.contains("plastic branch"));

    // δ_k at the end of every contact (F_n > 0) in which the pair went plastic.
    let mut reader = csv::Reader::from_path(out.join("pairs.csv")).unwrap();
    let mut flats = Vec::new();
    let (mut pressing, mut yielded, mut residual) = (false, false, 0.0);
    for record in reader.records() {
        let r = record.unwrap();
        let force: f64 = r[4].parse().unwrap();
        if force > 0.0 {
            pressing = true;
            yielded |= &r[8] == "plastic";
            residual = r[7].parse().unwrap();
        } else if pressing {
            if yielded {
                flats.push(residual);
            }
            (pressing, yielded) = (false, false);
        }
    }
    assert!(flats.len() >= 2, "{flats:?}");
    assert!(flats[0] > 0.0 && flats[1] > flats[0], "{flats:?}");
}
