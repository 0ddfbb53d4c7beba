//! The time step (docs/model.md §6): the stability estimate of velocity Verlet for a scene, and the automatic step.
//!
//! Velocity Verlet is stable for `ω_max·dt < 2`. A contact whose force is `F` has normal
//! stiffness `κ = dF_n/dδ̃ = (3/4)·C·√δ` with `δ = (F/C)^{2/3}` (eq. 2 in the full overlap δ̃ = 2δ);
//! on the relative coordinate (reduced mass m/2) that is `ω² = 2κ/m`. An element pressed by `z`
//! such contacts has, by Gershgorin's bound, `ω² ≤ 2zκ/m`. The tangential spring acts on the
//! slip with effective mass `1/(2(1/m + r²/I))`, `ω_t² = 2zC_s(1/m + r²/I)`. We take `z = 6`
//! (hexagonal coordination) and, as an upper bound of any contact force, the whole piston force
//! `f_0` on one contact (walls alike: the mirror law gives the same ω), with the force of an
//! impact of the scene's initial motion ([`impact_force`]) and the weight of everything under
//! gravity added, both 0 in the paper's experiment. The piston of mass M
//! rests on about `n = W/2r` elements sharing its load: `ω_p² = n·κ_w(f_0/n)/M` with the
//! mirror-law stiffness `κ_w = dF/dδ_w = (3/2)C√δ_w`. The estimate is `dt_crit = 2/max(ω, ω_t,
//! ω_p)`; the automatic step is `dt_crit/20` (ω·dt ≤ 0.1), and not more than a hundredth of the
//! run. It also resolves the drive: at most `t_max/N` with `N` the steps per pulse of
//! [`Accuracy::pulse_steps`] (200, 400 at "fine"), so that a pulse shorter than the contacts'
//! period is not stepped over (a pulse of 1 ns fell between two steps and did no work). A given
//! `run.dt` must give the pulse at least [`MIN_PULSE_STEPS`].
//!
//! In a polydisperse medium (docs/model.md §16) the element bound is that of the lightest
//! element held by the stiffest contact it can make, `R* → r_min` (a much larger partner; a
//! plane, `R* = r_min/2`, is softer), with its own `1/m + r²/I`: a contact's stiffness at a
//! given force grows as `R*^{1/3}` and the mass as `r³`, so no other element is faster. The
//! piston's contacts and an impact are bounded by the largest element's mirror law.

use super::law::Law;
use super::setup::Inertia;
use crate::contact::law::{Body, Equivalent};

/// The fewest steps a given `run.dt` may give the drive's pulse `t_max`.
pub const MIN_PULSE_STEPS: f64 = 20.0;

/// Coordination number of the bound.
const NEIGHBOURS: f64 = 6.0;

/// The lightest element, its radius, and the law of the stiffest contact it can make; in a
/// medium of one size, the law and the scene's element.
fn lightest(law: &Law, inertia: &Inertia) -> (Law, Inertia, f64) {
    match law.sizes() {
        Some(sizes) => {
            let (smallest, _) = sizes.radius_range();
            let light = sizes.lightest();
            let stiffest = Equivalent {
                radius: 2.0 * smallest,
                mass: 2.0 * light.mass,
            };
            (law.between(stiffest), light, smallest)
        }
        None => (law.clone(), *inertia, law.radius()),
    }
}

/// The law of the largest element against a plane (its mirror image), with the largest mass;
/// in a medium of one size, the law.
fn largest(law: &Law) -> Law {
    match law.sizes() {
        Some(sizes) => {
            let (_, radius) = sizes.radius_range();
            let mass = sizes.heaviest().mass;
            law.between(Equivalent::of_wall(Body { radius, mass }))
        }
        None => law.clone(),
    }
}

/// `2/ω_max` (s) for contacts carrying up to `max_force` (N).
pub fn stability_limit(law: &Law, inertia: &Inertia, max_force: f64) -> f64 {
    let (normal, tangential) = squared_frequencies(law, inertia, max_force);
    2.0 / normal.max(tangential).sqrt()
}

/// The largest force (N) a motion of kinetic energy `energy` (J) can press into one contact:
/// that of the mirror law of a plane holding all of it, `F_w(δ_w)` with `E_w(δ_w) = energy`
/// (a pair of elements, softer, holds the same energy at a lower force). Found by bisection on
/// `δ_w` in `[0, r]`; `F_w(r)` if even the whole radius does not hold it. 0 for no motion.
pub fn impact_force(law: &Law, energy: f64) -> f64 {
    if energy <= 0.0 {
        return 0.0;
    }
    let law = &largest(law);
    let (mut low, mut high) = (0.0, law.radius());
    if law.wall_energy(high) <= energy {
        return law.wall_force(high);
    }
    for _ in 0..100 {
        let middle = 0.5 * (low + high);
        if law.wall_energy(middle) < energy {
            low = middle;
        } else {
            high = middle;
        }
    }
    law.wall_force(high)
}

/// `ω²` of the normal and the tangential contact (0 without springs).
fn squared_frequencies(law: &Law, inertia: &Inertia, max_force: f64) -> (f64, f64) {
    let (law, inertia, radius) = &lightest(law, inertia);
    // Against the centre distance (the full overlap 2δ).
    let stiffness = 0.5 * law.stiffness(max_force);
    let normal = 2.0 * NEIGHBOURS * stiffness / inertia.mass;
    let tangential = if law.has_friction() || law.has_wall_friction() {
        let radius = *radius;
        2.0 * NEIGHBOURS
            * law.tangential().shear_stiffness
            * (1.0 / inertia.mass + radius * radius / inertia.moment)
    } else {
        0.0
    };
    (normal, tangential)
}

/// What sets the stability estimate, with its scene keys (for messages): the piston on its
/// contacts, the tangential spring, or the elements' Hertz contacts.
pub fn limiting_term(
    law: &Law,
    inertia: &Inertia,
    max_force: f64,
    piston: &Piston,
) -> &'static str {
    let (normal, tangential) = squared_frequencies(law, inertia, max_force);
    if piston.stability_limit(law, max_force) < 2.0 / normal.max(tangential).sqrt() {
        "the piston on its contacts (piston.mass, piston.f0, piston.velocity, piston.speed)"
    } else if tangential > normal {
        "the tangential spring (contact.shear_stiffness, against material.density)"
    } else {
        "the elements' Hertz contacts (material.youngs_modulus, material.density, \
         material.thickness, piston.f0 and the impact of the initial motion)"
    }
}

/// How far under the stability estimate the automatic step stays (`run.accuracy`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Accuracy {
    /// `limit/2.5`: 8 × the default step. Measured on `paper-steel` (`dem2d tradeoff`): energy
    /// error 6·10⁻⁴, summary figures within 4 % of the finest run, far inside the spread between
    /// packings.
    Fast,
    /// `limit/20`.
    #[default]
    Default,
    /// `limit/40`: half the default step, a quarter of its energy error.
    Fine,
}

impl Accuracy {
    /// The fraction of the stability estimate the automatic step takes.
    pub fn fraction(self) -> f64 {
        match self {
            Accuracy::Fast => 0.4,
            Accuracy::Default => 0.05,
            Accuracy::Fine => 0.025,
        }
    }

    /// The fewest steps the automatic step gives the drive's pulse `t_max`. Measured on
    /// `small` with `piston.t_max = 1e-5` (where this bound sets the step; `--engine reference`):
    /// max_energy_error 1.0·10⁻⁴ at 100 steps a pulse, 2.5·10⁻⁵ at 200, 6.2·10⁻⁶ at 400. "fast"
    /// takes no fewer than "default": the balance is checked from 5 % of t_max on, and over the
    /// first steps of the pulse the work's quadrature is off by about 2.3/n² at step n (9.4 % at
    /// step 5, the first check at 100 steps a pulse; 2.2 % at step 10, the first at 200). Every
    /// named experiment resolves its pulse finer (at "fast": `paper-literal` 352 steps,
    /// `paper-steel` 759).
    pub fn pulse_steps(self) -> f64 {
        match self {
            Accuracy::Fast | Accuracy::Default => 200.0,
            Accuracy::Fine => 400.0,
        }
    }

    /// The largest energy error the level promises, where it promises one: "fast" keeps
    /// max_energy_error below 10⁻³ (measured on every named experiment: 2.9·10⁻⁴ to 6.7·10⁻⁴,
    /// but 1.03·10⁻³ on `paper-literal`, whose packings give 0.70–1.03·10⁻³); a run past it
    /// says so in its summary's `warnings`.
    pub fn promised_energy_error(self) -> Option<f64> {
        match self {
            Accuracy::Fast => Some(1e-3),
            Accuracy::Default | Accuracy::Fine => None,
        }
    }

    /// The name scenes use.
    pub fn name(self) -> &'static str {
        match self {
            Accuracy::Fast => "fast",
            Accuracy::Default => "default",
            Accuracy::Fine => "fine",
        }
    }
}

/// The automatic step (s) under the stability estimate `limit` at `accuracy`, at most
/// `duration/100` and `pulse/N` ([`Accuracy::pulse_steps`]), and why it is what it is.
pub fn automatic(limit: f64, duration: f64, pulse: f64, accuracy: Accuracy) -> (f64, String) {
    let fraction = accuracy.fraction();
    let per_pulse = accuracy.pulse_steps();
    let dt = (fraction * limit)
        .min(0.01 * duration)
        .min(pulse / per_pulse);
    let reason = if dt == pulse / per_pulse && dt < fraction * limit {
        format!(
            "auto: piston.t_max/{per_pulse} (run.accuracy = \"{}\" resolves the pulse by \
             {per_pulse} steps), below {fraction} × the stability estimate {limit:e} s",
            accuracy.name()
        )
    } else if dt < fraction * limit {
        format!(
            "auto: a hundredth of run.t_end, below {fraction} × the stability estimate {limit:e} s"
        )
    } else {
        format!(
            "auto: {fraction} × the stability estimate {limit:e} s (run.accuracy = \"{}\")",
            accuracy.name()
        )
    };
    (dt, reason)
}

/// The piston as the stability estimate sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Piston {
    /// Mass M (kg).
    pub mass: f64,
    /// Elements sharing its load, `W/2r`.
    pub contacts: f64,
}

impl Piston {
    /// `2/ω_p` (s) for the piston carrying `load` (N) on its contacts.
    pub fn stability_limit(&self, law: &Law, load: f64) -> f64 {
        let stiffness = largest(law).stiffness(load / self.contacts);
        2.0 / (self.contacts * stiffness / self.mass).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::contact::laws::danylenko_mykulyak::normal::{hertz_force, hertz_stiffness};
    use crate::engine::reference::Reference;
    use crate::engine::{Boundaries, Engine, Load, PistonDrive, Placement};
    use crate::scene::Scene;

    /// The mirror law `F = C·δ^{3/2}` holds `E = (2/5)·C·δ^{5/2}`: the force that holds an
    /// energy E is `C^{2/5}·(5E/2)^{3/5}`, which the bisection must find; an energy larger than
    /// a whole radius holds gives the force at the radius, and no energy no force.
    #[test]
    fn the_impact_force_is_the_mirror_law_holding_the_energy() {
        let scene = Scene::with_overrides(&["contact.friction=0".into()]).unwrap();
        let law = scene.contact_law();
        let c = scene.contact.paper_law(&scene.material).hertz;
        for energy in [1e-6f64, 1e-2, 8.17, 1e3] {
            let closed = c.powf(0.4) * (2.5 * energy).powf(0.6);
            let found = impact_force(&law, energy);
            assert!(
                (found / closed - 1.0).abs() < 1e-12,
                "{energy} J: {found} against {closed}"
            );
        }
        let r = scene.material.radius;
        let at_radius = c * r.powf(1.5);
        assert!((impact_force(&law, 1e30) / at_radius - 1.0).abs() < 1e-15);
        assert_eq!(impact_force(&law, 0.0), 0.0);
    }

    struct NoLoad;

    impl Load for NoLoad {
        fn force(&self, _time: f64) -> f64 {
            0.0
        }
    }

    /// One frictionless element pressed between the side walls with force `force`, displaced by
    /// `offset` from the middle and released; its largest excursion from the middle over
    /// `steps` steps of `dt`, or `None` if the engine stopped (an overlap past the limit).
    fn pressed_between_walls(force: f64, offset: f64, dt: f64, steps: usize) -> Option<f64> {
        let scene = Scene::with_overrides(&["contact.friction=0".into()]).unwrap();
        let (law, inertia) = (scene.contact_law(), scene.inertia());
        let paper = scene.contact.paper_law(&scene.material);
        let wall_approach = (force / paper.hertz).powf(2.0 / 3.0);
        assert!((hertz_force(&paper, wall_approach) / force - 1.0).abs() < 1e-12);
        let width = 2.0 * (paper.radius - wall_approach);
        let boundaries = Boundaries {
            width,
            piston_y: 1.0,
            piston_mass: 1.0,
            piston_velocity: 0.0,
            drive: PistonDrive::Load(Arc::new(NoLoad)),
            gravity: None,
        };
        let placement = Placement {
            position: [0.5 * width + offset, 0.1],
            velocity: [0.0, 0.0],
            spin: 0.0,
        };
        let settings = scene.engine_settings(dt);
        let mut engine =
            Reference::new(law, inertia, settings, &[placement], Some(boundaries)).unwrap();
        let mut excursion = offset.abs();
        for _ in 0..steps {
            engine.step().ok()?;
            excursion = excursion.max((engine.core().position(0)[0] - 0.5 * width).abs());
        }
        Some(excursion)
    }

    #[test]
    fn verlet_is_stable_just_below_two_over_omega_and_not_just_above() {
        // Between two mirror-law walls the element oscillates at ω² = 2κ_w/m, κ_w = (3/2)C√δ_w
        // the tangent stiffness at the wall force: velocity Verlet is stable for ω·dt < 2. With
        // the displacement released from rest, the linearised scheme gives x_n = x_0 cos(nφ)
        // below the limit, and growth by |λ| ≈ 1.5 per step at 1.02 × the limit.
        let scene = Scene::default();
        let (law, inertia) = (scene.contact_law(), scene.inertia());
        let paper = scene.contact.paper_law(&scene.material);
        let force = scene.piston.f0;
        let omega = (2.0 * hertz_stiffness(&paper, force) / inertia.mass).sqrt();
        let critical = 2.0 / omega;
        let offset = 1e-4 * (force / paper.hertz).powf(2.0 / 3.0);
        let below = pressed_between_walls(force, offset, 0.98 * critical, 2000).unwrap();
        assert!(below < 1.01 * offset, "{below} vs {offset}");
        let above = pressed_between_walls(force, offset, 1.02 * critical, 2000);
        assert!(above.is_none_or(|a| a > 1e3 * offset), "{above:?}");
        // The estimate bounds an element pressed by six pair contacts of stiffness κ_w/2 each,
        // ω² ≤ 6κ_w/m: for this element, pressed by two walls, it is conservative by √3.
        let estimate = stability_limit(&law, &inertia, force);
        assert!((critical / estimate / 3f64.sqrt() - 1.0).abs() < 1e-12);
    }
}
