//! What a run records on request: pair histories (the paper's Fig. 3) and force chains.

use std::path::Path;
use std::process::Command;

/// Runs `small` on the reference engine into `out` with `settings` (`KEY=VALUE`), which must
/// succeed.
fn run_small(out: &Path, settings: &[&str]) {
    let mut command = Command::new(env!("CARGO_BIN_EXE_dem2d"));
    command.args(["run", "small", "--engine", "reference", "--quiet"]);
    for setting in settings {
        command.args(["--set", setting]);
    }
    let ran = command
        .args(["--out", out.to_str().unwrap()])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(
        ran.status.success(),
        "{}",
        String::from_utf8_lossy(&ran.stderr)
    );
}

#[test]
fn the_auto_pair_yields_in_several_contacts_and_its_flat_grows_between_them() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    run_small(&out, &["record.pairs=\"auto\"", "record.force_chains=true"]);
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
            yielded |= &r[8] == "3";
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

/// Runs `small` for 6e-4 s with a VTK frame every 2e-4 s in `format` into `out`.
fn frames(out: &Path, format: &str) {
    let format = format!("record.vtk_format={format}");
    run_small(
        out,
        &["run.t_end=6e-4", "record.vtk_interval=2e-4", &format],
    );
}

/// The value of `attribute` in the first tag of `xml` that has it.
fn attribute<'a>(xml: &'a str, attribute: &str) -> &'a str {
    let start = xml.find(&format!(" {attribute}=\"")).unwrap() + attribute.len() + 3;
    xml[start..].split('"').next().unwrap()
}

/// The arrays of a VTK XML file, ASCII or appended zlib-compressed binary, each by its name
/// (the points' and cells' unnamed ones by their section) as f64: a reader of our own.
fn arrays(bytes: &[u8]) -> Vec<(String, Vec<f64>)> {
    use std::io::Read;
    let marker = b"<AppendedData encoding=\"raw\">\n_";
    let (head, appended) = match bytes.windows(marker.len()).position(|w| w == marker) {
        Some(at) => (&bytes[..at], Some(&bytes[at + marker.len()..])),
        None => (bytes, None),
    };
    let xml = std::str::from_utf8(head).unwrap();
    let mut found = Vec::new();
    let mut section = "";
    for line in xml.lines() {
        for tag in ["Points", "Verts", "Lines"] {
            if line.starts_with(&format!("<{tag}>")) {
                section = tag;
            }
        }
        let Some(start) = line.find("<DataArray") else {
            continue;
        };
        let tag = &line[start..];
        let name = match tag.find(" Name=\"") {
            Some(_) => attribute(tag, "Name").to_string(),
            None => section.to_string(),
        };
        let kind = attribute(tag, "type");
        let values: Vec<f64> = match attribute(tag, "format") {
            "ascii" => {
                let body = &tag[tag.find('>').unwrap() + 1..tag.find("</DataArray>").unwrap()];
                body.split_whitespace()
                    .map(|v| v.parse().unwrap())
                    .collect()
            }
            "appended" => {
                assert!(xml.contains("compressor=\"vtkZLibDataCompressor\""));
                assert!(xml.contains("header_type=\"UInt64\""));
                let data = &appended.unwrap()[attribute(tag, "offset").parse::<usize>().unwrap()..];
                let word =
                    |k: usize| u64::from_le_bytes(data[8 * k..8 * k + 8].try_into().unwrap());
                let mut raw = Vec::new();
                if word(0) == 1 {
                    let compressed = &data[32..32 + word(3) as usize];
                    flate2::read::ZlibDecoder::new(compressed)
                        .read_to_end(&mut raw)
                        .unwrap();
                    assert_eq!(raw.len() as u64, word(1));
                } else {
                    assert_eq!(word(0), 0);
                }
                let size = if kind == "Int32" { 4 } else { 8 };
                raw.chunks(size)
                    .map(|c| match kind {
                        "Float64" => f64::from_le_bytes(c.try_into().unwrap()),
                        "Int64" => i64::from_le_bytes(c.try_into().unwrap()) as f64,
                        _ => i32::from_le_bytes(c.try_into().unwrap()) as f64,
                    })
                    .collect()
            }
            other => panic!("format {other}"),
        };
        found.push((name, values));
    }
    found
}

#[test]
fn vtk_frames_hold_every_element_and_contact_and_the_collection_their_times() {
    let dir = tempfile::tempdir().unwrap();
    let (out, text) = (dir.path().join("run"), dir.path().join("text"));
    frames(&out, "binary");
    frames(&text, "ascii");
    let pvd = std::fs::read_to_string(out.join("run.pvd")).unwrap();
    let sets: Vec<&str> = pvd.lines().filter(|l| l.starts_with("<DataSet")).collect();
    // Four frames of three parts each.
    assert_eq!(sets.len(), 12, "{pvd}");
    assert!(sets[0].contains("timestep=\"0\"") && sets[0].contains("elements_00000.vtp"));
    assert!(sets[10].contains("part=\"1\"") && sets[10].contains("contacts_00003.vtp"));
    for part in ["elements", "contacts", "box"] {
        let name = format!("vtk/{part}_00003.vtp");
        let binary = std::fs::read(out.join(&name)).unwrap();
        let ascii = std::fs::read(text.join(&name)).unwrap();
        // The compressed file holds the same numbers to the bit, and is the smaller where
        // there are many (the box's four lines are not worth a compressed block).
        if part != "box" {
            assert!(
                binary.len() < ascii.len(),
                "{part}: {} {}",
                binary.len(),
                ascii.len()
            );
        }
        assert_eq!(arrays(&binary), arrays(&ascii), "{part}");
    }
    let read =
        |part: &str| arrays(&std::fs::read(out.join(format!("vtk/{part}_00003.vtp"))).unwrap());
    let array = |arrays: &[(String, Vec<f64>)], name: &str| -> Vec<f64> {
        let names: Vec<&String> = arrays.iter().map(|(n, _)| n).collect();
        let found = arrays.iter().find(|(n, _)| n == name);
        found
            .unwrap_or_else(|| panic!("no {name} in {names:?}"))
            .1
            .clone()
    };
    let elements = read("elements");
    assert_eq!(array(&elements, "Points").len(), 3 * 500);
    assert_eq!(
        array(&elements, "id"),
        (0..500).map(f64::from).collect::<Vec<_>>()
    );
    for (name, per) in [
        ("radius", 1),
        ("velocity", 3),
        ("angle", 1),
        ("spin", 1),
        ("force", 3),
    ] {
        assert_eq!(array(&elements, name).len(), per * 500, "{name}");
    }
    let contacts = read("contacts");
    let forces = array(&contacts, "normal_force");
    assert!(forces.len() > 100 && forces.iter().all(|f| *f > 0.0));
    for name in [
        "i",
        "j",
        "shear_force",
        "approach",
        "max_approach",
        "residual_approach",
        "branch",
    ] {
        assert_eq!(array(&contacts, name).len(), forces.len(), "{name}");
    }
    assert_eq!(array(&contacts, "connectivity").len(), 2 * forces.len());
    let planes = read("box");
    assert_eq!(array(&planes, "plane"), [0.0, 1.0, 2.0, 3.0]);
    let corners = array(&planes, "Points");
    assert_eq!(
        corners[10], corners[7],
        "the piston's face at the top corners"
    );
    let last = std::fs::read_to_string(text.join("vtk/elements_00003.vtp")).unwrap();
    assert!(
        !last.contains("normal_force"),
        "no contact array among the elements"
    );
    // A later run without frames leaves none of these behind.
    run_small(&out, &["run.t_end=1e-4"]);
    assert!(!out.join("vtk").exists() && !out.join("run.pvd").exists());
}

#[test]
fn pair_histories_thin_out_and_leave_their_figures_on_request() {
    let dir = tempfile::tempdir().unwrap();
    let (every, thinned) = (dir.path().join("every"), dir.path().join("thinned"));
    let pairs = "record.pairs=[[0, 1], [2, 3]]";
    run_small(&every, &["run.t_end=2e-4", pairs]);
    let dt: f64 = {
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(every.join("summary.json")).unwrap())
                .unwrap();
        summary["dt"].as_f64().unwrap()
    };
    let interval = format!("record.pair_interval={:e}", 10.0 * dt);
    run_small(
        &thinned,
        &[
            "run.t_end=2e-4",
            pairs,
            &interval,
            "record.pair_figures=false",
        ],
    );
    let rows = |dir: &Path| -> Vec<Vec<String>> {
        csv::Reader::from_path(dir.join("pairs.csv"))
            .unwrap()
            .records()
            .map(|r| r.unwrap().iter().map(String::from).collect())
            .collect()
    };
    let (all, some) = (rows(&every), rows(&thinned));
    // Two pairs a row: every tenth step's rows are those of the run that records every step.
    assert_eq!(some.len(), 2 * (all.len() / 2 / 10));
    for (k, row) in some.iter().enumerate() {
        // Row k is pair k % 2 at step 10 (k/2 + 1); the full history has a row per pair from
        // step 1.
        let step = 10 * (k / 2 + 1);
        assert_eq!(row, &all[2 * (step - 1) + k % 2]);
    }
    assert!(every.join("pair-0-1.svg").exists() && every.join("pair-2-3.svg").exists());
    assert!(!thinned.join("pair-0-1.svg").exists());
    // Numbers in shortest e-notation when small, as in timeseries.csv; branches by code.
    assert!(
        all.iter().all(|r| !r[3].starts_with("0.0000")),
        "{:?}",
        all[0]
    );
    assert!(all
        .iter()
        .all(|r| ["0", "1", "2", "3"].contains(&r[8].as_str())));
}

#[test]
fn dumps_hold_every_element_and_pressing_pair_as_the_frames_do() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    run_small(
        &out,
        &[
            "run.t_end=6e-4",
            "record.dump_interval=2e-4",
            "record.vtk_interval=2e-4",
            "record.vtk_format=ascii",
        ],
    );
    let read = |name: &str| -> (Vec<String>, Vec<Vec<String>>) {
        let mut reader = csv::Reader::from_path(out.join("dumps").join(name)).unwrap();
        let header = reader.headers().unwrap().iter().map(String::from).collect();
        let rows = reader
            .records()
            .map(|r| r.unwrap().iter().map(String::from).collect())
            .collect();
        (header, rows)
    };
    let (_, index) = read("index.csv");
    assert_eq!(index.len(), 4);
    assert_eq!(index[3][2], "elements_00003.csv");
    let (header, elements) = read("elements_00003.csv");
    assert_eq!(
        header,
        [
            "id",
            "x",
            "y",
            "radius",
            "vx",
            "vy",
            "angle",
            "spin",
            "fx",
            "fy",
            "torque",
            "stress_xx",
            "stress_yy",
            "stress_xy"
        ]
    );
    assert_eq!(elements.len(), 500);
    // Under the piston's load most elements are pressed: σ_yy > 0 (compression positive).
    let pressed = elements
        .iter()
        .filter(|row| row[12].parse::<f64>().unwrap() > 0.0)
        .count();
    assert!(pressed > 250, "{pressed} of 500 elements pressed");
    let (header, contacts) = read("contacts_00003.csv");
    assert_eq!(header[..3], ["i", "j", "normal_force"]);
    assert!(contacts.len() > 100);
    assert!(contacts.iter().all(|c| c[2].parse::<f64>().unwrap() > 0.0));
    // The same state as the VTK frame of that time: its elements' centres, its pairs.
    let frame = arrays(&std::fs::read(out.join("vtk/elements_00003.vtp")).unwrap());
    let points = &frame.iter().find(|(n, _)| n == "Points").unwrap().1;
    for (k, row) in elements.iter().enumerate() {
        assert_eq!(row[1].parse::<f64>().unwrap(), points[3 * k]);
        assert_eq!(row[2].parse::<f64>().unwrap(), points[3 * k + 1]);
    }
    let lines = arrays(&std::fs::read(out.join("vtk/contacts_00003.vtp")).unwrap());
    let forces = &lines.iter().find(|(n, _)| n == "normal_force").unwrap().1;
    assert_eq!(forces.len(), contacts.len());
}
