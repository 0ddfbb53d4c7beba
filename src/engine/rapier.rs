//! The Rapier engine: Rapier (rapier2d-f64 0.36) holds the rigid bodies, finds the candidate
//! pairs in its broad and narrow phase and carries the walls and the piston as bodies with
//! colliders; Rapier's own contact response is switched off and the contact law of
//! [`crate::contact`] supplies every force. Two pipelines (`run.rapier_pipeline`):
//!
//! **`skin` (default): Rapier finds the pairs, we integrate.** A step is the reference engine's
//! velocity Verlet on the shared state; the candidates are rebuilt when the skin is used up
//! ([`super::skin`]: an element or the piston moved more than half the margin `s` since the last
//! rebuild), from Rapier's pairs. Rapier's narrow phase lists every pair whose bounding boxes,
//! loosened by the prediction distance `P = 5s`, overlap, a superset of the pairs closer than
//! `P`; a rebuild keeps of them those within the margin, and Rapier's collision detection runs
//! again, on the bodies moved to the current positions, only once something has moved `(P − s)/2`
//! since it last ran (about every fourth rebuild). Rapier's `step()` is never called, so neither
//! its speed cap nor its rotation clamp (π/4 per step) can touch the motion.
//!
//! **`every_step`: Rapier steps the bodies.** Exact velocity Verlet through Rapier's symplectic
//! Euler: with one solver iteration a Rapier step is `v ← v + F/m·dt; x ← x + v·dt`, so the
//! velocities Rapier stores are the half-step velocities of velocity Verlet: they start at
//! `v_{−1/2} = v_0 − a_0·dt/2`, a step takes them from `v_{n−1/2}` to `v_{n+1/2}` with `F(x_n)`
//! and moves `x_n` to `x_{n+1}`. The force pass at `x_{n+1}` then sees the half-step velocities
//! it needs, and the engine reports the synchronised `v_{n+1} = v_{n+1/2} + a_{n+1}·dt/2`. Body
//! angles are integrated alongside (`θ ← θ + ω·dt`) for the eq. (6) rotation test. The narrow
//! phase runs every step at the start-of-step positions; a pair touching after the step was
//! closer than twice the largest displacement of the step before it, so the list is complete
//! when `2·v_max·dt ≤ prediction`: checked every step with a safety factor of 1.25, a violation
//! stops the run ([`Fault::Margin`]). Rapier's settings and why: `num_solver_iterations = 1`
//! (symplectic Euler); `length_unit = r` with `normalized_max_linear_velocity = MAX` (the
//! default silently caps speeds at 400·length_unit m/s); `max_ccd_substeps = 0` (no CCD); zero
//! gravity, no damping, no sleeping; exact masses through `additional_mass_properties` on
//! density-0 colliders. A NaN makes Rapier quarantine the body silently: the quarantine is
//! checked after every step. Rapier's solver still caps a body's rotation at π/4 per step
//! (`MAX_ROTATION`, not configurable): a spin that fast stops the run ([`Fault::Rotation`]).
//!
//! In both, overlaps are computed from body positions, never from Rapier's manifolds (whose
//! distances are stale under contact recycling), and pair memory lives in the shared [`Core`],
//! keyed by the element pair. Rapier's response is switched off in one of three ways
//! (`run.rapier_response`), all giving the same candidates: a contact hook returning no solver
//! flags; colliders in no solver group; or sensor colliders, whose broad-phase pairs become
//! edges of the intersection graph (with a cheap intersection test instead of contact manifolds
//! and no solver graph).

use rapier2d_f64::prelude::*;

use serde::{Deserialize, Serialize};

use super::core::Core;
use super::fault::Fault;
use super::law::Law;
use super::planes::PISTON;
use super::setup::{Boundaries, Inertia, Placement, Settings};
use super::skin::Skin;
use super::verlet::SkinStep;
use super::{Engine, EngineState, OwnState};
use std::time::Instant;

/// How the Rapier engine switches Rapier's own contact response off (`run.rapier_response`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Response {
    /// A contact hook (`filter_contact_pair` returning no solver flags), as the design asks.
    Hook,
    /// Colliders in no solver group (`InteractionGroups::none()`).
    SolverGroups,
    /// Sensor colliders: the pairs come from the intersection graph (measured fastest).
    #[default]
    Sensors,
}

/// The skin pipeline's prediction distance, in margins: Rapier lists every pair closer than
/// this, and its list serves the rebuilds of the margin's list until an element or the piston
/// has moved half the difference (see [`Rapier::detect`]).
const PREDICTION_OVER_MARGIN: f64 = 5.0;
/// The margin check's safety factor on `2·v_max·dt ≤ prediction`.
const MARGIN_SAFETY: f64 = 1.25;
/// `user_data` of a wall collider: this tag plus the plane's index; elements carry their index.
const WALL_TAG: u128 = 1 << 64;
/// `user_data` of the piston body.
const PISTON_TAG: u128 = WALL_TAG + PISTON as u128;

/// Who integrates the bodies (`run.rapier_pipeline`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Pipeline {
    /// Our velocity Verlet; Rapier's collision detection when the skin is used up.
    #[default]
    Skin,
    /// Rapier's step every step, its narrow phase every step.
    EveryStep,
}

/// The settings only the Rapier engine reads.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Options {
    /// How Rapier's response is switched off.
    pub response: Response,
    /// Who integrates.
    pub pipeline: Pipeline,
}

/// Largest rotation Rapier's solver lets a body make in one step (rad): `MAX_ROTATION` in
/// `dynamics/solver/.../worker.rs`, not configurable.
const MAX_ROTATION: f64 = std::f64::consts::FRAC_PI_4;

/// The half-space behind a plane through its body's position, with `normal` (a unit vector) the
/// plane's outward normal: the reference engine's wall or piston, unbounded along the plane.
fn half_space(normal: Vector) -> ColliderBuilder {
    ColliderBuilder::halfspace(rapier2d_f64::na::Unit::new_unchecked(normal))
}

/// The contact hook: Rapier lists the pair but computes no response for it.
struct NoResponse;

impl PhysicsHooks for NoResponse {
    fn filter_contact_pair(&self, _context: &PairFilterContext) -> Option<SolverFlags> {
        Some(SolverFlags::empty())
    }
}

/// What the Rapier engine keeps beside the core; its world is rebuilt from the scene and moved
/// to the core's positions. The every-step pipeline also needs the half-step velocities Rapier
/// integrates (vx, vy, ω per element, then the piston's vy); the skin pipeline needs none.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Saved {
    pipeline: Pipeline,
    skin: Skin,
    candidates: Vec<(u32, u32)>,
    wall_candidates: Vec<(u32, u8)>,
    relists: u64,
    rapier_seconds: f64,
    half_step_velocities: Vec<[f64; 3]>,
    piston_half_step_velocity: f64,
}

/// The Rapier engine.
pub struct Rapier {
    core: Core,
    world: PhysicsWorld,
    bodies: Vec<RigidBodyHandle>,
    piston: Option<RigidBodyHandle>,
    response: Response,
    pipeline: Pipeline,
    skin: Skin,
    candidates: Vec<(u32, u32)>,
    wall_candidates: Vec<(u32, u8)>,
    /// The skin pipeline: Rapier's pairs at its last detection, within the prediction distance
    /// (sorted), the positions they were found at, and whether they still serve (false until
    /// the first detection and after a restore).
    predicted: Vec<(u32, u32)>,
    predicted_walls: Vec<(u32, u8)>,
    predicted_at: Skin,
    predicted_valid: bool,
    /// The narrow phase's pairs at the last collection, as raw collider indices, in its order.
    raw_pairs: Vec<(u32, u32)>,
    /// Reused buffer for the next collection.
    scratch: Vec<(u32, u32)>,
    /// `user_data` of every collider, by raw collider index.
    tags: Vec<u128>,
    relists: u64,
    rapier_seconds: f64,
}

impl Rapier {
    /// Builds the bodies, colliders, walls and piston, finds the first candidates and evaluates
    /// the initial forces.
    pub fn new(
        law: Law,
        inertia: Inertia,
        settings: Settings,
        options: Options,
        placements: &[Placement],
        boundaries: Option<Boundaries>,
    ) -> Result<Self, Fault> {
        let piston_box = boundaries
            .as_ref()
            .map(|b| (b.width, b.piston_y, b.piston_mass));
        let radius = law.radius();
        let sizes = law.sizes().cloned();
        let core = Core::new(law, inertia, settings, placements, boundaries);
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO;
        let params = &mut world.integration_parameters;
        params.dt = settings.dt;
        params.num_solver_iterations = 1;
        params.length_unit = radius;
        let prediction = match options.pipeline {
            Pipeline::Skin => PREDICTION_OVER_MARGIN * settings.margin,
            Pipeline::EveryStep => settings.margin,
        };
        params.normalized_prediction_distance = prediction / radius;
        params.normalized_max_linear_velocity = Real::MAX;
        params.max_ccd_substeps = 0;
        let response = options.response;
        let collider = |shape: ColliderBuilder, tag: u128| {
            let builder = shape.density(0.0).user_data(tag);
            match response {
                Response::Hook => builder.active_hooks(ActiveHooks::FILTER_CONTACT_PAIRS),
                Response::SolverGroups => builder.solver_groups(InteractionGroups::none()),
                Response::Sensors => builder.sensor(true),
            }
        };
        let mut bodies = Vec::with_capacity(placements.len());
        // A ball of each element's own radius, mass and moment in a polydisperse medium.
        let size = |k: usize| match &sizes {
            Some(sizes) => (sizes.radius[k], sizes.mass[k], sizes.moment[k]),
            None => (radius, inertia.mass, inertia.moment),
        };
        for (k, p) in placements.iter().enumerate() {
            let (radius, mass, moment) = size(k);
            let body = RigidBodyBuilder::dynamic()
                .translation(Vector::new(p.position[0], p.position[1]))
                .can_sleep(false)
                .additional_mass_properties(MassProperties::new(Vector::ZERO, mass, moment))
                .user_data(k as u128)
                .build();
            let handle = world.bodies.insert(body);
            world.colliders.insert_with_parent(
                collider(ColliderBuilder::ball(radius), k as u128),
                handle,
                &mut world.bodies,
            );
            bodies.push(handle);
        }
        let mut piston = None;
        if let Some((width, piston_y, piston_mass)) = piston_box {
            // The walls and the piston are half-spaces, the reference engine's planes: an
            // element is listed with a plane wherever it is along it.
            let walls = [
                (Vector::ZERO, Vector::X),
                (Vector::new(width, 0.0), -Vector::X),
                (Vector::ZERO, Vector::Y),
            ];
            for (wall, (point, normal)) in walls.into_iter().enumerate() {
                let handle = world
                    .bodies
                    .insert(RigidBodyBuilder::fixed().translation(point).build());
                world.colliders.insert_with_parent(
                    collider(half_space(normal), WALL_TAG + wall as u128),
                    handle,
                    &mut world.bodies,
                );
            }
            let body = RigidBodyBuilder::dynamic()
                .translation(Vector::new(0.5 * width, piston_y))
                .lock_rotations()
                .enabled_translations(false, true)
                .can_sleep(false)
                .additional_mass_properties(MassProperties::new(
                    Vector::ZERO,
                    piston_mass,
                    piston_mass * width * width / 12.0,
                ))
                .user_data(PISTON_TAG)
                .build();
            let handle = world.bodies.insert(body);
            world.colliders.insert_with_parent(
                collider(half_space(-Vector::Y), PISTON_TAG),
                handle,
                &mut world.bodies,
            );
            piston = Some(handle);
        }
        let mut tags = Vec::new();
        for (handle, collider) in world.colliders.iter() {
            let index = handle.into_raw_parts().0 as usize;
            if tags.len() <= index {
                tags.resize(index + 1, 0);
            }
            tags[index] = collider.user_data;
        }
        let mut engine = Rapier {
            core,
            world,
            bodies,
            piston,
            response,
            pipeline: options.pipeline,
            skin: Skin::default(),
            candidates: Vec::new(),
            wall_candidates: Vec::new(),
            predicted: Vec::new(),
            predicted_walls: Vec::new(),
            predicted_at: Skin::default(),
            predicted_valid: false,
            raw_pairs: Vec::new(),
            scratch: Vec::new(),
            tags,
            relists: 0,
            rapier_seconds: 0.0,
        };
        engine.restart()?;
        engine.core.clear_phases();
        Ok(engine)
    }

    /// The skin pipeline's rebuild: the candidates within the margin, taken from Rapier's pairs
    /// within the prediction distance `P`. Those were found at Rapier's last detection and hold
    /// every pair within the margin `s` now as long as no element and not the piston has moved
    /// more than `(P − s)/2` since: a pair now closer than `2r + s` was then closer than
    /// `2r + s + 2·(P − s)/2 = 2r + P`, and an element now within `r + s` of a plane was then
    /// within `r + P` of it. Past that, the bodies are moved to the current positions and
    /// Rapier's collision detection runs again. What is kept is exactly the reference engine's
    /// list, whenever Rapier last ran.
    fn detect(&mut self) {
        let margin = self.core.settings().margin;
        let reach = (PREDICTION_OVER_MARGIN - 1.0) * margin;
        if !self.predicted_valid || self.core.used_up(&self.predicted_at, reach) {
            let started = std::time::Instant::now();
            let e = self.core.elements();
            for (k, &handle) in self.bodies.iter().enumerate() {
                self.world.bodies[handle].set_translation(Vector::new(e.x[k], e.y[k]), false);
            }
            self.place_piston_body();
            let hooks = self.hooks();
            self.world.detect_collisions(hooks, &());
            self.rapier_seconds += started.elapsed().as_secs_f64();
            self.collect_candidates();
            self.keep_within(PREDICTION_OVER_MARGIN * margin);
            std::mem::swap(&mut self.predicted, &mut self.candidates);
            std::mem::swap(&mut self.predicted_walls, &mut self.wall_candidates);
            self.core.record_skin(&mut self.predicted_at);
            self.predicted_valid = true;
        }
        self.candidates.clone_from(&self.predicted);
        self.wall_candidates.clone_from(&self.predicted_walls);
        self.keep_within(margin);
        self.relist();
        self.core.record_skin(&mut self.skin);
    }

    /// Moves the piston's body to the core's piston face; the body's handle, if there is one.
    fn place_piston_body(&mut self) -> Option<RigidBodyHandle> {
        let handle = self.piston?;
        let body = &mut self.world.bodies[handle];
        let face = Vector::new(body.translation().x, self.core.piston().0);
        body.set_translation(face, false);
        Some(handle)
    }

    /// The element–plane candidates of the last step, sorted.
    pub fn wall_candidates(&self) -> &[(u32, u8)] {
        &self.wall_candidates
    }

    fn hooks(&self) -> &'static dyn PhysicsHooks {
        match self.response {
            Response::Hook => &NoResponse,
            Response::SolverGroups | Response::Sensors => &(),
        }
    }

    /// Candidates at the current positions and the initial forces; for Rapier's own steps, its
    /// velocities set back half a step (`v_{−1/2} = v_0 − a_0·dt/2`).
    fn restart(&mut self) -> Result<(), Fault> {
        if self.pipeline == Pipeline::Skin {
            self.detect();
            return self.core.compute_forces(None, &self.wall_candidates);
        }
        let hooks = self.hooks();
        self.world.detect_collisions(hooks, &());
        self.collect_candidates();
        self.relist();
        self.core.compute_forces(None, &self.wall_candidates)?;
        let dt = self.core.settings().dt;
        let time = self.core.time();
        let synchronised = self.core.motion();
        self.core.kick(-0.5 * dt, time);
        self.push_velocities();
        self.core.restore_motion(synchronised);
        self.push_forces();
        Ok(())
    }

    /// Element–element and element–plane pairs of the narrow phase, each list sorted; false
    /// when the narrow phase lists exactly the pairs, in the same order, as at the last call
    /// (every step), and then the lists are left as they were.
    fn collect_candidates(&mut self) -> bool {
        let raw_index = |h: ColliderHandle| h.into_raw_parts().0;
        let narrow_phase = &self.world.narrow_phase;
        let mut raw = std::mem::take(&mut self.scratch);
        raw.clear();
        match self.response {
            // Every pair of the broad phase is an edge of one graph, touching or not.
            Response::Sensors => raw.extend(
                narrow_phase
                    .intersection_pairs()
                    .map(|(a, b, _)| (raw_index(a), raw_index(b))),
            ),
            Response::Hook | Response::SolverGroups => raw.extend(
                narrow_phase
                    .contact_pairs()
                    .map(|pair| (raw_index(pair.collider1), raw_index(pair.collider2))),
            ),
        }
        if raw == self.raw_pairs && self.pipeline == Pipeline::EveryStep {
            self.scratch = raw;
            return false;
        }
        self.candidates.clear();
        self.wall_candidates.clear();
        for &(first, second) in &raw {
            let (a, b) = (self.tags[first as usize], self.tags[second as usize]);
            match (a >= WALL_TAG, b >= WALL_TAG) {
                (false, false) => self.candidates.push((a.min(b) as u32, a.max(b) as u32)),
                (false, true) => self.wall_candidates.push((a as u32, (b - WALL_TAG) as u8)),
                (true, false) => self.wall_candidates.push((b as u32, (a - WALL_TAG) as u8)),
                (true, true) => {}
            }
        }
        self.scratch = std::mem::replace(&mut self.raw_pairs, raw);
        // Sorting (i, j) as one u64 key is the same order, and cheaper.
        self.candidates
            .sort_unstable_by_key(|&(i, j)| (u64::from(i) << 32) | u64::from(j));
        self.wall_candidates.sort_unstable();
        true
    }

    /// Keeps of the candidates those within `margin` now: element pairs whose centres are closer
    /// than `2r + margin` (`r_i + r_j + margin`), element–plane pairs closer than `r + margin`. Rapier's list is a
    /// superset (its leaves' boxes are loosened further by its own change detection); with the
    /// margin of the force pass, what is kept is exactly the reference engine's list.
    fn keep_within(&mut self, margin: f64) {
        let core = &self.core;
        let e = core.elements();
        let cutoff = 2.0 * core.law().radius() + margin;
        let cutoff_squared = cutoff * cutoff;
        let polydisperse = core.law().sizes().is_some();
        self.candidates.retain(|&(i, j)| {
            let (i, j) = (i as usize, j as usize);
            if polydisperse {
                return core.within_pair_reach(i, j, margin);
            }
            let (dx, dy) = (e.x[i] - e.x[j], e.y[i] - e.y[j]);
            dx * dx + dy * dy < cutoff_squared
        });
        self.wall_candidates
            .retain(|&(k, wall)| core.within_reach(k as usize, wall as usize, margin));
    }

    /// Hands the candidates to the core unless they are the pairs it already lists.
    fn relist(&mut self) {
        if !self.core.lists(&self.candidates) {
            self.core.relist(&self.candidates);
            self.relists += 1;
        }
    }

    /// Copies the core's velocities into Rapier's bodies.
    fn push_velocities(&mut self) {
        let e = self.core.elements();
        for (k, &handle) in self.bodies.iter().enumerate() {
            let body = &mut self.world.bodies[handle];
            body.set_linvel(Vector::new(e.vx[k], e.vy[k]), false);
            body.set_angvel(e.spin[k], false);
        }
        if let Some(handle) = self.piston {
            let velocity = self.core.piston().1;
            self.world.bodies[handle].set_linvel(Vector::new(0.0, velocity), false);
        }
    }

    /// Replaces every body's external force by the core's.
    fn push_forces(&mut self) {
        let e = self.core.elements();
        for (k, &handle) in self.bodies.iter().enumerate() {
            let body = &mut self.world.bodies[handle];
            body.reset_forces(false);
            body.reset_torques(false);
            body.add_force(Vector::new(e.fx[k], e.fy[k]), false);
            body.add_torque(e.torque[k], false);
        }
        if let Some(handle) = self.piston {
            let force = self.core.piston_force(self.core.time());
            let body = &mut self.world.bodies[handle];
            body.reset_forces(false);
            body.add_force(Vector::new(0.0, force), false);
        }
    }

    /// Reads positions and half-step velocities back from Rapier; returns the piston's drop
    /// over the step. A piston on a stroke is put back where its stroke says, body included.
    fn pull_state(&mut self) -> f64 {
        let (bodies, handles) = (&self.world.bodies, &self.bodies);
        let piston = self.piston.map(|handle| {
            let body = &bodies[handle];
            (body.translation().y, body.linvel().y)
        });
        let drop = self.core.take_motion(
            |k| {
                let body = &bodies[handles[k]];
                let (position, velocity) = (body.translation(), body.linvel());
                (
                    [position.x, position.y],
                    [velocity.x, velocity.y],
                    body.angvel(),
                )
            },
            piston,
        );
        if self.core.piston_prescribed() {
            if let Some(handle) = self.place_piston_body() {
                let velocity = Vector::new(0.0, self.core.piston().1);
                self.world.bodies[handle].set_linvel(velocity, false);
            }
        }
        drop
    }

    fn check_quarantine(&self) -> Result<(), Fault> {
        match self.world.quarantine().bodies().first() {
            None => Ok(()),
            Some(&handle) => Err(Fault::NotFinite {
                what: match self.world.bodies[handle].user_data {
                    PISTON_TAG => "the piston (quarantined by Rapier)".into(),
                    k => format!("element {k} (quarantined by Rapier)"),
                },
                time: self.core.time(),
            }),
        }
    }
}

/// The skin pipeline: the reference engine's velocity Verlet, with Rapier's detection when the
/// skin is used up.
impl SkinStep for Rapier {
    fn parts(&mut self) -> (&mut Core, &Skin, &[(u32, u8)]) {
        (&mut self.core, &self.skin, &self.wall_candidates)
    }

    fn rebuild(&mut self) {
        self.detect();
    }
}

impl Engine for Rapier {
    fn core(&self) -> &Core {
        &self.core
    }

    fn core_mut(&mut self) -> &mut Core {
        &mut self.core
    }

    fn step(&mut self) -> Result<(), Fault> {
        match self.pipeline {
            Pipeline::Skin => SkinStep::skin_step(self),
            Pipeline::EveryStep => self.rapier_step(),
        }
    }

    fn relaunch(&mut self, placements: &[Placement]) -> Result<(), Fault> {
        self.core.place(placements);
        for (k, &handle) in self.bodies.iter().enumerate() {
            let position = self.core.position(k);
            self.world.bodies[handle].set_translation(Vector::new(position[0], position[1]), false);
        }
        self.restart()
    }

    fn neighbour_rebuilds(&self) -> u64 {
        self.relists
    }

    fn backend_seconds(&self) -> Option<f64> {
        Some(self.rapier_seconds)
    }

    fn save(&self) -> EngineState {
        let (half_step_velocities, piston_half_step_velocity) = match self.pipeline {
            Pipeline::Skin => (Vec::new(), 0.0),
            Pipeline::EveryStep => (
                self.bodies
                    .iter()
                    .map(|&handle| {
                        let body = &self.world.bodies[handle];
                        [body.linvel().x, body.linvel().y, body.angvel()]
                    })
                    .collect(),
                self.piston
                    .map_or(0.0, |handle| self.world.bodies[handle].linvel().y),
            ),
        };
        EngineState {
            core: self.core.state(),
            own: OwnState::Rapier(Saved {
                pipeline: self.pipeline,
                skin: self.skin.clone(),
                candidates: self.candidates.clone(),
                wall_candidates: self.wall_candidates.clone(),
                relists: self.relists,
                rapier_seconds: self.rapier_seconds,
                half_step_velocities,
                piston_half_step_velocity,
            }),
        }
    }

    fn restore(&mut self, state: EngineState) -> Result<(), String> {
        let OwnState::Rapier(saved) = state.own else {
            return Err("it was written by the reference engine".into());
        };
        if saved.pipeline != self.pipeline {
            return Err(format!(
                "it was written by the {:?} pipeline, the scene runs {:?}",
                saved.pipeline, self.pipeline
            ));
        }
        self.core.restore(state.core)?;
        self.skin = saved.skin;
        // The rebuilt world has found no pairs yet: the next rebuild runs its detection.
        self.predicted_valid = false;
        self.candidates = saved.candidates;
        self.wall_candidates = saved.wall_candidates;
        self.relists = saved.relists;
        self.rapier_seconds = saved.rapier_seconds;
        if self.pipeline == Pipeline::EveryStep {
            let e = self.core.elements();
            for (k, &handle) in self.bodies.iter().enumerate() {
                let [vx, vy, spin] = saved.half_step_velocities[k];
                let body = &mut self.world.bodies[handle];
                body.set_translation(Vector::new(e.x[k], e.y[k]), false);
                body.set_linvel(Vector::new(vx, vy), false);
                body.set_angvel(spin, false);
            }
            if let Some(handle) = self.place_piston_body() {
                let velocity = Vector::new(0.0, saved.piston_half_step_velocity);
                self.world.bodies[handle].set_linvel(velocity, false);
            }
            // The rebuilt world's narrow phase is compared afresh at the next step.
            self.raw_pairs.clear();
            self.push_forces();
        }
        Ok(())
    }
}

impl Rapier {
    /// One step of the every-step pipeline: Rapier's step, then our force pass.
    fn rapier_step(&mut self) -> Result<(), Fault> {
        let dt = self.core.settings().dt;
        let before = self.core.time();
        // The half-step spins Rapier's solver will turn the bodies by: ω_n + τ_n/I·dt/2.
        let e = self.core.elements();
        let inv_moment = 1.0 / self.core.inertia().moment;
        let inv_moment = |k: usize| {
            if e.sizes.is_empty() {
                inv_moment
            } else {
                1.0 / e.sizes.moment[k]
            }
        };
        let largest_turn = (0..e.len())
            .map(|k| (e.spin[k] + e.torque[k] * inv_moment(k) * 0.5 * dt).abs() * dt)
            .fold(0.0, f64::max);
        if largest_turn > MAX_ROTATION {
            return Err(Fault::Rotation {
                largest_turn,
                time: before,
            });
        }
        let mut clock = Instant::now();
        let hooks = self.hooks();
        self.world.step_with_events(hooks, &());
        self.rapier_seconds += clock.elapsed().as_secs_f64();
        self.core.lap_candidates(&mut clock);
        self.core.count_step();
        self.check_quarantine()?;
        // The piston's drop over the step, as the reference integrates it: −V_{n+1/2}·dt.
        let drop = self.pull_state();
        self.core.check_finite()?;
        let largest_move = self.core.max_speed() * dt;
        let prediction = self.core.settings().margin;
        if 2.0 * largest_move * MARGIN_SAFETY > prediction {
            return Err(Fault::Margin {
                largest_move,
                prediction,
                time: self.core.time(),
            });
        }
        let mut clock = Instant::now();
        if self.collect_candidates() {
            self.relist();
        }
        self.core.lap_candidates(&mut clock);
        self.core.finish_step(&self.wall_candidates, before, drop)?;
        // The kick leaves the forces as they are: Rapier gets them for its next step.
        self.push_forces();
        Ok(())
    }
}
