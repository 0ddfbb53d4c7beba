//! `dem2d collide`: a binary collision of two identical elements through the contact law.
//!
//! Element i starts at `+r·n`, element j at `−r·n` (touching, `n = x̂`), with velocities
//! `±(V/2)(−cos α, sin α)`: relative speed V at angle α to the line of centres, and both spinning
//! at W. The pair is integrated until it separates (`F_n` back to 0).
//! Each further collision (`--repeat`) sends the same pair in again along its line of centres at
//! separation, touching at `d = 2(r − δ_k)`, with the same relative velocity in that frame and its
//! memory (eq. 6) kept. The engine is the scene's `run.engine`.
//!
//! Reported per collision: normal restitution `e = −v_n,after / v_n,before` (relative normal
//! velocity along the line of centres), tangential restitution `−w_t,after / w_t,before` of the contact-point slip velocity
//! (eq. 9; absent when the impact has no slip), the largest approach δ, the residual approach
//! δ_k, the contact time (the instant of separation interpolated linearly between steps), the
//! largest `F_n`, the plastic, friction (and, under a dashpot law, viscous) energy it dissipated
//! and the relative energy error. Any law of `contact.law` collides: the time step and the
//! checks take its elastic scales ([`crate::contact::law::NormalLaw::elastic_impact`]).

use std::ops::ControlFlow;

use nalgebra::Vector2;
use serde::Serialize;

use crate::contact::law::{Branch, Recall};
use crate::contact::pair::approach;
use crate::contact::tangential::slip_velocity;
use crate::engine::Core;
use crate::engine::{build, short, timestep, Engine, Fault, Pair, Placement};
use crate::run::interrupt::Cancel;
use crate::run::steps::{step_loop, Experiment};
use crate::scene::{InputError, Scene};

/// Steps per estimated contact time when `run.dt = "auto"`.
const STEPS_PER_CONTACT: f64 = 2000.0;
/// The fewest steps a given `run.dt` may give the contact: at 7 steps an elastic impact came
/// out with restitution 1.0064 and an energy error of 1.3·10⁻² (issue 23).
const MIN_STEPS_PER_CONTACT: f64 = 50.0;

/// The scene keys a collision reads: the element, the law and how to integrate; a box, a piston,
/// a packing or a recorder it does not have.
pub const SCENE_KEYS: [&str; 8] = [
    "material.",
    "contact.",
    "run.engine",
    "run.dt",
    "run.rapier_response",
    "run.rapier_pipeline",
    "run.max_energy_error",
    "run.max_approach_over_r",
];

/// Refuses an override of a key a collision does not read, so that a value given is a value
/// used.
pub fn check_overrides(overrides: &[String]) -> Result<(), InputError> {
    for setting in overrides {
        let Some((key, _)) = setting.split_once('=') else {
            continue;
        };
        let key = key.trim();
        let read = SCENE_KEYS.iter().any(|k| match k.strip_suffix('.') {
            Some(section) => key
                .strip_prefix(section)
                .is_some_and(|rest| rest.starts_with('.')),
            None => key == *k,
        });
        if !read {
            return Err(InputError::new(
                "--set",
                key,
                format!(
                    "a collision does not use this key; it reads material.*, contact.* and {}",
                    SCENE_KEYS[2..].join(", ")
                ),
            ));
        }
    }
    Ok(())
}

/// The impact to run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impact {
    /// Relative speed V (m/s).
    pub speed: f64,
    /// Angle of the relative velocity to the line of centres (degrees), in [0, 90).
    pub angle_degrees: f64,
    /// Initial angular velocity of both elements (rad/s).
    pub spin: f64,
}

impl Impact {
    /// Checks the ranges: speed > 0, angle in [0, 90), spin finite.
    pub fn validate(&self) -> Result<(), InputError> {
        if !(self.speed > 0.0 && self.speed.is_finite()) {
            return Err(InputError::new(
                "command line",
                "--v0",
                format!(
                    "must be a finite speed > 0 m/s, found {}",
                    short(self.speed)
                ),
            ));
        }
        if !(self.angle_degrees >= 0.0 && self.angle_degrees < 90.0) {
            return Err(InputError::new(
                "command line",
                "--angle",
                format!(
                    "must lie in [0, 90) degrees, found {}",
                    short(self.angle_degrees)
                ),
            ));
        }
        if !self.spin.is_finite() {
            return Err(InputError::new(
                "command line",
                "--spin",
                format!(
                    "must be a finite angular velocity in rad/s, found {}",
                    short(self.spin)
                ),
            ));
        }
        Ok(())
    }
}

/// What one collision did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CollisionReport {
    /// 1 for the first collision of the pair, 2 for the next, …
    pub collision: usize,
    /// Relative approach speed (m/s).
    pub v0: f64,
    /// Angle of approach (degrees).
    pub angle: f64,
    /// Normal restitution coefficient.
    pub restitution: f64,
    /// Tangential restitution of the contact-point slip; `null` without slip.
    pub tangential_restitution: Option<f64>,
    /// Largest approach δ (half overlap) in this collision (m).
    pub max_approach: f64,
    /// Residual approach δ_k after it (m).
    pub residual_approach: f64,
    /// Duration of contact (s).
    pub contact_time: f64,
    /// Largest normal force (N).
    pub max_force: f64,
    /// Whether the contact went past δ_pl.
    pub yielded: bool,
    /// Whether the collision began with a remembered flat (eq. 6).
    pub memory_reused: bool,
    /// Plastic dissipation (J).
    pub plastic_energy: f64,
    /// Friction dissipation (J).
    pub friction_energy: f64,
    /// Viscous dissipation (J), under a law with a dashpot.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub viscous_energy: Option<f64>,
    /// (E_after − E_before)/E_before, E the ledger's total.
    pub energy_error: f64,
    /// Largest |E − E_before|/E_before during the collision.
    pub max_energy_error: f64,
    /// Angular velocities of both elements after separation (rad/s).
    pub spin_after: [f64; 2],
    /// Time step (s).
    pub dt: f64,
    /// Steps taken in contact.
    pub steps: u64,
}

/// One sample of a collision's history, for tests and traces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Time since the collision began (s).
    pub time: f64,
    /// Approach δ (m).
    pub approach: f64,
    /// `F_n` (N).
    pub normal_force: f64,
    /// `F_s` (N).
    pub shear_force: f64,
    /// Contact-point slip velocity at synchronised velocities (m/s).
    pub slip_velocity: f64,
    /// Relative velocity of the centres `(v_i − v_j)·n` (m/s).
    pub normal_velocity: f64,
    /// Relative velocity of the centres `(v_i − v_j)·t` (m/s).
    pub tangential_velocity: f64,
    /// `ω_i + ω_j` (rad/s).
    pub spin_sum: f64,
    /// `∫F_n dt` since the collision began (N·s), by the trapezoidal rule.
    pub normal_impulse: f64,
}

/// Why a collision could not be completed.
#[derive(Debug, thiserror::Error)]
pub enum CollideError {
    /// Bad input.
    #[error(transparent)]
    Input(#[from] InputError),
    /// The engine stopped.
    #[error(transparent)]
    Fault(#[from] Fault),
    /// The energy balance failed during the collision.
    #[error(
        "the energy error {error:.3e} exceeds run.max_energy_error = {limit:e} after {steps} \
         steps (dt = {dt:e} s): lower run.dt"
    )]
    Energy {
        /// |E − E_before|/E_before (NaN when the energy is not finite).
        error: f64,
        /// `run.max_energy_error`.
        limit: f64,
        /// Steps taken in the collision.
        steps: u64,
        /// The step.
        dt: f64,
    },
    /// The collider's cancel token was set ([`Collider::cancelled_by`]).
    #[error("interrupted")]
    Interrupted,
    /// The pair was still in contact after the step budget.
    #[error("the pair did not separate within {steps} steps (dt = {dt:e} s)")]
    NoSeparation {
        /// The budget.
        steps: u64,
        /// The step.
        dt: f64,
    },
}

/// A pair of elements colliding, again and again.
pub struct Collider {
    engine: Box<dyn Engine>,
    impact: Impact,
    radius: f64,
    dt: f64,
    max_energy_error: f64,
    count: usize,
    cancel: Cancel,
}

impl Collider {
    /// Sets up the pair of `scene`'s elements for `impact`.
    pub fn new(scene: &Scene, impact: Impact) -> Result<Self, CollideError> {
        let law = scene.contact_law();
        let inertia = scene.inertia();
        let normal_speed = impact.speed * impact.angle_degrees.to_radians().cos();
        let radius = law.radius();
        let elastic = law.elastic_impact(inertia.mass, normal_speed);
        let max_approach = elastic.max_approach;
        if max_approach.is_nan() || max_approach < 1e-9 * radius {
            return Err(InputError::new(
                "command line",
                "--v0",
                format!(
                    "a normal speed of {} m/s presses the pair only δ_m = {} m = {}·r, below \
                     the 1e-9·r that the positions' round-off resolves; give a faster or less \
                     grazing impact",
                    short(normal_speed),
                    short(max_approach),
                    short(max_approach / radius)
                ),
            )
            .into());
        }
        let limit = scene.run.max_approach_over_r * radius;
        if max_approach > limit {
            return Err(InputError::new(
                "command line",
                "--v0",
                format!(
                    "a normal speed of {} m/s presses the pair elastically to δ_m = {}·r, past \
                     run.max_approach_over_r = {}, where the centres nearly cross; give a \
                     slower impact",
                    short(normal_speed),
                    short(max_approach / radius),
                    short(scene.run.max_approach_over_r)
                ),
            )
            .into());
        }
        // The contact lasts at most as long as the free flight through overlap, 4 r v_n/V²
        // (|x_i − x_j| < 2r), and at most the Hertz time: a grazing impact is short.
        let transit = 4.0 * radius * normal_speed / (impact.speed * impact.speed);
        let contact = elastic.contact_time.min(transit);
        let dt = scene.run.dt.or(contact / STEPS_PER_CONTACT);
        let budget = 1000.0 * STEPS_PER_CONTACT;
        if contact / dt > budget {
            return Err(InputError::new(
                "--set",
                "run.dt",
                format!(
                    "{} s would take {:.3e} steps for this contact of about {} s; at most \
                     {budget:e}: use at least {} s, or \"auto\"",
                    short(dt),
                    contact / dt,
                    short(contact),
                    short(contact / budget)
                ),
            )
            .into());
        }
        let peak = elastic.peak_force;
        let limit = timestep::stability_limit(&law, &inertia, peak);
        if dt > limit {
            return Err(InputError::new(
                "--set",
                "run.dt",
                format!(
                    "{dt:e} s is above the stability estimate {limit:e} s of velocity Verlet for \
                     this impact (2/ω_max at its elastic peak force {peak:.4e} N); use at most \
                     that, or \"auto\""
                ),
            )
            .into());
        }
        if contact / dt < MIN_STEPS_PER_CONTACT {
            return Err(InputError::new(
                "--set",
                "run.dt",
                format!(
                    "{} s gives this contact of about {} s {} steps; at least \
                     {MIN_STEPS_PER_CONTACT}: use at most {} s, or \"auto\" ({STEPS_PER_CONTACT} \
                     steps)",
                    short(dt),
                    short(contact),
                    short(contact / dt),
                    short(contact / MIN_STEPS_PER_CONTACT)
                ),
            )
            .into());
        }
        let settings = scene.engine_settings(dt);
        let placements = launch(radius, 0.0, Vector2::x(), &impact);
        let engine = build(
            scene.engine_choice(),
            law,
            inertia,
            settings,
            &placements,
            None,
        )?;
        Ok(Collider {
            engine,
            impact,
            radius,
            dt,
            max_energy_error: scene.run.max_energy_error,
            count: 0,
            cancel: Cancel::new(),
        })
    }

    /// The collider, its collisions interrupted ([`CollideError::Interrupted`]) once `cancel` is
    /// set.
    pub fn cancelled_by(self, cancel: &Cancel) -> Self {
        Collider {
            cancel: cancel.clone(),
            ..self
        }
    }

    /// The time step in use (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Changes the impact of the next collisions (the time step stays).
    pub fn set_impact(&mut self, impact: Impact) {
        self.impact = impact;
    }

    /// Runs the next collision; with `trace`, records every step.
    pub fn collide(
        &mut self,
        trace: Option<&mut Vec<Sample>>,
    ) -> Result<CollisionReport, CollideError> {
        // Without eq. (6) (`contact.memory = false`) the pair is sent in again from just apart
        // (d = 2r), where it forgets its flat; with it, from where its flat begins.
        let core = self.engine.core();
        let remembered = if core.law().recall() == Recall::Pose {
            core.pair_state(0, 1)
                .map_or(0.0, |s| core.law().loading(&s).1)
        } else {
            0.0
        };
        if self.count > 0 {
            let placements = launch(self.radius, remembered, normal(core), &self.impact);
            self.engine.relaunch(&placements)?;
        }
        self.count += 1;
        let core = self.engine.core();
        let start = core.ledger();
        let normal_before = normal(core);
        let normal_speed_before = -relative_velocity(core).dot(&normal_before);
        let slip_before = slip(core, remembered);
        let start_steps = core.steps();
        let mut collision = Collision {
            dt: self.dt,
            limit: self.max_energy_error,
            start_total: start.total(),
            start_steps,
            start_time: core.time(),
            budget: 1000 * STEPS_PER_CONTACT as u64,
            settles: core.law().reads_rate(),
            trace,
            max_approach: 0.0,
            max_force: 0.0,
            yielded: false,
            impulse: 0.0,
            previous: (0.0, remembered),
            touched: false,
            max_energy_error: 0.0,
            ended: None,
        };
        let contact_time = step_loop(self.engine.as_mut(), &mut collision, &self.cancel, false)?;
        let Collision {
            max_approach,
            max_force,
            yielded,
            max_energy_error,
            ..
        } = collision;

        let end = self.engine.core().ledger();
        let core = self.engine.core();
        let residual = core
            .pair_state(0, 1)
            .map_or(0.0, |s| core.law().loading(&s).1);
        let slip_after = slip(core, residual);
        Ok(CollisionReport {
            collision: self.count,
            v0: self.impact.speed,
            angle: self.impact.angle_degrees,
            restitution: relative_velocity(core).dot(&normal(core)) / normal_speed_before,
            tangential_restitution: (slip_before != 0.0).then(|| -slip_after / slip_before),
            max_approach,
            residual_approach: residual,
            contact_time,
            max_force,
            yielded,
            memory_reused: remembered > 0.0,
            plastic_energy: end.plastic - start.plastic,
            friction_energy: end.friction - start.friction,
            viscous_energy: end
                .viscous
                .zip(start.viscous)
                .map(|(end, start)| end - start),
            energy_error: (end.total() - start.total()) / start.total(),
            max_energy_error,
            spin_after: [self.engine.core().spin(0), self.engine.core().spin(1)],
            dt: self.dt,
            steps: self.engine.core().steps() - start_steps,
        })
    }
}

/// One collision as the loop runs it ([`Experiment`]): after each step the pair's largest
/// approach and force, its impulse, the energy balance against the state before, the trace, and
/// the end of the contact (δ back at δ_k), interpolated between steps.
struct Collision<'t> {
    dt: f64,
    limit: f64,
    start_total: f64,
    start_steps: u64,
    start_time: f64,
    budget: u64,
    /// Under a law that reads the rate, the pair is followed until it is apart.
    settles: bool,
    trace: Option<&'t mut Vec<Sample>>,
    max_approach: f64,
    max_force: f64,
    yielded: bool,
    impulse: f64,
    /// The force and the approach of the step before.
    previous: (f64, f64),
    touched: bool,
    max_energy_error: f64,
    ended: Option<f64>,
}

impl Experiment for Collision<'_> {
    /// The contact time (s).
    type End = Result<f64, CollideError>;

    fn before_step(&mut self, engine: &dyn Engine, interrupted: bool) -> Option<Self::End> {
        if engine.core().steps() - self.start_steps >= self.budget {
            return Some(Err(CollideError::NoSeparation {
                steps: self.budget,
                dt: self.dt,
            }));
        }
        interrupted.then_some(Err(CollideError::Interrupted))
    }

    fn after_step(
        &mut self,
        engine: &dyn Engine,
        _stepped: bool,
        _interrupted: bool,
    ) -> ControlFlow<Self::End> {
        let core = engine.core();
        let pair = pair(core);
        self.max_approach = self.max_approach.max(pair.approach);
        self.max_force = self.max_force.max(pair.normal_force);
        self.yielded |= pair.branch == Branch::Plastic;
        let energy = core.ledger().total();
        let error = (energy / self.start_total - 1.0).abs();
        self.max_energy_error = self.max_energy_error.max(error);
        if error.is_nan() || error > self.limit {
            return ControlFlow::Break(Err(CollideError::Energy {
                error,
                limit: self.limit,
                steps: core.steps() - self.start_steps,
                dt: self.dt,
            }));
        }
        self.impulse += 0.5 * (self.previous.0 + pair.normal_force) * self.dt;
        let time = core.time() - self.start_time;
        if let Some(samples) = self.trace.as_deref_mut() {
            let normal = normal(core);
            let relative = relative_velocity(core);
            samples.push(Sample {
                normal_velocity: relative.dot(&normal),
                tangential_velocity: relative.dot(&Vector2::new(-normal.y, normal.x)),
                spin_sum: core.spin(0) + core.spin(1),
                time,
                approach: pair.approach,
                normal_force: pair.normal_force,
                shear_force: pair.state.shear_force,
                slip_velocity: slip(core, pair.approach),
                normal_impulse: self.impulse,
            });
        }
        self.touched |= pair.state.touching;
        if self.touched && !pair.state.touching && self.ended.is_none() {
            // Interpolate the instant at which δ crossed δ_k.
            let residual = core.law().loading(&pair.state).1;
            let (before, after) = (self.previous.1 - residual, pair.approach - residual);
            self.ended = Some(time - self.dt * after / (after - before));
        }
        if let Some(ended) = self.ended {
            // A dashpot that holds the force at 0 while the elements still overlap goes on
            // dissipating what they store until they are apart.
            if !(self.settles && pair.state.overlapping) {
                return ControlFlow::Break(Ok(ended));
            }
        }
        self.previous = (pair.normal_force, pair.approach);
        ControlFlow::Continue(())
    }

    fn fault(&mut self, fault: Fault) -> Self::End {
        Err(CollideError::Fault(fault))
    }
}

/// The pair as the last force pass saw it; a pair no longer listed is far apart.
fn pair(core: &Core) -> Pair {
    core.pair(0, 1).copied().unwrap_or_else(|| {
        let [xi, yi] = core.position(0);
        let [xj, yj] = core.position(1);
        Pair {
            i: 0,
            j: 1,
            state: core.pair_state(0, 1).unwrap_or_default(),
            approach: approach(core.law().radius(), (xi - xj).hypot(yi - yj)),
            normal_force: 0.0,
            branch: Branch::Apart,
            loaded: false,
            yielded: false,
        }
    })
}

/// The unit vector from element 1 to element 0.
fn normal(core: &Core) -> Vector2<f64> {
    let [xi, yi] = core.position(0);
    let [xj, yj] = core.position(1);
    Vector2::new(xi - xj, yi - yj).normalize()
}

/// Element 0's velocity relative to element 1's.
fn relative_velocity(core: &Core) -> Vector2<f64> {
    let [ui, vi] = core.velocity(0);
    let [uj, vj] = core.velocity(1);
    Vector2::new(ui - uj, vi - vj)
}

/// Slip velocity (eq. 9) at the current synchronised state, for approach `approach`.
fn slip(core: &Core, approach: f64) -> f64 {
    let normal = normal(core);
    let tangent = Vector2::new(-normal.y, normal.x);
    slip_velocity(
        relative_velocity(core).dot(&tangent),
        core.law().radius() - approach,
        core.spin(0) + core.spin(1),
    )
}

/// Placements of the pair touching at `d = 2(r − δ_k)` along `normal`, approaching per `impact`.
fn launch(radius: f64, residual: f64, normal: Vector2<f64>, impact: &Impact) -> [Placement; 2] {
    let tangent = Vector2::new(-normal.y, normal.x);
    let alpha = impact.angle_degrees.to_radians();
    let velocity = (-normal * alpha.cos() + tangent * alpha.sin()) * (0.5 * impact.speed);
    let offset = normal * (radius - residual);
    [
        Placement {
            position: [offset.x, offset.y],
            velocity: [velocity.x, velocity.y],
            spin: impact.spin,
        },
        Placement {
            position: [-offset.x, -offset.y],
            velocity: [-velocity.x, -velocity.y],
            spin: impact.spin,
        },
    ]
}
