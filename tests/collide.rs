//! Binary collisions against closed forms derived from the paper's equations (docs/model.md §3–4, §7).
//!
//! Two identical elements of mass m approach at relative speed V. With the half overlap δ the
//! relative coordinate obeys `m δ̈ = −F_n(δ)` (reduced mass m/2, full overlap 2δ), and the work
//! of the pair is `2∫F_n dδ`, so the initial kinetic energy `K = mV²/4` is stored as
//! `(4/5)Cδ^{5/2}` on the Hertz branch and as `2∫2π r P_pl δ dδ` on the plastic branch.

mod common;

use common::scene;

use dem2d::scene::Scene;
use dem2d::studies::collide::{Collider, CollisionReport, Impact, Sample};

fn head_on(speed: f64) -> Impact {
    Impact {
        speed,
        angle_degrees: 0.0,
        spin: 0.0,
    }
}

fn collide_once(scene: &Scene, impact: Impact) -> CollisionReport {
    Collider::new(scene, impact).unwrap().collide(None).unwrap()
}

fn relative_error(found: f64, expected: f64) -> f64 {
    (found / expected - 1.0).abs()
}

/// `∫_0^1 dx/√(1 − x^{5/2})`, by x = 1 − u² (which removes the end-point singularity) and
/// Simpson's rule.
fn hertz_time_integral() -> f64 {
    let integrand = |u: f64| {
        if u == 0.0 {
            // 1 − (1 − u²)^{5/2} ≈ (5/2)u², so 2u/√(…) → 2/√(5/2).
            2.0 / 2.5f64.sqrt()
        } else {
            2.0 * u / (1.0 - (1.0 - u * u).powf(2.5)).sqrt()
        }
    };
    let n = 20_000;
    let h = 1.0 / n as f64;
    let mut sum = integrand(0.0) + integrand(1.0);
    for k in 1..n {
        sum += if k % 2 == 1 { 4.0 } else { 2.0 } * integrand(k as f64 * h);
    }
    sum * h / 3.0
}

#[test]
fn elastic_collision_has_hertz_max_approach_and_contact_time() {
    let scene = scene(&["contact.friction=0"]);
    let (c, m) = (common::paper(&scene).hertz, scene.inertia().mass);
    for speed in [0.01, 1.0, 30.0] {
        let report = collide_once(&scene, head_on(speed));
        let max_approach = (5.0 * m * speed * speed / (16.0 * c)).powf(0.4);
        let contact_time = 4.0 * hertz_time_integral() * max_approach / speed;
        // dt = t_c/2000: the sampled peak and the interpolated separation are off by O(dt²).
        assert!(
            relative_error(report.max_approach, max_approach) < 1e-6,
            "{report:?}"
        );
        assert!(
            relative_error(report.contact_time, contact_time) < 1e-6,
            "{report:?}"
        );
        assert!((report.restitution - 1.0).abs() < 1e-8, "{report:?}");
        assert_eq!(report.residual_approach, 0.0);
        assert_eq!(report.plastic_energy, 0.0);
    }
}

/// Restitution, residual approach and plastic energy of a head-on elastic-plastic collision.
fn plastic_closed_form(scene: &Scene, speed: f64) -> (f64, f64, f64) {
    let law = common::paper(scene);
    let (c, m, r) = (law.hertz, scene.inertia().mass, law.radius);
    let slope = 2.0 * std::f64::consts::PI * r * scene.contact.p_pl;
    let yield_approach = (slope / c).powi(2);
    let kinetic = m * speed * speed / 4.0;
    let elastic_capacity = 0.8 * c * yield_approach.powf(2.5);
    if kinetic <= elastic_capacity {
        return (1.0, 0.0, 0.0);
    }
    // K = (4/5)Cδ_pl^{5/2} + 2π r P_pl (δ_m² − δ_pl²).
    let max_approach = (yield_approach.powi(2) + (kinetic - elastic_capacity) / slope).sqrt();
    let residual = max_approach - (slope * max_approach / c).powf(2.0 / 3.0);
    let returned = 0.8 * c * (max_approach - residual).powf(2.5);
    ((returned / kinetic).sqrt(), residual, kinetic - returned)
}

#[test]
fn elastic_plastic_collision_matches_closed_form_from_no_yield_to_strongly_plastic() {
    let scene = scene(&[
        "material.youngs_modulus=2e11",
        "contact.p_pl=1e9",
        "contact.friction=0",
    ]);
    let law = common::paper(&scene);
    let m = scene.inertia().mass;
    // Speed at which the contact just reaches δ_pl: mV²/4 = (4/5)Cδ_pl^{5/2}.
    let yield_speed = (3.2 * law.hertz * law.yield_approach().powf(2.5) / m).sqrt();
    for factor in [0.5, 0.99, 1.5, 3.0, 10.0, 30.0] {
        let speed = factor * yield_speed;
        let report = collide_once(&scene, head_on(speed));
        let (restitution, residual, plastic) = plastic_closed_form(&scene, speed);
        assert_eq!(report.yielded, factor > 1.0, "{report:?}");
        assert!(
            (report.restitution - restitution).abs() < 1e-6,
            "{factor}: {report:?}"
        );
        if residual == 0.0 {
            assert_eq!(report.residual_approach, 0.0);
            assert_eq!(report.plastic_energy, 0.0);
        } else {
            assert!(
                relative_error(report.residual_approach, residual) < 1e-5,
                "{report:?}"
            );
            assert!(
                relative_error(report.plastic_energy, plastic) < 1e-5,
                "{report:?}"
            );
        }
        assert!(report.energy_error.abs() < 1e-6, "{report:?}");
    }
}

#[test]
fn second_collision_below_e_v0_is_elastic_and_above_yields_again() {
    let scene = scene(&[
        "material.youngs_modulus=2e11",
        "contact.p_pl=1e9",
        "contact.friction=0",
    ]);
    let (c, m) = (common::paper(&scene).hertz, scene.inertia().mass);
    let speed = 5.0;
    for (factor, yields) in [(0.9, false), (1.1, true)] {
        let mut collider = Collider::new(&scene, head_on(speed)).unwrap();
        let first = collider.collide(None).unwrap();
        assert!(first.yielded && first.restitution < 0.9);
        let slower = factor * first.restitution * speed;
        collider.set_impact(head_on(slower));
        let second = collider.collide(None).unwrap();
        assert!(second.memory_reused);
        assert_eq!(second.yielded, yields, "{second:?}");
        if yields {
            assert!(second.plastic_energy > 0.0 && second.restitution < 1.0);
            assert!(second.residual_approach > first.residual_approach);
        } else {
            // Eq. (4): the remembered pair rebounds as a Hertz contact shifted by δ_k.
            assert_eq!(second.plastic_energy, 0.0);
            assert!((second.restitution - 1.0).abs() < 1e-6, "{second:?}");
            assert_eq!(second.residual_approach, first.residual_approach);
            let elastic_part = (5.0 * m * slower * slower / (16.0 * c)).powf(0.4);
            let expected = first.residual_approach + elastic_part;
            assert!(
                relative_error(second.max_approach, expected) < 1e-6,
                "{second:?}"
            );
        }
    }
}

#[test]
fn infinite_and_huge_plastic_limits_agree_exactly() {
    let impact = Impact {
        speed: 7.0,
        angle_degrees: 35.0,
        spin: 40.0,
    };
    for friction in ["contact.friction=0.1", "contact.friction=0"] {
        let elastic = collide_once(&scene(&["contact.p_pl=inf", friction]), impact);
        let huge = collide_once(&scene(&["contact.p_pl=1e30", friction]), impact);
        assert_eq!(elastic, huge, "{friction}");
    }
}

fn oblique(
    speed: f64,
    angle_degrees: f64,
    settings: &[&str],
) -> (Scene, Vec<Sample>, CollisionReport) {
    let scene = scene(settings);
    let mut collider = Collider::new(
        &scene,
        Impact {
            speed,
            angle_degrees,
            spin: 0.0,
        },
    )
    .unwrap();
    let mut samples = Vec::new();
    let report = collider.collide(Some(&mut samples)).unwrap();
    (scene, samples, report)
}

#[test]
fn sliding_turns_into_rolling_at_the_rate_of_the_equations() {
    // While the cap clips, F_s = −C_k F_n sign(w), and eqs. (7)–(9) with w = u_t − (r − δ)Σω
    // (u the relative velocity of the centres) give
    // dw/dt = 2F_s (1/m + (r − δ)²/I) − θ̇·u_n + δ̇·Σω, θ̇ = u_t/d the turn of the line of
    // centres: the slip falls in proportion to the normal impulse, at 2C_k(1/m + (r − δ)²/I)
    // per N·s, until it reaches zero and the contact sticks (rolls).
    // A stiff spring (C_s = 2.7e8 N/m: tangential period 2π/√(7C_s/m) ≈ 26 µs against a contact
    // of 230 µs) makes the rolling phase clean.
    let (scene, samples, _) = oblique(1.0, 8.0, &["contact.shear_stiffness=2.7e8"]);
    let (law, inertia) = (common::paper(&scene), scene.inertia());
    let w0 = samples[0].slip_velocity;
    let capped = |s: &Sample| {
        (s.shear_force.abs() - law.friction * s.normal_force).abs() <= 1e-9 * s.normal_force
    };
    let end = samples.iter().position(|s| !capped(s)).unwrap();
    assert!(
        end > 100 && end < samples.len() - 100,
        "slides, then rolls: {end}"
    );
    // The cap stops clipping once the slip is too small to load the spring faster than the
    // normal force grows: within a step or two of zero slip.
    assert!(
        samples[end].slip_velocity.abs() < 1e-2 * w0,
        "{:?}",
        samples[end]
    );

    let rate = |approach: f64| {
        let lever = law.radius - approach;
        2.0 * law.friction * (1.0 / inertia.mass + lever * lever / inertia.moment)
    };
    let mut predicted = w0;
    for pair in samples[..end].windows(2) {
        let impulse = pair[1].normal_impulse - pair[0].normal_impulse;
        let approach = 0.5 * (pair[0].approach + pair[1].approach);
        let rise = pair[1].approach - pair[0].approach;
        let turn = 0.5 * (pair[0].tangential_velocity + pair[1].tangential_velocity)
            / (2.0 * (law.radius - approach));
        let spin_sum = 0.5 * (pair[0].spin_sum + pair[1].spin_sum);
        // u_n dt = −dd = 2dδ.
        predicted += -impulse * rate(approach) + turn * 2.0 * rise + rise * spin_sum;
    }
    let found = samples[end - 1].slip_velocity;
    // The trapezoidal sums are second order in dt = t_c/2000 (measured: 4e-9·w0 apart).
    assert!(
        (found - predicted).abs() < 1e-6 * w0,
        "{found} vs {predicted} (w0 = {w0})"
    );
    // For spheres and δ ≪ r the slip vanishes at J_n = w0·m/(7C_k).
    let zero_slip = samples.iter().position(|s| s.slip_velocity <= 0.0).unwrap();
    let rolling_from = samples[zero_slip].normal_impulse;
    let expected = w0 * inertia.mass / (7.0 * law.friction);
    assert!(
        relative_error(rolling_from, expected) < 0.01,
        "{rolling_from} vs {expected}"
    );

    // Rolling: the slip only oscillates on the spring. With μ_t = m/7, ½μ_t w² + F_s²/(2C_s)
    // is conserved while sticking, so |w| ≤ C_k F_n,max / √(C_s μ_t).
    let max_force = samples.iter().map(|s| s.normal_force).fold(0.0, f64::max);
    let bound = law.friction * max_force / (law.shear_stiffness * inertia.mass / 7.0).sqrt();
    let later = samples[zero_slip..]
        .iter()
        .map(|s| s.slip_velocity.abs())
        .fold(0.0, f64::max);
    assert!(later <= bound && bound < 0.2 * w0, "{later} vs {bound}");
}

#[test]
fn a_fast_grazing_impact_slides_throughout() {
    // Sliding all the way: Δw = −7C_k J_n/m for spheres (1/m + r²/I = 7/(2m)), J_n = m(1+e)v_n/2.
    let (scene, samples, report) = oblique(2.0, 60.0, &[]);
    let (law, m) = (common::paper(&scene), scene.inertia().mass);
    let w0 = samples[0].slip_velocity;
    let impulse = samples.last().unwrap().normal_impulse;
    let predicted = w0 - 7.0 * law.friction * impulse / m;
    let found = -report.tangential_restitution.unwrap() * w0;
    // (r − δ)² vs r² and the turning line of centres: δ/r < 0.5 % here.
    assert!(
        (found - predicted).abs() < 0.01 * (w0 - predicted).abs(),
        "{found} vs {predicted}"
    );
    assert!(report.friction_energy > 0.0);
}

#[test]
fn discs_collide_with_disc_mass_and_disc_inertia() {
    // A disc of thickness 2r: m = 2π r³ ρ, I = m r²/2. Head on and frictionless, the Hertz
    // closed form with that mass; sliding throughout, Δw = −2C_k J_n (1/m + r²/I) = −6C_k J_n/m
    // (against −7C_k J_n/m for spheres) and each disc's spin changes by r·C_k J_n/I.
    let disc = scene(&["material.shape=\"disc\"", "contact.friction=0"]);
    let (c, m) = (common::paper(&disc).hertz, disc.inertia().mass);
    let r = disc.material.radius;
    let expected_mass = 2.0 * std::f64::consts::PI * r.powi(3) * disc.material.density;
    assert!(relative_error(m, expected_mass) < 1e-12);
    let speed = 1.0;
    let report = collide_once(&disc, head_on(speed));
    let max_approach = (5.0 * m * speed * speed / (16.0 * c)).powf(0.4);
    let contact_time = 4.0 * hertz_time_integral() * max_approach / speed;
    assert!(relative_error(report.max_approach, max_approach) < 1e-6);
    assert!(relative_error(report.contact_time, contact_time) < 1e-6);

    let (scene, samples, report) = oblique(2.0, 60.0, &["material.shape=\"disc\""]);
    let (law, inertia) = (common::paper(&scene), scene.inertia());
    assert!(relative_error(inertia.moment, 0.5 * inertia.mass * r * r) < 1e-12);
    let w0 = samples[0].slip_velocity;
    let impulse = samples.last().unwrap().normal_impulse;
    let predicted = w0 - 6.0 * law.friction * impulse / inertia.mass;
    let found = -report.tangential_restitution.unwrap() * w0;
    // (r − δ)² vs r² and the turning line of centres: δ/r < 0.5 % here.
    assert!(
        (found - predicted).abs() < 0.01 * (w0 - predicted).abs(),
        "{found} vs {predicted}"
    );
    let spin = r * law.friction * impulse / inertia.moment;
    for after in report.spin_after {
        assert!(
            relative_error(after.abs(), spin) < 0.01,
            "{after} vs {spin}"
        );
    }
}

#[test]
fn energy_balance_converges_at_second_order_in_dt() {
    // The largest imbalance during an oblique, spinning, plastic, frictional collision. (After
    // separation the smooth O(dt²) part of Verlet's error cancels and what is left comes from
    // the non-smooth onset of F ∝ δ^{3/2}, so the end value is not the measure.)
    let base = ["material.youngs_modulus=2e11", "contact.p_pl=1e9"];
    let impact = Impact {
        speed: 5.0,
        angle_degrees: 30.0,
        spin: 20.0,
    };
    let reference_dt = Collider::new(&scene(&base), impact).unwrap().dt() * 20.0;
    let errors: Vec<f64> = [1.0, 2.0, 4.0]
        .iter()
        .map(|div| {
            let dt = format!("run.dt={}", reference_dt / div);
            let report = collide_once(&scene(&[base[0], base[1], &dt]), impact);
            assert!(report.yielded && report.friction_energy > 0.0);
            report.max_energy_error
        })
        .collect();
    for pair in errors.windows(2) {
        let order = (pair[0] / pair[1]).log2();
        assert!(order >= 1.8, "order {order}, errors {errors:?}");
    }
}

#[test]
fn grazing_impacts_resolve_their_short_contact_and_keep_restitution_at_one() {
    // The automatic step is also bounded by the free flight through overlap, 4 r v_n/V². (The
    // normal restitution, measured along the lines of centres at touch and at separation, is
    // then within 8e-4 of 1 at 89.9°, where the line turns by a tenth of a degree while in
    // contact; it was 1.0046 with the step from the normal speed alone, and 1.077 at 89.99°.)
    for angle_degrees in [89.5, 89.9, 89.99, 89.999] {
        let impact = Impact {
            speed: 1.0,
            angle_degrees,
            spin: 0.0,
        };
        let report = collide_once(&scene(&[]), impact);
        assert!(
            report.steps >= 1000,
            "{angle_degrees}: {} steps",
            report.steps
        );
        assert!(
            (report.restitution - 1.0).abs() < 1e-3,
            "{angle_degrees}: e = {}",
            report.restitution
        );
        assert!(
            report.energy_error.abs() < 1e-9,
            "{angle_degrees}: {}",
            report.energy_error
        );
    }
}

#[test]
fn a_collision_stops_on_its_energy_criterion_and_refuses_unresolvable_overlaps() {
    let spinning = Impact {
        speed: 1.0,
        angle_degrees: 0.0,
        spin: 1e300,
    };
    let stopped = Collider::new(&scene(&[]), spinning).unwrap().collide(None);
    assert!(
        matches!(
            stopped,
            Err(dem2d::studies::collide::CollideError::Energy { .. })
        ),
        "{stopped:?}"
    );
    // A given step too small for the contact to end within the budget is refused up front.
    assert!(matches!(
        Collider::new(&scene(&["run.dt=1e-300"]), head_on(1.0)),
        Err(dem2d::studies::collide::CollideError::Input(_))
    ));
    let crawling = Impact {
        speed: 1e-12,
        angle_degrees: 0.0,
        spin: 0.0,
    };
    assert!(matches!(
        Collider::new(&scene(&[]), crawling),
        Err(dem2d::studies::collide::CollideError::Input(_))
    ));
}

#[test]
fn without_memory_every_repeated_collision_is_a_first_one() {
    let settings = ["material.youngs_modulus=2e11", "contact.p_pl=1e9"];
    let impact = head_on(5.0);
    let repeat = |memory: &str| -> Vec<CollisionReport> {
        let scene = scene(&[settings[0], settings[1], memory]);
        let mut collider = Collider::new(&scene, impact).unwrap();
        (0..3).map(|_| collider.collide(None).unwrap()).collect()
    };
    let forgetting = repeat("contact.memory=false");
    assert!(forgetting.iter().all(|r| !r.memory_reused && r.yielded));
    assert_eq!(forgetting[1].restitution, forgetting[0].restitution);
    assert_eq!(
        forgetting[2].residual_approach,
        forgetting[0].residual_approach
    );
    let remembering = repeat("contact.memory=true");
    assert!(remembering[1].memory_reused);
    assert!(remembering[1].restitution > remembering[0].restitution);
}
