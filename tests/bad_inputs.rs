//! Bad input, as an adversarial user gives it, over every command: each case must end with its
//! exit code and one line on stderr that names where the input came from and the key (or flag)
//! to change. A case that would run writes to `/dev/null/out`, which cannot be a folder, so a
//! run that should have been refused fails with exit 1 instead of running.

use std::process::Command;

/// Where a run that was not refused would write (and cannot).
const NOWHERE: &str = "/dev/null/out";

/// `dem2d run small --out NOWHERE --set S` for each setting.
fn run_small(settings: &[&str]) -> Vec<String> {
    let mut args: Vec<String> = ["run", "small", "--quiet", "--out", NOWHERE]
        .map(String::from)
        .to_vec();
    for s in settings {
        args.extend(["--set".to_string(), s.to_string()]);
    }
    args
}

fn words(args: &[&str]) -> Vec<String> {
    args.iter().map(|s| s.to_string()).collect()
}

#[test]
fn every_bad_input_exits_with_its_code_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let file = |name: &str, text: &str| {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        path.to_str().unwrap().to_string()
    };
    let syntax = file("syntax.toml", "version = 1\n[material\nradius = 0.01\n");
    let wrong_type = file("type.toml", "version = 1\n[material]\nradius = \"small\"\n");
    let unknown_section = file("section.toml", "version = 1\n[wind]\nspeed = 9.81\n");
    let no_version = file("noversion.toml", "[material]\nradius = 0.01\n");
    let unknown_run_key = file("runkey.toml", "version = 1\n[run]\nbogus = 1\n");
    let overlap = file("overlap.csv", "x,y\n0.05,0.01\n0.06,0.01\n");
    let outside = file("outside.csv", "x,y\n0.005,0.05\n0.2,0.05\n");
    let no_y = file("noy.csv", "x,z\n0.05,0.05\n0.2,0.05\n");
    let not_a_number = file("nan.csv", "x,y\n0.05,abc\n0.2,0.05\n");
    let twice = file("twice.csv", "x,y,x\n0.1,0.1,0.2\n");
    let far = file("far.csv", "x,y\n0.05,0.01\n0.2,1e300\n");
    let small = std::fs::read_to_string("experiments/small.toml").unwrap();
    let a_file = file("a-file.txt", "notes\n");
    let long_line = file(
        "long.toml",
        &format!(
            "version = 1\n[material]\nradius = {}x\n",
            "9".repeat(200_000)
        ),
    );
    let with_seeds = |name: &str, seeds: u32| {
        let sweep = format!("\n[sweep]\nkey = \"contact.p_pl\"\nvalues = [1e9]\nseeds = {seeds}\n");
        file(name, &(small.clone() + &sweep))
    };
    let (no_seeds, many_seeds) = (
        with_seeds("noseeds.toml", 0),
        with_seeds("manyseeds.toml", 100_000),
    );
    let packing = |path: &str| {
        run_small(&[
            "packing.kind=\"file\"",
            &format!("packing.file=\"{path}\""),
            "packing.count=2",
        ])
    };
    let not_a_run = dir.path().join("data");
    std::fs::create_dir(&not_a_run).unwrap();
    std::fs::write(not_a_run.join("notes.txt"), "mine").unwrap();
    let not_a_run = not_a_run.to_str().unwrap().to_string();

    // `dem2d run small --set S` for one bad setting S, refused with exit 2 naming these words.
    let settings: &[(&str, &[&str])] = &[
        // --set syntax.
        ("nokey", &["--set", "KEY=VALUE"]),
        ("=3", &["--set", "dotted key"]),
        ("run=3", &["--set", "run"]),
        ("material={radius=0.02}", &["--set", "material", "table"]),
        ("packing.colour=1", &["--set", "colour"]),
        ("version=2", &["--set", "version", "1"]),
        // [material]
        (
            "material.radius=-0.01",
            &["--set", "material.radius", "> 0"],
        ),
        ("material.radius=big", &["--set", "material.radius"]),
        (
            "material.youngs_modulus=inf",
            &["material.youngs_modulus", "finite"],
        ),
        ("material.density=nan", &["material.density", "NaN"]),
        (
            "material.poisson_ratio=0.7",
            &["material.poisson_ratio", "(-1, 0.5)"],
        ),
        ("material.shape=\"cube\"", &["material.shape", "disc"]),
        ("material.thickness=0.01", &["material.thickness", "disc"]),
        // [contact]
        ("contact.p_pl=0", &["contact.p_pl", "inf"]),
        ("contact.p_pl=-1e9", &["contact.p_pl", "> 0"]),
        ("contact.p_pl=\"soft\"", &["contact.p_pl"]),
        (
            "contact.hertz_constant=\"exact\"",
            &["contact.hertz_constant", "textbook"],
        ),
        ("contact.friction=-0.1", &["contact.friction", "≥ 0"]),
        ("contact.law=\"hooke\"", &["contact.law", "thornton_ning"]),
        (
            "contact.bogus=1",
            &["contact.bogus", "[contact.walton_braun]"],
        ),
        (
            "contact.thornton_ning.yield_stress=0",
            &["contact.thornton_ning.yield_stress", "> 0"],
        ),
        (
            "contact.thornton_ning.yield_stress=inf",
            &["contact.thornton_ning.yield_stress", "finite"],
        ),
        (
            "contact.thornton_ning.unloading=\"hertz\"",
            &["contact.thornton_ning.unloading", "liggghts"],
        ),
        ("contact.thornton_ning.bogus=1", &["bogus", "yield_stress"]),
        (
            "contact.walton_braun.loading_stiffness=-1",
            &["contact.walton_braun.loading_stiffness", "> 0"],
        ),
        (
            "contact.walton_braun.unloading_stiffness=1e6",
            &[
                "contact.walton_braun.unloading_stiffness",
                "≥ loading_stiffness",
            ],
        ),
        (
            "contact.viscoelastic_hertz.alpha=-0.1",
            &["contact.viscoelastic_hertz.alpha", "≥ 0"],
        ),
        (
            "contact.shear_stiffness=0",
            &["contact.shear_stiffness", "> 0"],
        ),
        (
            "contact.memory=\"maybe\"",
            &["contact.memory", "true or false"],
        ),
        ("contact.poisson=1", &["--set", "poisson"]),
        // [walls], [piston]
        ("walls.friction=-1", &["walls.friction", "≥ 0"]),
        ("piston.f0=-1", &["piston.f0", "≥ 0"]),
        ("piston.t_max=0", &["piston.t_max", "> 0"]),
        ("piston.mass=0", &["piston.mass", "auto"]),
        // [packing]
        ("packing.kind=\"crystal\"", &["packing.kind", "lattice"]),
        ("packing.count=0", &["packing.count", "10000000"]),
        ("packing.count=1e8", &["packing.count", "whole number"]),
        ("packing.count=many", &["packing.count"]),
        ("packing.seed=-1", &["packing.seed", "≥ 0"]),
        ("packing.width=0", &["packing.width", "> 0"]),
        ("packing.jitter=0.5", &["packing.jitter", "[0, 0.5)"]),
        ("packing.height=0.2", &["packing.count", "0.2"]),
        (
            "packing.file=\"x.csv\"",
            &["packing.file", "kind = \"file\""],
        ),
        ("packing.kind=\"file\"", &["packing.file", "required"]),
        ("packing.top=\"level\"", &["packing.top", "flat"]),
        // [piston] beyond eq. (10)
        ("piston.start_gap=-0.01", &["piston.start_gap", "≥ 0"]),
        ("piston.velocity=nan", &["piston.velocity", "finite"]),
        ("piston.drive=\"position\"", &["piston.drive", "velocity"]),
        (
            "piston.speed=1",
            &["piston.speed", "piston.drive = \"velocity\""],
        ),
        (
            "piston.profile=\"constant\"",
            &["piston.profile", "piston.drive = \"velocity\""],
        ),
        ("piston.drive=\"velocity\"", &["piston.speed", "needs"]),
        (
            "piston.stroke=0.01",
            &["piston.stroke", "piston.drive = \"velocity\""],
        ),
        ("gravity=[0, inf]", &["gravity", "finite"]),
        ("gravity=[0]", &["gravity"]),
        // [run]
        ("run.engine=\"bullet\"", &["run.engine", "reference"]),
        (
            "run.rapier_response=\"none\"",
            &["run.rapier_response", "hook"],
        ),
        (
            "run.rapier_pipeline=\"never\"",
            &["run.rapier_pipeline", "every_step"],
        ),
        ("run.accuracy=\"perfect\"", &["run.accuracy", "fine"]),
        ("run.dt=1e-4", &["run.dt", "stability"]),
        ("run.dt=-1", &["run.dt", "> 0"]),
        ("run.dt=1e-300", &["run.dt", "steps"]),
        (
            "contact.shear_stiffness=1e300",
            &["run.dt", "contact.shear_stiffness"],
        ),
        ("material.density=1e-300", &["run.dt", "material.density"]),
        ("piston.mass=1e-300", &["run.dt", "piston.mass"]),
        ("run.t_end=0", &["run.t_end", "> 0"]),
        ("run.t_end=inf", &["run.t_end", "finite"]),
        (
            "run.max_approach_over_r=1",
            &["run.max_approach_over_r", "(0, 1)"],
        ),
        (
            "run.max_approach_over_r=1e-300",
            &["run.max_approach_over_r"],
        ),
        ("run.record_interval=0", &["run.record_interval", "> 0"]),
        (
            "run.record_interval=1e-300",
            &["run.record_interval", "rows"],
        ),
        (
            "run.pressure_window=1e300",
            &["run.pressure_window", "run.t_end"],
        ),
        ("run.checkpoint_interval=-1", &["run.checkpoint_interval"]),
        ("run.relax=-1e-3", &["run.relax", "≥ 0"]),
        ("run.relax=inf", &["run.relax", "finite"]),
        ("run.rest_energy=0", &["run.rest_energy", "(0, 1)"]),
        ("run.rest_energy=1", &["run.rest_energy", "(0, 1)"]),
        (
            "run.checkpoint_interval=1e-9",
            &["run.checkpoint_interval", "1e5"],
        ),
        // [record]
        ("record.vtk_interval=-1", &["record.vtk_interval"]),
        (
            "record.vtk_interval=1e-12",
            &["record.vtk_interval", "1e5 frames"],
        ),
        ("record.pairs=[[1, 100000]]", &["record.pairs", "499"]),
        ("record.pairs=[[3, 4], [4, 3]]", &["record.pairs", "twice"]),
        ("record.pairs=\"sometimes\"", &["record.pairs", "auto"]),
        (
            "record.force_chains=1",
            &["record.force_chains", "true or false"],
        ),
    ];
    let mut cases: Vec<(Vec<String>, i32, Vec<&str>)> = vec![
        // The scene file.
        (
            words(&["run", &syntax, "--out", NOWHERE]),
            2,
            vec!["syntax.toml", "syntax"],
        ),
        (
            words(&["run", &wrong_type, "--out", NOWHERE]),
            2,
            vec!["type.toml", "material.radius"],
        ),
        (
            words(&["run", &unknown_section, "--out", NOWHERE]),
            2,
            vec!["section.toml", "wind"],
        ),
        (
            words(&[
                "run",
                &unknown_run_key,
                "--set",
                "run.engine=reference",
                "--out",
                NOWHERE,
            ]),
            2,
            vec!["runkey.toml", "bogus"],
        ),
        (
            words(&["run", &no_version, "--out", NOWHERE]),
            2,
            vec!["noversion.toml", "version"],
        ),
        (
            words(&["run", "no-such-scene", "--out", NOWHERE]),
            2,
            vec!["no-such-scene", "cannot read"],
        ),
        (
            run_small(&["packing.kind=\"loose\"", "packing.fraction=1e-9"]),
            2,
            vec!["packing.fraction", "0.001"],
        ),
        (
            packing("/nonexistent/p.csv"),
            2,
            vec!["packing.file", "cannot read"],
        ),
        (
            packing(&overlap),
            2,
            vec!["overlap.csv", "line 2 and line 3"],
        ),
        (packing(&outside), 2, vec!["outside.csv", "box"]),
        (packing(&no_y), 2, vec!["noy.csv", "y"]),
        (packing(&not_a_number), 2, vec!["nan.csv", "abc"]),
        (packing(&twice), 2, vec!["twice.csv", "twice"]),
        (
            [packing(&far), words(&["--set", "packing.count=2"])].concat(),
            2,
            vec!["far.csv", "line 3", "diameters above the floor"],
        ),
        (
            packing("/dev/zero"),
            2,
            vec!["packing.file", "regular file"],
        ),
        (
            words(&["sweep", &no_seeds, "--out", NOWHERE]),
            2,
            vec!["noseeds.toml", "sweep.seeds", "[1, 10000]"],
        ),
        (
            words(&["sweep", &many_seeds, "--out", NOWHERE]),
            2,
            vec!["manyseeds.toml", "sweep.seeds", "100000"],
        ),
        (
            run_small(&[
                "packing.kind=\"file\"",
                "packing.file=\"x.csv\"",
                "packing.top=\"flat\"",
            ]),
            2,
            vec!["packing.top", "rough"],
        ),
        (
            run_small(&["run.t_end=1e300", "run.dt=1e-7"]),
            2,
            vec!["run.dt", "1e10"],
        ),
        (
            run_small(&["run.max_energy_error=0"]),
            2,
            vec!["run.max_energy_error", "(0, 1]"],
        ),
        (
            run_small(&["record.pairs=[[1, 1]]"]),
            2,
            vec!["record.pairs", "[1, 1]"],
        ),
        // Flags and folders.
        (
            words(&["run", "small", "--engine", "bullet"]),
            2,
            vec!["--engine", "reference"],
        ),
        (
            words(&["run", "small", "--out", &not_a_run]),
            2,
            vec!["--out", "notes.txt"],
        ),
        (words(&["frobnicate"]), 2, vec!["frobnicate"]),
        (
            words(&["run", "small", "--out", &a_file]),
            2,
            vec!["--out", "a-file.txt", "not a folder"],
        ),
        (
            words(&[
                "sweep",
                "small",
                "--key",
                "contact.p_pl",
                "--values",
                "1e9",
                "--out",
                &a_file,
            ]),
            2,
            vec!["--out", "a-file.txt", "not a folder"],
        ),
        (
            words(&[
                "sweep",
                "small",
                "--key",
                "contact.p_pll",
                "--values",
                "1e9",
                "--out",
                NOWHERE,
            ]),
            2,
            vec!["--key", "p_pll"],
        ),
        (
            words(&["run", &long_line, "--out", NOWHERE]),
            2,
            vec!["long.toml", "…"],
        ),
        (
            run_small(&["contact.p_pl=-1e-300"]),
            2,
            vec!["contact.p_pl", "found -1e-300"],
        ),
        // The other commands.
        (
            words(&[
                "compare",
                "small",
                "--out",
                NOWHERE,
                "--set",
                "contact.p_pl=0",
            ]),
            2,
            vec!["contact.p_pl"],
        ),
        (
            words(&[
                "sweep",
                "small",
                "--key",
                "contact.p_pl",
                "--values",
                "1e9,0",
                "--out",
                NOWHERE,
            ]),
            2,
            vec!["contact.p_pl", "the sweep's value 0"],
        ),
        (
            words(&[
                "sweep",
                "small",
                "--key",
                "contact.nothing",
                "--values",
                "1",
                "--out",
                NOWHERE,
            ]),
            2,
            vec!["nothing"],
        ),
        (
            words(&[
                "sweep",
                "small",
                "--key",
                "contact.p_pl",
                "--values",
                "1e9,1e9",
                "--out",
                NOWHERE,
            ]),
            2,
            vec!["--values", "twice"],
        ),
        (
            words(&[
                "sweep",
                "small",
                "--key",
                "contact.p_pl",
                "--values",
                "1e9",
                "--shard",
                "3/2",
                "--out",
                NOWHERE,
            ]),
            2,
            vec!["--shard", "K/N"],
        ),
        (
            words(&["sweep", "small", "--out", NOWHERE]),
            2,
            vec!["--key", "[sweep]"],
        ),
        (
            words(&[
                "sweep",
                "small",
                "--key",
                "contact.p_pl",
                "--values",
                "1e9",
                "--seeds",
                "0",
            ]),
            2,
            vec!["--seeds"],
        ),
        (
            words(&[
                "sweep",
                "small",
                "--key",
                "contact.p_pl",
                "--values",
                "1e9",
                "--jobs",
                "0",
            ]),
            2,
            vec!["--jobs"],
        ),
        (
            words(&["tradeoff", "small", "--dt-factors", "0,1", "--out", NOWHERE]),
            2,
            vec!["--dt-factors", "> 0"],
        ),
        (
            words(&[
                "tradeoff",
                "small",
                "--dt-factors",
                "1000",
                "--out",
                NOWHERE,
            ]),
            2,
            vec!["run.dt", "stability"],
        ),
        (words(&["tradeoff", "small"]), 2, vec!["--dt-factors"]),
        (
            words(&[
                "tradeoff",
                "small",
                "--dt-factors",
                "1,2",
                "--engine",
                "reference",
                "--engine",
                "reference",
                "--out",
                NOWHERE,
            ]),
            2,
            vec!["--engine", "twice"],
        ),
        (
            words(&[
                "tradeoff",
                "small",
                "--dt-factors",
                "1,2",
                "--set",
                "run.dt=1e-7",
                "--out",
                NOWHERE,
            ]),
            2,
            vec!["--set", "run.dt", "--dt-factors"],
        ),
        (
            words(&[
                "tradeoff",
                "small",
                "--dt-factors",
                "1,2",
                "--set",
                "piston.f0=0",
                "--out",
                NOWHERE,
            ]),
            2,
            vec!["--set", "piston.f0", "> 0"],
        ),
        (
            words(&[
                "sweep",
                "small",
                "--key",
                "run.engine",
                "--values",
                "rapier",
                "--engine",
                "reference",
                "--out",
                NOWHERE,
            ]),
            2,
            vec!["run.engine", "not both"],
        ),
        (
            words(&[
                "sweep",
                "small",
                "--key",
                "contact.p_pl",
                "--values",
                "1e9,1000000000",
                "--out",
                NOWHERE,
            ]),
            2,
            vec!["--values", "1000000000", "twice"],
        ),
        (words(&["bench", "--count", "1"]), 2, vec!["--count"]),
        (words(&["bench", "--steps", "0"]), 2, vec!["--steps"]),
        (
            words(&["bench", "--count", "100", "--set", "run.t_end=1e-9"]),
            2,
            vec!["--set", "run.t_end", "--steps"],
        ),
        (
            words(&["bench", "--set", "run.threads=2"]),
            2,
            vec!["--set", "run.threads", "--threads"],
        ),
        (
            words(&["bench", "--set", "packing.count=200"]),
            2,
            vec!["--set", "packing.count", "--count"],
        ),
        (
            words(&["bench", "--set", "contact.p_pl=0"]),
            2,
            vec!["--set", "contact.p_pl"],
        ),
        (
            words(&[
                "packing",
                "small",
                "--set",
                "packing.count=0",
                "--out",
                "/dev/null/p.csv",
            ]),
            2,
            vec!["packing.count"],
        ),
        (words(&["packing", "small"]), 2, vec!["--out"]),
        (
            words(&["merge", "/nonexistent/shard", "--out", NOWHERE]),
            2,
            vec!["/nonexistent/shard", "sweep.toml"],
        ),
        (
            words(&["resume", "/nonexistent/run"]),
            2,
            vec!["/nonexistent/run/scene.toml", "cannot read"],
        ),
        (words(&["collide"]), 2, vec!["--v0"]),
        (words(&["collide", "--v0", "0"]), 2, vec!["--v0", "> 0"]),
        (
            words(&[
                "collide",
                "--v0",
                "1",
                "--set",
                "run.dt=3.39480688566326e-5",
            ]),
            2,
            vec!["run.dt", "6.88", "at least 50"],
        ),
        (
            words(&["collide", "--v0", "1e300"]),
            2,
            vec!["--v0", "run.max_approach_over_r"],
        ),
        (
            words(&["collide", "--v0", "1e-300"]),
            2,
            vec!["--v0", "round-off"],
        ),
        (
            words(&["collide", "--v0", "1", "--angle", "90"]),
            2,
            vec!["--angle", "[0, 90)"],
        ),
        (
            words(&["collide", "--v0", "1", "--spin", "inf"]),
            2,
            vec!["--spin"],
        ),
        (
            words(&["collide", "--v0", "1", "--set", "packing.width=-1"]),
            2,
            vec!["--set", "packing.width", "does not use"],
        ),
        (
            words(&["collide", "--v0", "1", "--set", "run.dt=1e-3"]),
            2,
            vec!["run.dt", "stability"],
        ),
        // Outputs that cannot be written.
        (
            words(&["run", "small", "--quiet", "--out", NOWHERE]),
            1,
            vec!["/dev/null/out"],
        ),
        (
            words(&["packing", "small", "--out", "/dev/null/p.csv"]),
            1,
            vec!["/dev/null/p.csv"],
        ),
    ];
    cases.extend(
        settings
            .iter()
            .map(|(setting, names)| (run_small(&[setting]), 2, names.to_vec())),
    );
    assert!(cases.len() >= 60, "{} cases", cases.len());
    let mut failures = Vec::new();
    for (args, code, names) in &cases {
        let out = Command::new(env!("CARGO_BIN_EXE_dem2d"))
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .expect("the binary runs");
        let stderr = String::from_utf8_lossy(&out.stderr);
        let one_line = stderr.trim_end().lines().count() == 1;
        let named = names.iter().all(|name| stderr.contains(name));
        if out.status.code() != Some(*code) || !one_line || !named {
            failures.push(format!(
                "{args:?}: exit {:?} (expected {code}), should name {names:?}: {stderr}",
                out.status.code()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
