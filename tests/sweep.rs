//! `dem2d sweep` and `dem2d merge` as a user meets them: the table, the seeds, the shards, the
//! failures and the figures.

mod common;

use common::dem2d;

use std::path::Path;
use std::process::Output;

/// The arguments of a short sweep of `small` into `out`, then `extra`.
fn sweep_args<'a>(out: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "sweep",
        "small",
        "--key",
        "contact.p_pl",
        "--values",
        "inf,1e9",
        "--seeds",
        "2",
        "--engine",
        "reference",
        "--set",
        "run.t_end=6e-4",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    args
}

/// A short sweep of `small` into `out`, with `extra` arguments.
fn small_sweep(out: &Path, extra: &[&str]) -> Output {
    dem2d(&sweep_args(out, extra))
}

fn records(path: &Path) -> Vec<Vec<String>> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_path(path)
        .unwrap();
    reader
        .records()
        .map(|r| r.unwrap().iter().map(String::from).collect())
        .collect()
}

#[test]
fn a_sweep_writes_one_row_per_value_and_seed_in_order_and_their_means() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    let run = small_sweep(&out, &["--jobs", "2"]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let rows = records(&out.join("sweep.csv"));
    let header = [
        "contact.p_pl",
        "packing.seed",
        "stop_reason",
        "peak_pressure",
        "strain_at_peak",
        "max_strain",
        "residual_strain",
        "E_k",
        "E_r",
        "E_p",
        "E_pl",
        "E_d",
        "E_visc",
        "E_pis",
        "E_g",
        "W_ext",
        "plastic_pair_fraction",
        "max_energy_error",
        "peak_pressure_avg",
        "strain_at_peak_avg",
        "wall_seconds",
        "particle_steps_per_second",
        "version",
        "commit",
        "scene_hash",
        "folder",
    ];
    assert_eq!(rows[0], header);
    let keys: Vec<(&str, &str)> = rows[1..]
        .iter()
        .map(|r| (r[0].as_str(), r[1].as_str()))
        .collect();
    assert_eq!(
        keys,
        [("inf", "1"), ("inf", "2"), ("1e9", "1"), ("1e9", "2")]
    );
    for row in &rows[1..] {
        assert_eq!(row[2], "completed");
        let summary = out.join(row.last().unwrap()).join("summary.json");
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(summary).unwrap()).unwrap();
        let peak: f64 = row[3].parse().unwrap();
        assert_eq!(summary["peak_pressure"].as_f64().unwrap(), peak);
        assert_eq!(
            summary["energies"]["E_pl"].as_f64().unwrap(),
            row[10].parse::<f64>().unwrap()
        );
    }
    // The elastic law dissipates nothing plastically.
    assert_eq!(rows[1][10], "0");
    let means = records(&out.join("sweep-mean.csv"));
    assert_eq!(
        &means[0][..5],
        [
            "contact.p_pl",
            "runs",
            "completed",
            "peak_pressure_mean",
            "peak_pressure_std"
        ]
    );
    assert_eq!((means[1][0].as_str(), means[1][1].as_str()), ("inf", "2"));
    let (a, b): (f64, f64) = (rows[3][10].parse().unwrap(), rows[4][10].parse().unwrap());
    let mean: f64 = means[2][3 + 2 * 7].parse().unwrap();
    assert!(
        (mean - 0.5 * (a + b)).abs() <= 1e-12 * mean,
        "{mean} vs {a}, {b}"
    );
    let trends: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("trends.json")).unwrap()).unwrap();
    let names: Vec<&str> = trends
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["trend"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "the residual strain grows",
            "the maximum of P(ε) shifts to larger strain",
            "E_pl grows and E_d falls",
            "E_k hardly changes",
            "the total energy grows"
        ]
    );
    // Yielding dissipates: E_pl grows as P_pl falls from inf to 1e9, on every packing.
    assert_eq!(trends[2]["figures"][0]["holds"], true);
    assert!(trends[2]["figures"][0]["exceeds_spread"].is_boolean());
    // Both packings ran at both values: the change is also read packing by packing.
    let paired = &trends[2]["figures"][0]["paired"];
    assert_eq!(paired["packings"], 2);
    assert_eq!(paired["in_direction"], 2);
    assert!(std::fs::read_to_string(out.join("trends.md"))
        .unwrap()
        .contains("| E_pl grows and E_d falls | `E_pl` | holds |"));
    for figure in ["fig1-deformation.svg", "fig2-energies.svg"] {
        let svg = std::fs::read_to_string(out.join(figure)).unwrap();
        assert!(
            svg.contains("P_pl → ∞") && svg.contains("P_pl = 10⁹ Pa"),
            "{figure}"
        );
    }
}

#[test]
fn shards_merged_equal_the_whole_sweep_timing_aside() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    assert!(small_sweep(&whole, &["--jobs", "1"]).status.success());
    let mut shards = Vec::new();
    for k in 1..=3 {
        let shard = dir.path().join(format!("shard{k}"));
        let run = small_sweep(&shard, &["--shard", &format!("{k}/3")]);
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        shards.push(shard.to_str().unwrap().to_string());
    }
    let merged = dir.path().join("merged");
    let merge = |folders: &[&str]| -> Option<i32> {
        let mut args = vec!["merge"];
        args.extend_from_slice(folders);
        args.extend(["--out", merged.to_str().unwrap()]);
        dem2d(&args).status.code()
    };
    let (a, b, c) = (shards[0].as_str(), shards[1].as_str(), shards[2].as_str());
    assert_eq!(merge(&[a, b, c]), Some(0));
    assert_eq!(
        untimed(&whole.join("sweep.csv")),
        untimed(&merged.join("sweep.csv"))
    );
    let mean = |p: &Path| std::fs::read(p.join("sweep-mean.csv")).unwrap();
    assert_eq!(mean(&whole), mean(&merged));
    // A missing shard, a shard named twice, a shard of another sweep: refused.
    let other = dir.path().join("other");
    let run = dem2d(&[
        "sweep",
        "small",
        "--key",
        "contact.p_pl",
        "--values",
        "inf",
        "--set",
        "run.t_end=1e-4",
        "--quiet",
        "--out",
        other.to_str().unwrap(),
    ]);
    assert!(run.status.success());
    assert_eq!(merge(&[a, b]), Some(2));
    assert_eq!(merge(&[a, b, c, c]), Some(2));
    assert_eq!(merge(&[a, other.to_str().unwrap()]), Some(2));
    // A shard without one of its run folders: refused before anything is copied (issue 23:
    // "cannot write", exit 1, and a half-merged folder).
    let row = &records(&Path::new(c).join("sweep.csv"))[1];
    std::fs::remove_dir_all(Path::new(c).join(row.last().unwrap())).unwrap();
    std::fs::remove_dir_all(&merged).unwrap();
    assert_eq!(merge(&[a, b, c]), Some(2));
    assert!(!merged.exists());
}

#[test]
fn every_value_is_checked_before_any_run_and_a_failed_run_keeps_its_row() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bad");
    let bad = dem2d(&[
        "sweep",
        "small",
        "--key",
        "contact.p_pl",
        "--values",
        "1e9,-3",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(bad.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("contact.p_pl") && stderr.contains("-3"),
        "{stderr}"
    );
    assert!(!out.exists());
    let out = dir.path().join("failing");
    let failing = dem2d(&[
        "sweep",
        "small",
        "--key",
        "run.max_approach_over_r",
        "--values",
        "0.5,1e-4",
        "--engine",
        "reference",
        "--set",
        "run.t_end=6e-4",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(failing.status.code(), Some(3));
    let rows = records(&out.join("sweep.csv"));
    assert_eq!(rows[1][2], "completed");
    assert!(rows[2][2].starts_with("unstable"), "{:?}", rows[2]);
}

#[test]
fn a_tradeoff_compares_every_factor_with_the_finest_and_measures_the_order() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tradeoff");
    let run = dem2d(&[
        "tradeoff",
        "small",
        "--dt-factors",
        "4,1,2",
        "--engine",
        "reference",
        "--seeds",
        "2",
        "--set",
        "run.t_end=6e-4",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let rows = records(&out.join("tradeoff.csv"));
    assert_eq!(
        &rows[0][..7],
        [
            "engine",
            "dt_factor",
            "dt",
            "steps",
            "wall_seconds",
            "particle_steps_per_second",
            "max_energy_error"
        ]
    );
    assert_eq!(rows[0][13], "dev_pressure_curve");
    assert_eq!(rows[0][14], "spread_max_strain");
    let factors: Vec<&str> = rows[1..].iter().map(|r| r[1].as_str()).collect();
    assert_eq!(factors, ["1", "2", "4"]);
    // The finest run is its own reference; coarser steps deviate and balance energy worse.
    assert!(rows[1][7..14].iter().all(|d| d == "0"), "{:?}", rows[1]);
    // The coarser steps move the curve away from it.
    for row in &rows[2..] {
        assert!(row[13].parse::<f64>().unwrap() > 0.0, "{row:?}");
    }
    let error = |k: usize| rows[k][6].parse::<f64>().unwrap();
    assert!(error(1) < error(2) && error(2) < error(3));
    let report: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let order = report[0]["energy_error_order"].as_f64().unwrap();
    assert!((1.8..2.2).contains(&order), "{order}");
    assert!(out.join("tradeoff.svg").exists());
}

#[test]
fn a_sweep_folder_holds_one_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    let sweep = |values: &str| {
        dem2d(&[
            "sweep",
            "small",
            "--key",
            "contact.p_pl",
            "--values",
            values,
            "--engine",
            "reference",
            "--set",
            "run.t_end=1e-4",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ])
    };
    assert!(sweep("inf,2e9").status.success());
    assert!(sweep("1e9").status.success());
    let mut left: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(
        left,
        [
            "fig1-deformation.svg",
            "fig2-energies.svg",
            "p_pl=1e9-seed1",
            "sweep-mean.csv",
            "sweep.csv",
            "sweep.toml"
        ]
    );
    let data = dir.path().join("data");
    std::fs::create_dir(&data).unwrap();
    std::fs::write(data.join("mine.txt"), "x").unwrap();
    let refused = dem2d(&[
        "sweep",
        "small",
        "--key",
        "contact.p_pl",
        "--values",
        "1e9",
        "--out",
        data.to_str().unwrap(),
    ]);
    assert_eq!(refused.status.code(), Some(2));
}

/// `sweep.csv` without its timing columns.
fn untimed(path: &Path) -> Vec<Vec<String>> {
    let rows = records(path);
    let at = rows[0]
        .iter()
        .position(|name| name == "wall_seconds")
        .expect("a timing column");
    assert_eq!(rows[0][at + 1], "particle_steps_per_second");
    rows.into_iter()
        .map(|mut r| {
            r.drain(at..at + 2);
            r
        })
        .collect()
}

/// The sweep of [`small_sweep`] with `extra` started in the background, and stopped by `signal`
/// once its first member's row is in `sweep.csv`.
fn stopped_sweep(out: &Path, extra: &[&str], signal: &str) -> Option<i32> {
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_dem2d"))
        .args(sweep_args(out, extra))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let table = out.join("sweep.csv");
    let started = std::time::Instant::now();
    while std::fs::read_to_string(&table).map_or(0, |t| t.lines().count()) < 2 {
        assert!(started.elapsed().as_secs() < 60, "no member finished");
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let killed = std::process::Command::new("kill")
        .args([format!("-{signal}"), child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    child.wait().unwrap().code()
}

#[test]
fn an_interrupted_or_killed_sweep_says_so_and_resumes_to_the_uninterrupted_one() {
    // Issue 23: a member that never started named a folder that did not exist, trends.md was
    // read from 1 of 4 runs and said nothing, a killed sweep left no sweep.csv at all.
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    let args = ["--jobs", "1", "--set", "run.t_end=3e-3"];
    assert!(small_sweep(&whole, &args).status.success());
    for (signal, code) in [("INT", Some(130)), ("KILL", None)] {
        let out = dir.path().join(signal);
        assert_eq!(stopped_sweep(&out, &args, signal), code, "{signal}");
        let rows = records(&out.join("sweep.csv"));
        assert_eq!(rows[1][2], "completed", "{signal}");
        if signal == "INT" {
            // Every member has its row; those that never started name no folder.
            assert_eq!(rows.len(), 5);
            let last = rows.last().unwrap();
            assert_eq!(last[2], "not run (interrupted)");
            assert_eq!(last.last().unwrap(), "");
            let trends = std::fs::read_to_string(out.join("trends.md")).unwrap();
            assert!(trends.contains("interrupted"), "{trends}");
            assert!(!out.join("trends.json").exists());
            let figure = std::fs::read_to_string(out.join("fig1-deformation.svg")).unwrap();
            assert!(figure.contains("interrupted"));
        }
        let resumed = dem2d(&["sweep", "--resume", out.to_str().unwrap(), "--quiet"]);
        assert!(
            resumed.status.success(),
            "{signal}: {}",
            String::from_utf8_lossy(&resumed.stderr)
        );
        assert_eq!(
            untimed(&out.join("sweep.csv")),
            untimed(&whole.join("sweep.csv"))
        );
        for file in ["sweep-mean.csv", "trends.json", "trends.md"] {
            let read = |dir: &Path| std::fs::read(dir.join(file)).unwrap();
            assert_eq!(read(&out), read(&whole), "{signal}: {file}");
        }
    }
}

#[test]
fn a_tradeoff_leaves_out_the_factors_whose_runs_stopped() {
    // Issue 23: their rows were there, full of NaN, though the message said they were left out.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tradeoff");
    let run = dem2d(&[
        "tradeoff",
        "small",
        "--dt-factors",
        "1,16",
        "--engine",
        "reference",
        "--set",
        "run.max_energy_error=1e-4",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(3));
    let rows = records(&out.join("tradeoff.csv"));
    assert_eq!(rows.len(), 2, "{rows:?}");
    assert_eq!(rows[1][1], "1");
    assert!(rows[1].iter().all(|field| field != "NaN"), "{rows:?}");
}
