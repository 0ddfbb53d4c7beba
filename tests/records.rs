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

#[test]
fn vtk_frames_hold_every_element_and_contact_and_the_collection_their_times() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let ran = Command::new(env!("CARGO_BIN_EXE_dem2d"))
        .args(["run", "small", "--engine", "reference", "--quiet"])
        .args([
            "--set",
            "run.t_end=6e-4",
            "--set",
            "record.vtk_interval=2e-4",
        ])
        .args(["--out", out.to_str().unwrap()])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(
        ran.status.success(),
        "{}",
        String::from_utf8_lossy(&ran.stderr)
    );
    let pvd = std::fs::read_to_string(out.join("run.pvd")).unwrap();
    let frames: Vec<&str> = pvd.lines().filter(|l| l.starts_with("<DataSet")).collect();
    assert_eq!(frames.len(), 4, "{pvd}");
    assert!(frames[0].contains("timestep=\"0\"") && frames[3].contains("frame_00003.vtp"));
    let last = std::fs::read_to_string(out.join("vtk/frame_00003.vtp")).unwrap();
    let count = |attribute: &str| -> usize {
        let start = last.find(&format!("{attribute}=\"")).unwrap() + attribute.len() + 2;
        last[start..].split('"').next().unwrap().parse().unwrap()
    };
    let (points, lines) = (count("NumberOfPoints"), count("NumberOfLines"));
    assert_eq!(points, 500);
    assert!(lines > 100, "{lines}");
    let array = |name: &str| -> usize {
        let start = last.find(&format!("Name=\"{name}\"")).unwrap();
        let body = &last[start..];
        let open = body.find('>').unwrap() + 1;
        let close = body.find("</DataArray>").unwrap();
        body[open..close].split_whitespace().count()
    };
    assert_eq!(array("velocity"), 3 * points);
    assert_eq!(array("normal_force"), points + lines);
    // A later run without frames leaves none of these behind.
    let again = Command::new(env!("CARGO_BIN_EXE_dem2d"))
        .args([
            "run",
            "small",
            "--quiet",
            "--set",
            "run.t_end=1e-4",
            "--out",
            out.to_str().unwrap(),
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(again.status.success());
    assert!(!out.join("vtk").exists() && !out.join("run.pvd").exists());
}
