//! Every figure a run, a sweep and a trade-off write is an SVG that parses, with the series it
//! should hold: Fig. 1 of a sweep of several packings a band per value, and of one packing none;
//! the legend names each value in the paper's units. Each run of the sweep also writes its P(ε),
//! its ledger, a pair's history and the force chains.

mod common;

use std::path::Path;

use common::succeed;

/// Every SVG in `folder` (not its subfolders), each parsed: its name and its text.
fn figures(folder: &Path) -> Vec<(String, String)> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir(folder).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "svg") {
            let text = std::fs::read_to_string(&path).unwrap();
            roxmltree::Document::parse(&text)
                .unwrap_or_else(|e| panic!("{} does not parse: {e}", path.display()));
            found.push((path.file_name().unwrap().to_string_lossy().into(), text));
        }
    }
    found.sort();
    found
}

/// How many elements named `tag` the SVG `text` holds.
fn count(text: &str, tag: &str) -> usize {
    let document = roxmltree::Document::parse(text).unwrap();
    document
        .descendants()
        .filter(|n| n.tag_name().name() == tag)
        .count()
}

/// Runs `dem2d` with `args`, which must succeed.
/// A short sweep of `small` over two values of P_pl on `seeds` packings.
fn sweep(out: &Path, seeds: &str) {
    succeed(&[
        "sweep",
        "small",
        "--key",
        "contact.p_pl",
        "--values",
        "inf,1e9",
        "--seeds",
        seeds,
        "--engine",
        "reference",
        "--set",
        "run.t_end=6e-4",
        "--set",
        "record.pairs=[[0, 1]]",
        "--set",
        "record.force_chains=true",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
}

#[test]
fn every_figure_of_a_sweep_and_its_runs_parses_with_its_series() {
    let dir = tempfile::tempdir().unwrap();
    let (several, one) = (dir.path().join("several"), dir.path().join("one"));
    sweep(&several, "2");
    sweep(&one, "1");
    let of_sweep = figures(&several);
    let names: Vec<&str> = of_sweep.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["fig1-deformation.svg", "fig2-energies.svg"]);
    let fig1 = &of_sweep[0].1;
    // A band per value, behind its mean curve; the legend in the paper's units.
    assert_eq!(count(fig1, "polygon"), 2);
    assert!(
        fig1.contains("P_pl → ∞") && fig1.contains("P_pl = 10⁹ Pa"),
        "{fig1}"
    );
    assert!(fig1.contains("mean of 2 packings"));
    let single = figures(&one);
    assert_eq!(count(&single[0].1, "polygon"), 0);
    assert_ne!(single[0].1, *fig1);
    // Each run's own figures, and its pair's.
    for run in ["p_pl=inf-seed1", "p_pl=1e9-seed2"] {
        let names: Vec<String> = figures(&several.join(run))
            .into_iter()
            .map(|(n, _)| n)
            .collect();
        for expected in [
            "deformation.svg",
            "energies.svg",
            "pair-0-1.svg",
            "forces.svg",
        ] {
            assert!(names.iter().any(|n| n == expected), "{run}: {names:?}");
        }
    }
}

#[test]
fn the_trade_off_figure_parses() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tradeoff");
    succeed(&[
        "tradeoff",
        "small",
        "--dt-factors",
        "1,2",
        "--engine",
        "reference",
        "--set",
        "run.t_end=3e-4",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    let found = figures(&out);
    let names: Vec<&str> = found.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["tradeoff.svg"]);
    // A dot per run on each panel, named by its factor (the finest, the reference, has no
    // deviation); the title names the scene as set.
    let svg = &found[0].1;
    assert_eq!(count(svg, "circle"), 3, "{svg}");
    assert!(svg.contains("×1") && svg.contains("×2"), "{svg}");
    assert!(svg.contains("small [run.t_end=3e-4]"), "{svg}");
}

/// The width and height a PNG file's header gives.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display());
    let word = |at: usize| u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap());
    (word(16), word(20))
}

#[test]
fn a_run_asked_for_png_writes_one_beside_each_figure_at_twice_its_size() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    succeed(&[
        "run",
        "small",
        "--engine",
        "reference",
        "--set",
        "run.t_end=3e-4",
        "--set",
        "contact.p_pl=1e9",
        "--set",
        "record.png=true",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    let found = figures(&out);
    assert_eq!(found.len(), 2);
    for (name, svg) in &found {
        // The title names the scene and its overrides that change what is computed.
        assert!(
            svg.contains("small [run.t_end=3e-4, contact.p_pl=1e9, run.engine=reference]: "),
            "{name}"
        );
        let document = roxmltree::Document::parse(svg).unwrap();
        let root = document.root_element();
        let size = |key: &str| root.attribute(key).unwrap().parse::<u32>().unwrap();
        let png = out.join(name.replace(".svg", ".png"));
        assert_eq!(
            png_size(&png),
            (2 * size("width"), 2 * size("height")),
            "{name}"
        );
    }
}
