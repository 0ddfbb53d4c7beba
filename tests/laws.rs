//! The peers' laws against their closed forms, through the engine's binary collision
//! (`dem2d collide`), and each law through a whole piston run on both engines.
//!
//! Steel spheres, r = 0.01 m, E = 2e11 Pa, ν = 0.29, ρ = 7800 kg/m³, head-on, frictionless: the
//! scene of `bench/peers/`.

mod common;

use common::{dem2d, scene};
use dem2d::studies::collide::{Collider, CollisionReport, Impact};

/// E* = E/(2(1 − ν²)), R* = r/2 and m* = m/2 of the steel pair.
const E: f64 = 2.0e11;
const NU: f64 = 0.29;
const R: f64 = 0.01;

fn effective_modulus() -> f64 {
    E / (2.0 * (1.0 - NU * NU))
}

fn reduced_mass() -> f64 {
    0.5 * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3) * 7.8e3
}

/// One head-on collision at `speed` under the law `settings` set.
fn collide(settings: &[&str], speed: f64) -> CollisionReport {
    let mut all = vec!["material.youngs_modulus=2e11", "contact.friction=0"];
    all.extend_from_slice(settings);
    let impact = Impact {
        speed,
        angle_degrees: 0.0,
        spin: 0.0,
    };
    Collider::new(&scene(&all), impact)
        .unwrap()
        .collide(None)
        .unwrap()
}

/// Thornton & Ning's yield overlap x_y (full overlap) and force F_y at yield stress `p_y`.
fn yield_point(p_y: f64) -> (f64, f64) {
    let (e, radius) = (effective_modulus(), 0.5 * R);
    let overlap = radius * (std::f64::consts::PI * p_y / (2.0 * e)).powi(2);
    (overlap, 4.0 / 3.0 * e * radius.sqrt() * overlap.powf(1.5))
}

#[test]
fn thornton_ning_restitution_is_their_closed_form_and_falls_as_the_speed_to_the_minus_quarter() {
    // Thornton & Ning (1998): with V_y the speed at which the Hertz contact yields,
    // e = √(6√3/5)·√(1 − (V_y/V)²/6)·[(V_y/V)/((V_y/V) + 2√(6/5 − (V_y/V)²/5))]^{1/4}.
    let (x_y, f_y) = yield_point(1e9);
    let yield_speed = (2.0 * 0.4 * f_y * x_y / reduced_mass()).sqrt();
    let closed = |v: f64| {
        let q = yield_speed / v;
        (6.0 * 3f64.sqrt() / 5.0f64).sqrt()
            * (1.0 - q * q / 6.0).sqrt()
            * (q / (q + 2.0 * (1.2 - 0.2 * q * q).sqrt())).powf(0.25)
    };
    let mut previous: Option<(f64, f64)> = None;
    for speed in [0.1, 0.3, 1.0, 3.0, 10.0, 30.0] {
        let report = collide(&["contact.law=\"thornton_ning\""], speed);
        assert!(report.yielded, "{report:?}");
        // Measured: 4.8e-8 to 2.0e-7 apart at the automatic 2000 steps a contact.
        assert!(
            (report.restitution / closed(speed) - 1.0).abs() < 2e-6,
            "{speed} m/s: {} vs {}",
            report.restitution,
            closed(speed)
        );
        assert!(report.energy_error.abs() < 1e-7, "{report:?}");
        if let Some((v, e)) = previous {
            // d ln e / d ln V tends to −1/4: measured −0.232 between 0.1 and 0.3 m/s, −0.2498
            // between 10 and 30.
            let slope = (report.restitution / e).ln() / (speed / v).ln();
            assert!(
                slope < 0.0 && (speed < 30.0 || (slope + 0.25).abs() < 1e-3),
                "{slope}"
            );
        }
        previous = Some((speed, report.restitution));
    }
    let below = collide(&["contact.law=\"thornton_ning\""], 0.5 * yield_speed);
    assert!(
        !below.yielded && (below.restitution - 1.0).abs() < 1e-6,
        "{below:?}"
    );
}

#[test]
fn liggghts_unloading_returns_the_work_of_its_curve() {
    // Head-on, the pair leaves with e² = U/W: W(x_m) = ½m*V² is the loading work, U what the
    // unloading curve F = F_m − C*(x_m^{3/2} − x^{3/2}) returns down to F = 0 (bench/peers).
    let (x_y, f_y) = yield_point(1e9);
    let e_star = effective_modulus();
    let hertz = 4.0 / 3.0 * e_star * (0.5 * R).sqrt();
    let slope = std::f64::consts::PI * 1e9 * 0.5 * R;
    for speed in [0.1, 1.0, 10.0] {
        let work = 0.5 * reduced_mass() * speed * speed;
        // W = (2/5)F_y x_y + F_y s + ½k s², s = x_m − x_y.
        let c = 0.4 * f_y * x_y - work;
        let s = (-f_y + (f_y * f_y - 2.0 * slope * c).sqrt()) / slope;
        let (max, force) = (x_y + s, f_y + slope * s);
        let residual = (max.powf(1.5) - force / hertz).powf(2.0 / 3.0);
        let returned = (force - hertz * max.powf(1.5)) * (max - residual)
            + 0.4 * hertz * (max.powf(2.5) - residual.powf(2.5));
        let expected = (returned / work).sqrt();
        let report = collide(
            &[
                "contact.law=\"thornton_ning\"",
                "contact.thornton_ning.unloading=\"liggghts\"",
            ],
            speed,
        );
        assert!(
            (report.restitution / expected - 1.0).abs() < 2e-6,
            "{speed} m/s: {} vs {expected}",
            report.restitution
        );
        // The flat left is where the curve from the overlap reached comes down to 0.
        let reached = 2.0 * report.max_approach;
        let peak = f_y + slope * (reached - x_y);
        let flat = (reached.powf(1.5) - peak / hertz).powf(2.0 / 3.0);
        assert!(
            (report.residual_approach / (0.5 * flat) - 1.0).abs() < 1e-9,
            "{report:?}"
        );
        assert!((flat / residual - 1.0).abs() < 1e-5);
    }
}

#[test]
fn walton_braun_restitution_is_the_root_of_the_stiffness_ratio_at_every_speed() {
    for (k1, k2) in [(1e7f64, 2e7f64), (3.76e7, 1.5e8)] {
        let settings = [
            "contact.law=\"walton_braun\"".to_string(),
            format!("contact.walton_braun.loading_stiffness={k1}"),
            format!("contact.walton_braun.unloading_stiffness={k2}"),
        ];
        let settings: Vec<&str> = settings.iter().map(String::as_str).collect();
        for speed in [0.1, 1.0, 10.0] {
            let report = collide(&settings, speed);
            let expected = (k1 / k2).sqrt();
            assert!(
                (report.restitution / expected - 1.0).abs() < 1e-6,
                "{k1} {k2} {speed}: {report:?}"
            );
            // What the spring did not give back is the plastic account's.
            let lost = 0.5 * reduced_mass() * speed * speed * (1.0 - expected * expected);
            assert!(
                (report.plastic_energy / lost - 1.0).abs() < 1e-5,
                "{report:?}"
            );
        }
    }
}

#[test]
fn a_tsuji_dashpot_gives_one_restitution_at_every_speed_and_books_its_loss_as_e_visc() {
    let alpha = [
        "contact.law=\"viscoelastic_hertz\"",
        "contact.viscoelastic_hertz.alpha=0.5",
    ];
    let reports: Vec<CollisionReport> = [0.1, 1.0, 10.0]
        .iter()
        .map(|&v| collide(&alpha, v))
        .collect();
    for (report, speed) in reports.iter().zip([0.1, 1.0, 10.0]) {
        // Hertz and the dashpot scale alike with V: measured equal to 1e-10.
        assert!(
            (report.restitution / reports[1].restitution - 1.0).abs() < 1e-8,
            "{report:?}"
        );
        let lost = 0.5 * reduced_mass() * speed * speed * (1.0 - report.restitution.powi(2));
        let viscous = report.viscous_energy.expect("a viscous account");
        assert!((viscous / lost - 1.0).abs() < 1e-5, "{report:?}");
        assert_eq!(report.plastic_energy, 0.0);
    }
    let undamped = collide(
        &[
            "contact.law=\"viscoelastic_hertz\"",
            "contact.viscoelastic_hertz.alpha=0",
        ],
        1.0,
    );
    assert!((undamped.restitution - 1.0).abs() < 1e-8, "{undamped:?}");
}

#[test]
fn the_dashpot_ledger_closes_to_second_order_in_the_step() {
    let error = |dt: &str| {
        let setting = format!("run.dt={dt}");
        collide(
            &["contact.law=\"viscoelastic_hertz\"", setting.as_str()],
            1.0,
        )
        .energy_error
        .abs()
    };
    let (coarse, fine) = (error("3e-8"), error("1.5e-8"));
    // Measured: 3.80e-7 and 9.53e-8, a ratio of 3.98.
    let order = (coarse / fine).log2();
    assert!((order - 2.0).abs() < 0.1, "{coarse} {fine}: order {order}");
}

#[test]
fn every_law_runs_the_piston_experiment_to_the_same_bits_on_both_engines() {
    let dir = tempfile::tempdir().unwrap();
    for law in ["thornton_ning", "walton_braun", "viscoelastic_hertz"] {
        let series = |engine: &str| {
            let out = dir.path().join(format!("{law}-{engine}"));
            let run = dem2d(&[
                "run",
                "small",
                "--quiet",
                "--engine",
                engine,
                "--out",
                out.to_str().unwrap(),
                "--set",
                &format!("contact.law=\"{law}\""),
                "--set",
                "run.t_end=2e-3",
            ]);
            assert!(
                run.status.success(),
                "{law} on {engine}: {}",
                String::from_utf8_lossy(&run.stderr)
            );
            let summary: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                    .unwrap();
            assert_eq!(summary["stop_reason"], "completed", "{law}");
            assert!(
                summary["max_energy_error"].as_f64().unwrap() < 1e-4,
                "{law}: {summary}"
            );
            (std::fs::read(out.join("timeseries.csv")).unwrap(), summary)
        };
        let (reference, summary) = series("reference");
        let (rapier, _) = series("rapier");
        assert!(reference == rapier, "{law}: the engines differ");
        let header = String::from_utf8_lossy(&reference[..200]).to_string();
        // Only the dashpot law has a viscous column; the plastic laws book E_pl.
        assert_eq!(
            header.contains("E_visc"),
            law == "viscoelastic_hertz",
            "{header}"
        );
        let plastic = summary["energies"]["E_pl"].as_f64().unwrap();
        assert_eq!(
            plastic > 0.0,
            law != "viscoelastic_hertz",
            "{law}: {summary}"
        );
    }
}
