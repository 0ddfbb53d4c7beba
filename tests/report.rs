//! `report.html`: the one-page view of a run, sweep or trade-off folder (`record.report`,
//! `dem2d report DIR`). What a browser makes of it is checked by `tests/browser/check_report.py`
//! in CI; here, that the page holds what it promises, from the files alone.

mod common;

use std::path::Path;

use base64::Engine;
use common::{assert_bad_input, succeed};

/// Every SVG figure of `dir`, by name.
fn figures(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".svg"))
        .collect();
    names.sort();
    names
}

/// The page of `dir`, after checking that it embeds every figure of the folder, byte for byte,
/// and loads nothing from elsewhere.
fn page(dir: &Path) -> String {
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    let names = figures(dir);
    assert!(!names.is_empty(), "{dir:?} has figures");
    for name in &names {
        let svg = std::fs::read(dir.join(name)).unwrap();
        let data = base64::engine::general_purpose::STANDARD.encode(svg);
        assert!(
            html.contains(&format!(
                "<img alt=\"{name}\" src=\"data:image/svg+xml;base64,{data}\">"
            )),
            "{dir:?}: {name} is embedded as written"
        );
    }
    assert_eq!(html.matches("<img ").count(), names.len(), "{dir:?}");
    for remote in ["http://", "https://", "<script", "<link"] {
        assert!(!html.contains(remote), "{dir:?} loads nothing: {remote}");
    }
    html
}

#[test]
fn a_run_reports_its_end_summary_figures_and_scene() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let out_text = out.to_str().unwrap();
    succeed(&[
        "run",
        "small",
        "--quiet",
        "--set",
        "run.t_end=2e-4",
        "--set",
        "record.report=true",
        "--set",
        "record.force_chains=true",
        "--out",
        out_text,
    ]);
    let html = page(&out);
    // The title leaves out the keys that change nothing computed (record.*).
    assert!(html.contains("<title>Run: small [run.t_end=2e-4]</title>"));
    assert!(html.contains("completed after "), "the end");
    assert!(html.contains("<td>stop_reason</td><td>completed</td>"));
    assert!(html.contains("<td>energies.W_ext</td>"), "nested figures");
    assert!(html.contains("overrides: run.t_end=2e-4, record.report=true"));
    // The resolved scene, escaped: its strings' quotes as entities.
    assert!(html.contains("engine = &quot;rapier&quot;"));
    for name in ["deformation.svg", "energies.svg", "forces.svg"] {
        assert!(html.contains(&format!("alt=\"{name}\"")), "{name}");
    }
    assert!(html.contains("<a href=\"timeseries.csv\">"));

    // `dem2d report` on the same folder writes the same page.
    std::fs::remove_file(out.join("report.html")).unwrap();
    succeed(&["report", out_text]);
    assert_eq!(
        std::fs::read_to_string(out.join("report.html")).unwrap(),
        html
    );

    // A new run into the folder without the key leaves no page of the old run.
    succeed(&[
        "run",
        "small",
        "--quiet",
        "--set",
        "run.t_end=1e-4",
        "--out",
        out_text,
    ]);
    assert!(!out.join("report.html").exists());
}

#[test]
fn a_sweep_reports_its_means_trends_and_members() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    succeed(&[
        "sweep",
        "small",
        "--key",
        "contact.p_pl",
        "--values",
        "inf,1e9",
        "--seeds",
        "2",
        "--quiet",
        "--set",
        "run.t_end=2e-4",
        "--set",
        "record.report=true",
        "--out",
        out.to_str().unwrap(),
    ]);
    let html = page(&out);
    assert!(html.contains("<h1>Sweep of contact.p_pl over inf, 1e9 (2 seeds): small ["));
    assert!(html.contains("All 4 members completed."));
    assert!(html.contains("<h2>Means over seeds</h2>"));
    assert!(html.contains("<h2>The paper&#39;s trends as P_pl falls</h2>"));
    assert!(html.contains("<td>the residual strain grows</td><td>residual_strain</td>"));
    assert!(html.contains("<em>Packing by packing</em>"));
    for member in ["p_pl=inf-seed1", "p_pl=1e9-seed2"] {
        assert!(html.contains(&format!("<a href=\"{member}/report.html\">")));
        page(&out.join(member));
    }
}

#[test]
fn a_tradeoff_and_a_comparison_report_their_tables() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tradeoff");
    succeed(&[
        "tradeoff",
        "small",
        "--dt-factors",
        "1,4",
        "--quiet",
        "--set",
        "run.t_end=2e-4",
        "--set",
        "record.report=true",
        "--out",
        out.to_str().unwrap(),
    ]);
    let html = page(&out);
    assert!(html.contains("<h1>Trade-off of speed and accuracy: small [run.t_end=2e-4"));
    assert!(html.contains("<th>dev_pressure_curve</th>"));
    // The convergence orders, one row per engine.
    assert!(html.contains("<th>engine</th><th>energy_error_order</th>"));
    assert!(html.contains("<tr><td>reference</td>"));
    for engine in ["rapier", "reference"] {
        assert!(html.contains(&format!("<a href=\"{engine}/report.html\">")));
        page(&out.join(engine));
    }

    let out = dir.path().join("compare");
    let out_text = out.to_str().unwrap();
    succeed(&[
        "compare",
        "small",
        "--quiet",
        "--set",
        "run.t_end=1e-4",
        "--out",
        out_text,
    ]);
    succeed(&["report", out_text]);
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("<h1>Both engines: small [run.t_end=1e-4]</h1>"));
    assert!(html.contains("<td>positions[0].max_difference</td>"));
    assert!(html.contains("<a href=\"rapier/\">rapier</a>"));
}

#[test]
fn a_folder_dem2d_did_not_write_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().to_str().unwrap();
    assert_bad_input(&["report", folder], &[folder, "holds no run"]);
    assert!(!dir.path().join("report.html").exists());
}
