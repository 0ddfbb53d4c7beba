//! Helpers the test files share: the binary, its refusals, and scenes by their keys.
// Each test file uses some of these.
#![allow(dead_code)]

use std::process::{Command, Output};

use dem2d::scene::{Resolved, Scene};

/// `dem2d ARGS` run from the source tree, its output captured.
pub fn dem2d(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dem2d"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the binary runs")
}

/// `dem2d ARGS`, which must succeed (its stderr shown when it does not).
pub fn succeed(args: &[&str]) {
    let done = dem2d(args);
    assert!(
        done.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&done.stderr)
    );
}

/// `dem2d ARGS` exits 2 with nothing on stdout and one line on stderr that names every one of
/// `names`.
pub fn assert_bad_input(args: &[&str], names: &[&str]) {
    let out = dem2d(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: {stderr}");
    for name in names {
        assert!(
            stderr.contains(name),
            "{args:?} should name {name}: {stderr}"
        );
    }
    assert!(out.stdout.is_empty(), "{args:?}");
}

/// The default scene with `settings` (`KEY=VALUE`).
pub fn scene(settings: &[&str]) -> Scene {
    let settings: Vec<String> = settings.iter().map(|s| s.to_string()).collect();
    Scene::with_overrides(&settings).unwrap()
}

/// The experiment or scene file `name` with `settings`, run into the folder `out` to its end.
pub fn completed(name: &str, settings: &[&str], out: &std::path::Path) -> dem2d::run::Summary {
    let summary = dem2d::output::observers::run_folder(
        &resolved(name, settings),
        out,
        false,
        &mut [],
        &dem2d::run::interrupt::Cancel::new(),
    )
    .unwrap();
    assert!(summary.stop_reason.completed(), "{summary:?}");
    summary
}

/// The keys of `summary.json` that measure the machine.
pub const TIMING: [&str; 4] = [
    "wall_seconds",
    "particle_steps_per_second",
    "phase_seconds",
    "rapier_step_seconds",
];

/// The folder `dir`'s `summary.json` without the keys that measure the machine and without
/// `skip`.
pub fn summary_without(dir: &std::path::Path, skip: &[&str]) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let mut summary: serde_json::Value = serde_json::from_str(&text).unwrap();
    let fields = summary.as_object_mut().unwrap();
    for key in TIMING.iter().chain(skip) {
        fields.remove(*key);
    }
    summary
}

/// The experiment or scene file `name` with `settings`.
pub fn load(name: &str, settings: &[&str]) -> Scene {
    let settings: Vec<String> = settings.iter().map(|s| s.to_string()).collect();
    Scene::load(name, &settings).unwrap().0
}

/// The experiment or scene file `name` with `settings`, resolved.
pub fn resolved(name: &str, settings: &[&str]) -> Resolved {
    let settings: Vec<String> = settings.iter().map(|s| s.to_string()).collect();
    let (scene, path) = Scene::load(name, &settings).unwrap();
    Resolved::new(&scene, &path).unwrap()
}

/// Uniform deviates in [0, 1) from a 64-bit linear congruential generator started at `seed`:
/// the same numbers on every machine, for tests that scatter elements.
pub fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The paper's law and its springs as a scene sets them, for the closed forms of the tests.
pub struct Paper {
    /// Element radius r (m).
    pub radius: f64,
    /// Hertz constant C (N/m^{3/2}).
    pub hertz: f64,
    /// Friction coefficient C_k.
    pub friction: f64,
    /// Tangential stiffness C_s (N/m).
    pub shear_stiffness: f64,
    law: dem2d::contact::laws::danylenko_mykulyak::DanylenkoMykulyak,
}

impl Paper {
    /// Yield approach δ_pl (m).
    pub fn yield_approach(&self) -> f64 {
        self.law.yield_approach()
    }
}

/// The paper's constants of `scene`.
pub fn paper(scene: &Scene) -> Paper {
    let law = scene.contact.paper_law(&scene.material);
    let springs = scene.tangential();
    Paper {
        radius: law.radius,
        hertz: law.hertz,
        friction: springs.friction,
        shear_stiffness: springs.shear_stiffness,
        law,
    }
}
