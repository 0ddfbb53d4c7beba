//! `dem2d run` and `dem2d list` as a user meets them: files, exit codes, one-line errors.

mod common;

use common::{assert_bad_input, dem2d};

use std::path::Path;
use std::process::Command;

fn out_dir(dir: &tempfile::TempDir) -> String {
    dir.path().join("run").to_str().unwrap().to_string()
}

#[test]
fn list_names_every_experiment_with_a_description() {
    let out = dem2d(&["list"]);
    assert!(out.status.success());
    let stdout = String::from_utf8(out.stdout).unwrap();
    for name in ["paper-literal", "paper-steel", "small"] {
        let line = stdout.lines().find(|l| l.starts_with(name)).unwrap();
        assert!(line.len() > name.len() + 10, "{line}");
    }
}

#[test]
fn run_writes_scene_timeseries_and_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = out_dir(&dir);
    let result = dem2d(&[
        "run",
        "small",
        "--quiet",
        "--set",
        "run.t_end=5e-4",
        "--out",
        &out,
    ]);
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let out = Path::new(&out);
    let scene = std::fs::read_to_string(out.join("scene.toml")).unwrap();
    assert!(scene.contains("t_end = 0.0005") && !scene.contains("\"auto\"\ndt"));
    let mut rows = csv::Reader::from_path(out.join("timeseries.csv")).unwrap();
    let header: Vec<String> = rows.headers().unwrap().iter().map(String::from).collect();
    for column in [
        "t",
        "strain",
        "pressure",
        "applied_pressure",
        "piston_y",
        "E_k",
        "E_r",
        "E_p",
        "E_pl",
        "E_d",
        "E_pis",
        "E_total",
        "W_ext",
        "energy_error",
        "contacts",
        "plastic_contacts",
    ] {
        assert!(header.contains(&column.to_string()), "missing {column}");
    }
    assert!(rows.records().count() > 100);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "engine",
        "steps",
        "dt",
        "wall_seconds",
        "particle_steps_per_second",
        "peak_pressure",
        "strain_at_peak",
        "max_strain",
        "residual_strain",
        "energies",
        "max_energy_error",
        "plastic_pair_fraction",
        "max_approach_over_r",
        "stop_reason",
    ] {
        assert!(summary.get(key).is_some(), "missing {key}");
    }
    assert_eq!(summary["stop_reason"], "completed");
    for figure in ["deformation.svg", "energies.svg"] {
        let svg = std::fs::read_to_string(out.join(figure)).unwrap();
        assert!(
            svg.contains("<svg") && svg.contains("<polyline"),
            "{figure}"
        );
    }
}

#[test]
fn bad_scenes_exit_2_naming_file_key_and_range() {
    let dir = tempfile::tempdir().unwrap();
    let out = out_dir(&dir);
    let run = |extra: &[&str]| {
        let mut args = vec!["run", "small", "--quiet", "--out", &out];
        args.extend_from_slice(extra);
        args.iter().map(|s| s.to_string()).collect::<Vec<_>>()
    };
    let cases: &[(&[&str], &[&str])] = &[
        (&["--set", "packing.colour=1"], &["unknown key", "colour"]),
        (&["--set", "packing.count=many"], &["packing.count"]),
        (&["--set", "packing.width=0"], &["packing.width", "> 0"]),
        (&["--set", "material.radius=-0.01"], &["material.radius"]),
        (&["--set", "piston.t_max=0"], &["piston.t_max"]),
        (&["--set", "packing.height=0.2"], &["packing.count", "0.2"]),
        (&["--set", "run.dt=1e-4"], &["run.dt", "stability"]),
    ];
    for (extra, names) in cases {
        let args = run(extra);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        assert_bad_input(&args, names);
    }
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "version = 1\n[material]\nradius = \"small\"\n").unwrap();
    let bad = bad.to_str().unwrap().to_string();
    assert_bad_input(
        &["run", &bad, "--quiet", "--out", &out],
        &["bad.toml", "material.radius"],
    );
    assert_bad_input(
        &["run", "no-such-scene", "--quiet"],
        &["no-such-scene", "cannot read"],
    );
    let overlapping = dir.path().join("overlap.csv");
    std::fs::write(&overlapping, "x,y\n0.05,0.01\n0.06,0.01\n").unwrap();
    let file = format!("packing.file=\"{}\"", overlapping.display());
    let args = run(&[
        "--set",
        "packing.kind=file",
        "--set",
        &file,
        "--set",
        "packing.count=2",
    ]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    assert_bad_input(&args, &["overlap.csv", "line 2 and line 3"]);
}

#[test]
fn an_unstable_run_exits_3_and_leaves_its_rows_readable() {
    let dir = tempfile::tempdir().unwrap();
    let out = out_dir(&dir);
    let result = dem2d(&[
        "run",
        "small",
        "--quiet",
        "--out",
        &out,
        "--set",
        "run.max_approach_over_r=0.005",
    ]);
    assert_eq!(result.status.code(), Some(3));
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(stderr.contains("max_approach_over_r"), "{stderr}");
    let out = Path::new(&out);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(summary["stop_reason"]
        .as_str()
        .unwrap()
        .starts_with("unstable"));
    let mut reader = csv::Reader::from_path(out.join("timeseries.csv")).unwrap();
    let width = reader.headers().unwrap().len();
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert!(rows.len() > 10);
    assert!(rows.iter().all(|r| r.len() == width));
    assert!(out.join("deformation.svg").exists());
}

#[test]
fn bench_reports_the_rate_and_every_phase_of_both_engines() {
    for engine in ["reference", "rapier"] {
        let out = dem2d(&[
            "bench", "--engine", engine, "--count", "300", "--steps", "50",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(report["engine"], engine);
        assert_eq!(report["elements"], 300);
        assert_eq!(report["steps"], 50);
        assert_eq!(report["stop_reason"], "completed");
        assert!(report["particle_steps_per_second"].as_f64().unwrap() > 0.0);
        let phases = report["phases"].as_object().unwrap();
        let names = ["candidates", "checks", "integration", "pairs", "walls"];
        assert_eq!(phases.keys().collect::<Vec<_>>(), names);
        // The phases are laps of one clock inside the stepping: together they cannot exceed it.
        let phased: f64 = phases
            .values()
            .map(|p| p["seconds"].as_f64().unwrap())
            .sum();
        let wall = report["wall_seconds"].as_f64().unwrap();
        assert!(phased > 0.0 && phased <= wall, "{phased} of {wall}");
    }
    assert_bad_input(&["bench", "--count", "1"], &["--count"]);
}

#[test]
fn bench_divides_a_step_into_the_threads_shared_jobs_and_the_serial_rest() {
    for threads in ["1", "2"] {
        let out = dem2d(&[
            "bench",
            "--engine",
            "reference",
            "--count",
            "3000",
            "--steps",
            "20",
            "--threads",
            threads,
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let [step, shared, serial] = ["seconds_per_step", "shared_per_step", "serial_per_step"]
            .map(|key| report[key].as_f64().unwrap());
        assert!((shared + serial - step).abs() <= 1e-12 * step, "{report}");
        if threads == "1" {
            assert_eq!(shared, 0.0);
        } else {
            assert!(shared > 0.0 && serial > 0.0, "{report}");
        }
    }
}

#[test]
fn a_written_packing_reruns_the_generated_one_to_the_last_bit() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("small.csv");
    let out = dem2d(&["packing", "small", "--out", csv.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (generated, from_file) = (dir.path().join("a"), dir.path().join("b"));
    let short = "run.t_end=3e-4";
    let file = format!("packing.file=\"{}\"", csv.display());
    for (folder, extra) in [
        (&generated, vec![]),
        (&from_file, vec!["packing.kind=\"file\"", &file]),
    ] {
        let mut args = vec![
            "run",
            "small",
            "--quiet",
            "--set",
            short,
            "--out",
            folder.to_str().unwrap(),
        ];
        for setting in &extra {
            args.extend(["--set", setting]);
        }
        assert!(dem2d(&args).status.success(), "{args:?}");
    }
    assert_eq!(
        std::fs::read(generated.join("timeseries.csv")).unwrap(),
        std::fs::read(from_file.join("timeseries.csv")).unwrap()
    );
}

#[test]
fn a_packing_file_launches_its_velocities_and_refuses_columns_it_does_not_have() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("small.csv");
    let written = dem2d(&["packing", "small", "--out", csv.to_str().unwrap()]);
    assert!(written.status.success());
    let text = std::fs::read_to_string(&csv).unwrap();
    let with_columns = |header: &str, cells: &str| -> String {
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("x,y"));
        let mut out = format!("x,y,{header}\n");
        for line in lines {
            out.push_str(&format!("{line},{cells}\n"));
        }
        out
    };
    let moving = dir.path().join("moving.csv");
    std::fs::write(&moving, with_columns("id,radius,vx,omega", "7,0.01,0.5,3")).unwrap();
    let file = |path: &Path| format!("packing.file=\"{}\"", path.display());
    for engine in ["rapier", "reference"] {
        let out = dir.path().join(engine);
        let engine = format!("run.engine=\"{engine}\"");
        let moving = file(&moving);
        let args = [
            "run",
            "small",
            "--quiet",
            "--set",
            "packing.kind=\"file\"",
            "--set",
            &moving,
            "--set",
            "run.t_end=1e-5",
            "--set",
            &engine,
            "--out",
            out.to_str().unwrap(),
        ];
        let ran = dem2d(&args);
        assert!(
            ran.status.success(),
            "{}",
            String::from_utf8_lossy(&ran.stderr)
        );
        // The first row: E_k = N m v²/2 and E_r = N I ω²/2, spheres of r = 0.01 m, ρ = 7800.
        let mut reader = csv::Reader::from_path(out.join("timeseries.csv")).unwrap();
        let header = reader.headers().unwrap().clone();
        let first = reader.records().next().unwrap().unwrap();
        let cell = |name: &str| -> f64 {
            first[header.iter().position(|h| h == name).unwrap()]
                .parse()
                .unwrap()
        };
        let mass = 4.0 / 3.0 * std::f64::consts::PI * 0.01f64.powi(3) * 7.8e3;
        let inertia = 0.4 * mass * 0.01 * 0.01;
        let (kinetic, rotational) = (500.0 * mass * 0.25 / 2.0, 500.0 * inertia * 9.0 / 2.0);
        assert!(
            (cell("E_k") - kinetic).abs() <= 1e-12 * kinetic,
            "{}",
            cell("E_k")
        );
        assert!(
            (cell("E_r") - rotational).abs() <= 1e-12 * rotational,
            "{}",
            cell("E_r")
        );
    }
    // A column a packing file does not have, or a radius no element can have (a radius of its
    // own is a polydisperse packing: tests/polydisperse.rs).
    let odd = dir.path().join("odd.csv");
    std::fs::write(&odd, with_columns("vz", "1")).unwrap();
    let odd = file(&odd);
    assert_bad_input(
        &[
            "run",
            "small",
            "--set",
            "packing.kind=\"file\"",
            "--set",
            &odd,
        ],
        &["odd.csv", "packing.file", "`vz`", "vx, vy, omega"],
    );
    let wide = dir.path().join("wide.csv");
    std::fs::write(&wide, with_columns("radius", "-0.02")).unwrap();
    let wide = file(&wide);
    assert_bad_input(
        &[
            "run",
            "small",
            "--set",
            "packing.kind=\"file\"",
            "--set",
            &wide,
        ],
        &[
            "wide.csv",
            "line 2",
            "`radius` = -0.02",
            "finite number > 0",
        ],
    );
}

#[test]
fn a_runs_resolved_scene_reruns_it_to_the_last_bit() {
    // A run shorter than its automatic pressure window (t_max/20 = 110 µs for small): the
    // resolved scene.toml states that window, which must load again.
    let dir = tempfile::tempdir().unwrap();
    let (first, again) = (dir.path().join("a"), dir.path().join("b"));
    let ran = dem2d(&[
        "run",
        "small",
        "--quiet",
        "--set",
        "run.t_end=1e-4",
        "--out",
        first.to_str().unwrap(),
    ]);
    assert!(
        ran.status.success(),
        "{}",
        String::from_utf8_lossy(&ran.stderr)
    );
    let scene = first.join("scene.toml");
    let ran = dem2d(&[
        "run",
        scene.to_str().unwrap(),
        "--quiet",
        "--out",
        again.to_str().unwrap(),
    ]);
    assert!(
        ran.status.success(),
        "{}",
        String::from_utf8_lossy(&ran.stderr)
    );
    assert_eq!(
        std::fs::read(first.join("timeseries.csv")).unwrap(),
        std::fs::read(again.join("timeseries.csv")).unwrap()
    );
}

#[test]
fn degenerate_time_steps_are_refused_naming_the_key_instead_of_hanging() {
    let cases: [&[&str]; 6] = [
        &["run.dt=1e-300"],
        &["contact.shear_stiffness=1e300"],
        &["material.shape=\"disc\"", "material.thickness=1e-300"],
        &["piston.mass=1e-300"],
        &["run.t_end=1e300", "run.dt=1e-7"],
        &["material.density=1e-300"],
    ];
    for settings in cases {
        let mut args = vec![
            "run",
            "small",
            "--quiet",
            "--out",
            "/nonexistent/never-written",
        ];
        for s in settings {
            args.extend(["--set", s]);
        }
        assert_bad_input(&args, &["run.dt"]);
    }
    assert_bad_input(
        &[
            "run",
            "small",
            "--set",
            "run.record_interval=1e-300",
            "--out",
            "/nonexistent/x",
        ],
        &["run.record_interval"],
    );
}

#[test]
fn a_closed_or_full_stdout_ends_the_command_without_a_panic() {
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_dem2d"))
        .args(["collide", "--v0", "1", "--repeat", "100000"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    if let Ok(full) = std::fs::File::create("/dev/full") {
        let out = Command::new(env!("CARGO_BIN_EXE_dem2d"))
            .arg("list")
            .stdout(full)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1));
        assert!(String::from_utf8_lossy(&out.stderr).contains("stdout"));
    }
}

#[test]
fn a_local_experiments_folder_adds_to_the_built_in_ones() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("experiments")).unwrap();
    let small = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/small.toml"),
    )
    .unwrap();
    std::fs::write(dir.path().join("experiments/mine.toml"), small).unwrap();
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_dem2d"))
            .args(args)
            .current_dir(dir.path())
            .output()
            .unwrap()
    };
    let list = String::from_utf8(run(&["list"]).stdout).unwrap();
    assert!(
        list.contains("mine ") && list.contains("paper-steel "),
        "{list}"
    );
    let out = dir.path().join("o");
    let ran = run(&[
        "run",
        "small",
        "--quiet",
        "--set",
        "run.t_end=1e-4",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        ran.status.success(),
        "{}",
        String::from_utf8_lossy(&ran.stderr)
    );
}

#[test]
fn an_overlap_stop_and_the_summary_agree() {
    let dir = tempfile::tempdir().unwrap();
    let out = out_dir(&dir);
    let ran = dem2d(&[
        "run",
        "small",
        "--quiet",
        "--engine",
        "reference",
        "--set",
        "piston.f0=1e9",
        "--out",
        &out,
    ]);
    assert_eq!(ran.status.code(), Some(3));
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(Path::new(&out).join("summary.json")).unwrap(),
    )
    .unwrap();
    assert!(
        summary["max_approach_over_r"].as_f64().unwrap() > 0.5,
        "{summary}"
    );
    let elastic = dir.path().join("elastic");
    let ran = dem2d(&[
        "run",
        "small",
        "--quiet",
        "--set",
        "contact.p_pl=inf",
        "--set",
        "run.t_end=1e-4",
        "--out",
        elastic.to_str().unwrap(),
    ]);
    assert!(ran.status.success());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(elastic.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["yield_force"], "inf");
}

#[test]
fn a_run_folder_holds_one_run_and_never_an_input() {
    let dir = tempfile::tempdir().unwrap();
    let short = ["--quiet", "--set", "run.t_end=1e-4"];
    let run = |scene: &str, out: &Path| {
        let mut args = vec!["run", scene, "--out", out.to_str().unwrap()];
        args.extend(short);
        dem2d(&args)
    };
    // Someone's data is refused, untouched.
    let data = dir.path().join("data");
    std::fs::create_dir(&data).unwrap();
    std::fs::write(data.join("notes.txt"), "mine").unwrap();
    let refused = run("small", &data);
    assert_eq!(refused.status.code(), Some(2));
    assert_eq!(std::fs::read_dir(&data).unwrap().count(), 1);
    // An earlier run's outputs are replaced whole.
    let folder = dir.path().join("run");
    assert!(run("small", &folder).status.success());
    std::fs::write(folder.join("forces.svg"), "stale").unwrap();
    std::fs::write(folder.join("pair-1-2.svg"), "stale").unwrap();
    assert!(run("small", &folder).status.success());
    assert!(!folder.join("forces.svg").exists() && !folder.join("pair-1-2.svg").exists());
    // A run's own scene file is an input: rerunning it into its folder is refused.
    let own = folder.join("scene.toml");
    let before = std::fs::read(&own).unwrap();
    let refused = run(own.to_str().unwrap(), &folder);
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("scene.toml"));
    assert_eq!(std::fs::read(&own).unwrap(), before);
    // An input error touches nothing, and names the key that causes it.
    let summary = std::fs::read(folder.join("summary.json")).unwrap();
    assert_bad_input(
        &[
            "run",
            "small",
            "--set",
            "packing.count=100",
            "--set",
            "run.max_approach_over_r=1e-300",
            "--out",
            folder.to_str().unwrap(),
        ],
        &["run.max_approach_over_r", "1e-300"],
    );
    assert_eq!(std::fs::read(folder.join("summary.json")).unwrap(), summary);
}

#[test]
fn nonsense_is_refused_and_command_line_values_are_blamed_on_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let duplicated = dir.path().join("dup.csv");
    std::fs::write(&duplicated, "x,y,x\n0.1,0.1,0.2\n").unwrap();
    let file = format!("packing.file=\"{}\"", duplicated.display());
    let cases: [(&[&str], &[&str]); 7] = [
        (
            &["run.pressure_window=1e300"],
            &["--set", "run.pressure_window", "run.t_end"],
        ),
        (
            &["material.thickness=0.01"],
            &["--set", "material.thickness", "disc"],
        ),
        (
            &["packing.kind=loose", "packing.fraction=1e-9"],
            &["--set", "packing.fraction", "0.001"],
        ),
        (&["material={radius=0.02}"], &["--set", "material", "table"]),
        (&["contact.poisson=1"], &["--set", "poisson"]),
        (
            &["material.poisson_ratio=0.7"],
            &["--set", "material.poisson_ratio", "(-1, 0.5)"],
        ),
        (&["packing.kind=\"file\"", &file], &["dup.csv", "twice"]),
    ];
    for (settings, names) in cases {
        let mut args = vec!["run", "small", "--out", "/nonexistent/never"];
        for s in settings {
            args.extend(["--set", s]);
        }
        assert_bad_input(&args, names);
    }
}

#[test]
fn a_closed_or_full_stderr_loses_the_messages_not_the_exit_code() {
    // Issue 23: every output was written, then "failed printing to stderr" panicked (exit 101).
    use std::process::Stdio;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let out_text = out.to_str().unwrap();
    let cases: [(&[&str], i32); 2] = [
        (
            &["run", "small", "--set", "run.t_end=1e-5", "--out", out_text],
            0,
        ),
        (&["bogus"], 2),
    ];
    for (args, code) in cases {
        let mut child = Command::new(env!("CARGO_BIN_EXE_dem2d"))
            .args(args)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stderr.take());
        assert_eq!(child.wait().unwrap().code(), Some(code), "{args:?}");
        if let Ok(full) = std::fs::File::create("/dev/full") {
            let status = Command::new(env!("CARGO_BIN_EXE_dem2d"))
                .args(args)
                .stdout(Stdio::null())
                .stderr(full)
                .status()
                .unwrap();
            assert_eq!(status.code(), Some(code), "{args:?}");
        }
    }
    assert!(out.join("summary.json").exists());
}
