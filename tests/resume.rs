//! Checkpoints and exact resume: a run stopped anywhere and resumed writes the rows and the
//! summary of the run that never stopped, to the last bit, on both engines.

mod common;

use common::{assert_bad_input, dem2d, resolved};

use std::path::Path;
use std::process::Command;

use dem2d::engine::Core;
use dem2d::output::checkpoints;
use dem2d::output::observers::{resume_folder, run_folder};
use dem2d::run::interrupt::Cancel;
use dem2d::run::{Observer, OutputError, RunError};
use dem2d::scene::Resolved;

/// The folder's resolved scene with `settings`, as a rerun of its `scene.toml` gives it.
fn rerun_of(dir: &Path, settings: &[&str]) -> Resolved {
    resolved(dir.join("scene.toml").to_str().unwrap(), settings)
}

/// `summary.json` without the fields that measure the machine, without `dt_reason` (a rerun of
/// a resolved `scene.toml` says its step is given) and without `skip`.
/// `small` with `settings` (its `run.t_end` 1.5 ms) run whole into `long`, and to 0.61 ms into
/// `short`, then resumed there to 1.5 ms: the resumed run's summary.
fn stopped_and_resumed(settings: &[&str], long: &Path, short: &Path) -> dem2d::run::Summary {
    let cancel = Cancel::new();
    run_folder(&resolved("small", settings), long, false, &mut [], &cancel).unwrap();
    let shorter = rerun_of(long, &["run.t_end=6.1e-4"]);
    run_folder(&shorter, short, false, &mut [], &cancel).unwrap();
    resume_folder(short, &["run.t_end=1.5e-3".into()], false, &cancel).unwrap()
}

fn summary_without_timing(dir: &Path, skip: &[&str]) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let mut summary: serde_json::Value = serde_json::from_str(&text).unwrap();
    let fields = summary.as_object_mut().unwrap();
    for key in [
        "wall_seconds",
        "particle_steps_per_second",
        "phase_seconds",
        "rapier_step_seconds",
        "dt_reason",
    ]
    .iter()
    .chain(skip)
    {
        fields.remove(*key);
    }
    summary
}

fn assert_same_outputs(never_stopped: &Path, resumed: &Path, files: &[&str], skip: &[&str]) {
    for file in files {
        let (a, b) = (
            std::fs::read(never_stopped.join(file)).unwrap(),
            std::fs::read(resumed.join(file)).unwrap(),
        );
        assert!(a == b, "{file} differs after the resume");
    }
    assert_eq!(
        summary_without_timing(never_stopped, skip),
        summary_without_timing(resumed, skip)
    );
}

/// Fails the run (an output that cannot be written) after `at` steps: a crash, as far as the
/// run folder can tell.
struct CrashAt {
    at: u64,
}

impl Observer for CrashAt {
    fn step(&mut self, core: &Core) -> Result<(), OutputError> {
        if core.steps() == self.at {
            return Err(OutputError::new(
                Path::new("crash"),
                std::io::Error::other("simulated crash"),
            ));
        }
        Ok(())
    }
}

#[test]
fn a_run_extended_by_resume_equals_the_longer_run_on_every_engine_and_pipeline() {
    let records = [
        "record.force_chains=true",
        "record.pairs=[[3, 4], [10, 11]]",
        "record.vtk_interval=1e-4",
    ];
    for (engine, pipeline, skip) in [
        ("reference", "skin", &[][..]),
        ("rapier", "skin", &[][..]),
        // Rapier's rebuilt world lists its candidates afresh: how often its list changed is
        // its own, the physics is not.
        ("rapier", "every_step", &["neighbour_rebuilds"][..]),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let (long, short) = (dir.path().join("long"), dir.path().join("short"));
        let engine_key = format!("run.engine=\"{engine}\"");
        let pipeline_key = format!("run.rapier_pipeline=\"{pipeline}\"");
        let mut settings = vec![
            engine_key.as_str(),
            pipeline_key.as_str(),
            "run.t_end=1.5e-3",
        ];
        settings.extend(records);
        let summary = stopped_and_resumed(&settings, &long, &short);
        assert!(summary.stop_reason.completed(), "{engine}/{pipeline}");
        let files = [
            "timeseries.csv",
            "pairs.csv",
            "run.pvd",
            "forces.svg",
            "deformation.svg",
            "pair-3-4.svg",
            "vtk/elements_00010.vtp",
            "vtk/contacts_00010.vtp",
            "vtk/box_00010.vtp",
        ];
        assert_same_outputs(&long, &short, &files, skip);
    }
}

#[test]
fn a_settled_polydisperse_run_resumes_to_the_bits_of_the_run_that_never_stopped() {
    // The radii and what the settle came to travel in the checkpoint; the resume neither draws
    // nor settles again.
    let dir = tempfile::tempdir().unwrap();
    let (long, short) = (dir.path().join("long"), dir.path().join("short"));
    let settings = [
        "packing.radius_distribution.uniform=[0.008,0.012]",
        "gravity=[0,-9.81]",
        "settle.time=0.3",
        "contact.friction=0.5",
        "walls.friction=0.5",
        "run.t_end=1.5e-3",
        "run.engine=\"reference\"",
    ];
    let summary = stopped_and_resumed(&settings, &long, &short);
    assert!(summary.stop_reason.completed());
    assert!(
        summary.settle.as_ref().is_some_and(|s| s.settled),
        "{summary:?}"
    );
    assert_same_outputs(&long, &short, &["timeseries.csv"], &[]);
}

#[test]
fn every_law_resumes_to_the_bits_of_the_run_that_never_stopped() {
    // Each peer law's history (a dashpot's last force, a loading history) and the viscous
    // account travel in the checkpoint.
    for law in ["thornton_ning", "walton_braun", "viscoelastic_hertz"] {
        let dir = tempfile::tempdir().unwrap();
        let (long, short) = (dir.path().join("long"), dir.path().join("short"));
        let law_key = format!("contact.law=\"{law}\"");
        let settings = [
            law_key.as_str(),
            "run.t_end=1.5e-3",
            "run.engine=\"reference\"",
        ];
        let summary = stopped_and_resumed(&settings, &long, &short);
        assert!(summary.stop_reason.completed(), "{law}");
        assert_same_outputs(&long, &short, &["timeseries.csv"], &[]);
    }
}

#[test]
fn a_crashed_run_resumes_from_its_last_periodic_checkpoint() {
    for engine in ["reference", "rapier"] {
        let dir = tempfile::tempdir().unwrap();
        let (whole, crashed) = (dir.path().join("whole"), dir.path().join("crashed"));
        let engine_key = format!("run.engine=\"{engine}\"");
        let settings = [
            engine_key.as_str(),
            "run.t_end=1e-3",
            "run.checkpoint_interval=2e-4",
        ];
        run_folder(
            &resolved("small", &settings),
            &whole,
            false,
            &mut [],
            &Cancel::new(),
        )
        .unwrap();
        let scene = rerun_of(&whole, &[]);
        let steps = scene.total_steps();
        let crash = run_folder(
            &scene,
            &crashed,
            false,
            &mut [&mut CrashAt { at: steps * 7 / 10 }],
            &Cancel::new(),
        );
        assert!(matches!(crash, Err(RunError::Output(_))), "{engine}");
        // Threads change no bit, so a resume may pick its own.
        resume_folder(&crashed, &["run.threads=1".into()], false, &Cancel::new()).unwrap();
        assert_same_outputs(&whole, &crashed, &["timeseries.csv"], &[]);
    }
}

#[test]
fn an_interrupted_run_writes_its_last_row_summary_and_checkpoint_exits_128_plus_the_signal_and_resumes_to_the_bits_of_one_never_stopped(
) {
    for (signal, code, engine) in [("INT", 130, "reference"), ("TERM", 143, "rapier")] {
        let dir = tempfile::tempdir().unwrap();
        let whole = dir.path().join("whole");
        let interrupted = dir.path().join("interrupted");
        let (whole_text, interrupted_text) = (
            whole.to_str().unwrap().to_string(),
            interrupted.to_str().unwrap().to_string(),
        );
        let settings = ["--set", "run.t_end=1.2e-3", "--engine", engine, "--quiet"];
        let done = dem2d(&[&["run", "paper-steel", "--out", &whole_text], &settings[..]].concat());
        assert!(
            done.status.success(),
            "{}",
            String::from_utf8_lossy(&done.stderr)
        );
        let scene = whole.join("scene.toml");
        let child = Command::new(env!("CARGO_BIN_EXE_dem2d"))
            .args([
                "run",
                scene.to_str().unwrap(),
                "--quiet",
                "--out",
                &interrupted_text,
            ])
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let series = interrupted.join("timeseries.csv");
        let started = std::time::Instant::now();
        while std::fs::read_to_string(&series).map_or(0, |t| t.lines().count()) < 100 {
            assert!(started.elapsed().as_secs() < 60, "the run never started");
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        let killed = Command::new("kill")
            .args([format!("-{signal}"), child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let stopped = child.wait_with_output().unwrap();
        assert_eq!(
            stopped.status.code(),
            Some(code),
            "{}",
            String::from_utf8_lossy(&stopped.stderr)
        );
        let summary = summary_without_timing(&interrupted, &[]);
        assert_eq!(summary["stop_reason"], "interrupted");
        // The last row is the step the run stopped in; the figures are drawn.
        let text = std::fs::read_to_string(&series).unwrap();
        let last_row = text.lines().last().unwrap();
        let last: f64 = last_row.split(',').next().unwrap().parse().unwrap();
        assert_eq!(last, summary["time"].as_f64().unwrap());
        assert!(interrupted.join("deformation.svg").exists());
        assert!(interrupted.join("checkpoint.bin").exists());
        let resumed = dem2d(&["resume", &interrupted_text, "--quiet"]);
        assert!(
            resumed.status.success(),
            "{}",
            String::from_utf8_lossy(&resumed.stderr)
        );
        assert_same_outputs(&whole, &interrupted, &["timeseries.csv"], &[]);
    }
}

#[test]
fn a_checkpoint_of_another_scene_or_version_or_a_damaged_one_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (first, second) = (dir.path().join("first"), dir.path().join("second"));
    run_folder(
        &resolved("small", &["run.engine=\"reference\"", "run.t_end=2e-4"]),
        &first,
        false,
        &mut [],
        &Cancel::new(),
    )
    .unwrap();
    let other = resolved(
        "small",
        &[
            "run.engine=\"reference\"",
            "run.t_end=2e-4",
            "contact.friction=0.3",
        ],
    );
    run_folder(&other, &second, false, &mut [], &Cancel::new()).unwrap();
    let (first_text, second_text) = (first.to_str().unwrap(), second.to_str().unwrap());
    assert_bad_input(
        &["resume", first_text, "--set", "contact.p_pl=2e9"],
        &["--set", "contact.p_pl", "run.t_end"],
    );
    assert_bad_input(
        &["resume", first_text, "--set", "run.t_end=1.5e-4"],
        &["run.t_end", "later"],
    );
    let checkpoint = first.join("checkpoint.bin");
    let bytes = std::fs::read(&checkpoint).unwrap();
    std::fs::copy(&checkpoint, second.join("checkpoint.bin")).unwrap();
    assert_bad_input(
        &["resume", second_text],
        &["checkpoint", "contact.friction"],
    );
    std::fs::write(&checkpoint, &bytes[..bytes.len() / 2]).unwrap();
    assert_bad_input(&["resume", first_text], &["checkpoint.bin", "damaged"]);
    let mut flipped = bytes.clone();
    flipped[bytes.len() / 2] ^= 1 << 3;
    std::fs::write(&checkpoint, &flipped).unwrap();
    assert_bad_input(
        &["resume", first_text],
        &["checkpoint.bin", "damaged", "checksum"],
    );
    let mut other_version = bytes.clone();
    // The header: magic string, then the format number (a one-byte varint).
    let format_at = 1 + "dem2d checkpoint".len();
    other_version[format_at] += 1;
    std::fs::write(&checkpoint, &other_version).unwrap();
    assert_bad_input(&["resume", first_text], &["checkpoint.bin", "format 5"]);
    std::fs::remove_file(&checkpoint).unwrap();
    assert_bad_input(&["resume", first_text], &["checkpoint.bin"]);
    // A file the checkpoint continues, gone: the folder's fault (it was "cannot write", exit 1).
    std::fs::write(&checkpoint, &bytes).unwrap();
    std::fs::remove_file(first.join("timeseries.csv")).unwrap();
    assert_bad_input(&["resume", first_text], &["timeseries.csv", "missing"]);
    assert!(first.join("summary.json").exists());
}

#[test]
fn a_checkpoint_with_any_one_bit_flipped_is_refused_on_both_engines() {
    // Issue 23: of 40 flipped offsets none was refused and 6 gave other results. Here 400
    // offsets spread over the file, the header and the checksum included, on each engine.
    let dir = tempfile::tempdir().unwrap();
    for engine in ["reference", "rapier"] {
        let out = dir.path().join(engine);
        let engine = format!("run.engine={engine}");
        let prepared = resolved("small", &[&engine, "run.t_end=2e-4"]);
        run_folder(&prepared, &out, false, &mut [], &Cancel::new()).unwrap();
        let path = out.join("checkpoint.bin");
        let bytes = std::fs::read(&path).unwrap();
        assert!(checkpoints::read(&path, &prepared.scene).is_ok());
        let stride = (bytes.len() / 400).max(1);
        let offsets = (0..bytes.len())
            .step_by(stride)
            .chain(bytes.len() - 4..bytes.len());
        for offset in offsets {
            let mut damaged = bytes.clone();
            damaged[offset] ^= 1 << (offset % 8);
            std::fs::write(&path, &damaged).unwrap();
            assert!(
                checkpoints::read(&path, &prepared.scene).is_err(),
                "{engine}: a flip at byte {offset} of {} was accepted",
                bytes.len()
            );
        }
    }
}

#[test]
fn a_run_that_goes_unstable_keeps_its_last_balanced_checkpoint_and_exits_3() {
    // Issue 23: a checkpoint of the exploded state was written and the exit code said
    // "interrupted". A checkpoint is now written only after its step's balance holds: here one
    // is due at every step.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let settings = [
        "--set",
        "run.engine=reference",
        "--set",
        "run.max_energy_error=1e-9",
        "--set",
        "run.dt=5e-7",
        "--set",
        "run.checkpoint_interval=5e-7",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    let stopped = dem2d(&[&["run", "small"], &settings[..]].concat());
    assert_eq!(stopped.status.code(), Some(3));
    let summary = summary_without_timing(&out, &[]);
    assert!(summary["stop_reason"]
        .as_str()
        .unwrap()
        .starts_with("unstable: energy error"));
    let prepared = rerun_of(&out, &[]);
    let saved = checkpoints::read(&out.join("checkpoint.bin"), &prepared.scene).unwrap();
    let saved_at = saved.engine.core.steps();
    let stopped_at = summary["steps"].as_u64().unwrap();
    assert!(saved_at < stopped_at, "{saved_at} {stopped_at}");
}

#[test]
fn a_resumed_run_keeps_the_reason_of_its_step() {
    // Issue 23: the reason changed from "auto: …" to "given (run.dt)" on resume, because the
    // folder's scene.toml gives the resolved step as a value. The checkpoint keeps it.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let first = run_folder(
        &resolved("small", &["run.engine=\"reference\"", "run.t_end=2e-4"]),
        &out,
        false,
        &mut [],
        &Cancel::new(),
    )
    .unwrap();
    assert!(
        first.dt_reason.starts_with("auto: 0.05"),
        "{}",
        first.dt_reason
    );
    let resumed = resume_folder(&out, &["run.t_end=4e-4".into()], false, &Cancel::new()).unwrap();
    assert_eq!(resumed.dt_reason, first.dt_reason);
}

#[test]
fn the_every_step_pipeline_resumes_to_the_bits_of_the_run_that_never_stopped() {
    // Issue 23: resumed, its series parted from the whole run's by up to 1.7e-6 relative (here
    // from row 72 on): the piston's body sat at face + thickness/2, and y + t/2 − t/2 is not
    // y. With the piston a half-space its body sits at the face.
    let dir = tempfile::tempdir().unwrap();
    let (long, short) = (dir.path().join("long"), dir.path().join("short"));
    let settings = [
        "run.engine=\"rapier\"",
        "run.rapier_pipeline=\"every_step\"",
        "run.record_interval=1e-5",
    ];
    let with_end = |t_end: &str| {
        let mut all = settings.to_vec();
        all.push(t_end);
        resolved("small", &all)
    };
    run_folder(
        &with_end("run.t_end=2e-3"),
        &long,
        false,
        &mut [],
        &Cancel::new(),
    )
    .unwrap();
    run_folder(
        &with_end("run.t_end=7e-4"),
        &short,
        false,
        &mut [],
        &Cancel::new(),
    )
    .unwrap();
    let summary = resume_folder(&short, &["run.t_end=2e-3".into()], false, &Cancel::new()).unwrap();
    assert!(summary.stop_reason.completed());
    let series = |dir: &Path| std::fs::read(dir.join("timeseries.csv")).unwrap();
    assert!(series(&long) == series(&short));
}

#[test]
fn a_resume_needs_no_packing_file() {
    // Issue 23: resume read the packing file again, though the checkpoint holds the state; the
    // initial centres (against which the strain is read) are in the checkpoint now.
    let dir = tempfile::tempdir().unwrap();
    let packing = dir.path().join("packing.csv");
    let written = dem2d(&["packing", "small", "--out", packing.to_str().unwrap()]);
    assert!(written.status.success());
    let file = format!("packing.file=\"{}\"", packing.display());
    let settings = [
        "run.engine=\"reference\"",
        "packing.kind=\"file\"",
        file.as_str(),
        "run.record_interval=1e-5",
    ];
    let with_end = |t_end: &str| {
        let mut all = settings.to_vec();
        all.push(t_end);
        resolved("small", &all)
    };
    let (long, short) = (dir.path().join("long"), dir.path().join("short"));
    run_folder(
        &with_end("run.t_end=6e-4"),
        &long,
        false,
        &mut [],
        &Cancel::new(),
    )
    .unwrap();
    run_folder(
        &with_end("run.t_end=3e-4"),
        &short,
        false,
        &mut [],
        &Cancel::new(),
    )
    .unwrap();
    std::fs::remove_file(&packing).unwrap();
    let summary = resume_folder(&short, &["run.t_end=6e-4".into()], false, &Cancel::new()).unwrap();
    assert!(summary.stop_reason.completed());
    let series = |dir: &Path| std::fs::read(dir.join("timeseries.csv")).unwrap();
    assert!(series(&long) == series(&short));
}
