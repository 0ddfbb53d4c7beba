//! One pair of elements evaluated end to end: geometry (eq. 1), memory (eq. 6), normal law
//! (eqs. 2–5), tangential law (eqs. 7–9), the force and torques on both elements and the step's
//! dissipation. Both engines call [`evaluate`] on the same candidate pairs.
//!
//! Timing (docs/model.md §6): positions are those at the end of the step, velocities and spins the
//! half-step ones of velocity Verlet. The normal force and the directions of the force use the
//! end-of-step geometry; the tangential increment `−C_s·w_t·dt` uses the half-step velocities
//! with the mid-step geometry (`x − v·dt/2`), which keeps the energy balance of a frictional
//! scene second order in dt. At the initial evaluation (no step yet) the spring is not advanced.
//!
//! Separation and memory. A plastic pair stops pressing (`F_n = 0`) at `δ = δ_k`, while its
//! elements still overlap geometrically; it then keeps `(δ_m, δ_k)` and its orientation. The
//! rotation test of eq. (6) is made when the elements overlap again after having been apart
//! (δ rising through 0), so that a forgotten flat changes the force only from `δ ≈ 0` and never
//! creates stored energy out of nothing. Without memory (`contact.memory = false`) the flat is
//! forgotten once the elements are apart (δ ≤ 0), for the same reason.

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use super::energy::plastic_dissipation;
use super::memory::{recall, SeparationPose};
use super::normal::{elastic_branch, normal_force_as, Branch, NormalState};
use super::tangential::{slip_velocity, tangential_force};
use super::ContactLaw;

/// The state of one element as a pair evaluation sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Element {
    /// Centre at the end of the step (m).
    pub position: Vector2<f64>,
    /// Half-step velocity (m/s).
    pub velocity: Vector2<f64>,
    /// Body angle at the end of the step (rad).
    pub angle: f64,
    /// Half-step angular velocity (rad/s).
    pub spin: f64,
}

/// Everything a pair carries from step to step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PairState {
    /// `δ_m`, `δ_k` (eqs. 4–5); always fresh under the elastic law.
    pub normal: NormalState,
    /// Tangential spring `F_s` (N) along `t`; 0 when apart or frictionless.
    pub shear_force: f64,
    /// Whether the pair pressed on each other (`F_n > 0`) after the last evaluation.
    pub touching: bool,
    /// Whether the elements overlapped geometrically (δ > 0) at the last evaluation.
    pub overlapping: bool,
}

/// The orientation at the last separation of a pair that keeps a plastic flat (eq. 6), kept
/// beside its [`PairState`]: only a law with memory reads or writes it, and only when the pair
/// separates or meets again, so a pass over many pairs need not carry it.
pub type Pose = Option<SeparationPose>;

impl PairState {
    /// True when nothing needs to be remembered: the pair can be forgotten.
    pub fn is_blank(&self) -> bool {
        !self.touching
            && !self.overlapping
            && self.shear_force == 0.0
            && self.normal == NormalState::default()
    }
}

/// What one evaluation produced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairOutcome {
    /// Force on i (N); j receives its opposite.
    pub force_on_i: Vector2<f64>,
    /// Torque on each of i and j (N·m): `−(r − δ)·F_s`.
    pub torque: f64,
    /// Approach δ from eq. (1) (m).
    pub approach: f64,
    /// `F_n` (N).
    pub normal_force: f64,
    /// Branch of the normal law.
    pub branch: Branch,
    /// Growth of the plastic dissipation `D(δ_m)` during this evaluation (J).
    pub plastic_dissipation: f64,
    /// Friction dissipation of this step (J).
    pub friction_dissipation: f64,
}

/// A pair whose geometry has no direction: the centres coincide.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("centres coincide (distance {distance} m): the line of centres is undefined")]
pub struct CentresCoincide {
    /// The offending distance.
    pub distance: f64,
}

/// Unit normal from j to i and half-overlap approach δ = r − d/2 (eq. 1).
fn line_of_centres(
    law: &ContactLaw,
    xi: Vector2<f64>,
    xj: Vector2<f64>,
) -> Result<(Vector2<f64>, f64), CentresCoincide> {
    let (offset, distance) = separation(xi, xj)?;
    Ok((offset / distance, approach(law, distance)))
}

/// The offset `x_i − x_j` and its length `d`, which must be positive and finite.
#[inline(always)]
fn separation(xi: Vector2<f64>, xj: Vector2<f64>) -> Result<(Vector2<f64>, f64), CentresCoincide> {
    let offset = xi - xj;
    let distance = offset.norm();
    if !has_direction(distance) {
        return Err(CentresCoincide { distance });
    }
    Ok((offset, distance))
}

/// Whether centres `d` apart define a line of centres: `d` positive and finite.
#[inline(always)]
pub fn has_direction(distance: f64) -> bool {
    !(distance.is_nan() || distance <= 0.0 || distance.is_infinite())
}

/// What Hertz's law alone (elastic, frictionless) makes of a pair's geometry: all of its
/// evaluation that does not depend on the pair's state. A pass over many pairs finds these for
/// a run of pairs at once, on packed registers, before [`hertz_outcome`] takes each into its
/// pair (docs/design.md §9); [`evaluate`] composes the two for one pair.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HertzContact {
    /// Approach δ (eq. 1) (m).
    pub approach: f64,
    /// `F_n = C·max(δ, 0)^{3/2}` (eq. 2) (N).
    pub normal_force: f64,
    /// `F_n·n` (N).
    pub force_on_i: Vector2<f64>,
}

/// The [`HertzContact`] of centres `offset = x_i − x_j` apart, `distance = |offset|` (which
/// [`has_direction`]).
#[inline(always)]
pub fn hertz_contact(law: &ContactLaw, offset: Vector2<f64>, distance: f64) -> HertzContact {
    let approach = approach(law, distance);
    let normal = offset / distance;
    let normal_force = normal_force_as::<false>(law, approach, NormalState::default()).force;
    HertzContact {
        approach,
        normal_force,
        force_on_i: normal * normal_force,
    }
}

/// The evaluation of a pair under Hertz's law alone, from its [`HertzContact`]; updates its
/// state (whether it presses, whether the elements overlap).
#[inline(always)]
pub fn hertz_outcome(
    law: &ContactLaw,
    contact: HertzContact,
    state: &mut PairState,
) -> PairOutcome {
    state.touching = contact.normal_force > 0.0;
    state.overlapping = contact.approach > 0.0;
    PairOutcome {
        force_on_i: contact.force_on_i,
        torque: -(law.radius - contact.approach) * state.shear_force,
        approach: contact.approach,
        normal_force: contact.normal_force,
        branch: elastic_branch(contact.approach),
        plastic_dissipation: 0.0,
        friction_dissipation: 0.0,
    }
}

/// The paper's approach, the half overlap `δ = r − d/2` of two elements whose centres are `d`
/// apart (eq. 1).
pub fn approach(law: &ContactLaw, distance: f64) -> f64 {
    law.radius - 0.5 * distance
}

/// Evaluates the pair (i, j) over a step of length `dt` (`None` for the initial evaluation) and
/// updates its state. The features are read from `law`; the engines call the compiled variant
/// of [`super::model`] instead.
pub fn evaluate(
    law: &ContactLaw,
    i: &Element,
    j: &Element,
    dt: Option<f64>,
    state: &mut PairState,
    pose: &mut Pose,
) -> Result<PairOutcome, CentresCoincide> {
    match (law.is_plastic(), law.has_friction(), law.memory) {
        (false, false, _) => evaluate_as::<false, false, false>(law, i, j, dt, state, pose),
        (false, true, _) => evaluate_as::<false, true, false>(law, i, j, dt, state, pose),
        (true, false, false) => evaluate_as::<true, false, false>(law, i, j, dt, state, pose),
        (true, false, true) => evaluate_as::<true, false, true>(law, i, j, dt, state, pose),
        (true, true, false) => evaluate_as::<true, true, false>(law, i, j, dt, state, pose),
        (true, true, true) => evaluate_as::<true, true, true>(law, i, j, dt, state, pose),
    }
}

/// [`evaluate`] compiled for one combination of features: `PLASTIC` (`P_pl` finite),
/// `FRICTION` (a tangential spring) and `MEMORY` (eq. 6; meaningful only with `PLASTIC`, since
/// an elastic pair has no flat to remember). A feature that is off is not in the code at all.
#[inline(always)]
pub fn evaluate_as<const PLASTIC: bool, const FRICTION: bool, const MEMORY: bool>(
    law: &ContactLaw,
    i: &Element,
    j: &Element,
    dt: Option<f64>,
    state: &mut PairState,
    pose: &mut Pose,
) -> Result<PairOutcome, CentresCoincide> {
    let (offset, distance) = separation(i.position, j.position)?;
    if !PLASTIC && !FRICTION {
        return Ok(hertz_outcome(
            law,
            hertz_contact(law, offset, distance),
            state,
        ));
    }
    let approach = approach(law, distance);
    let overlapping = approach > 0.0;
    // A pair apart that carries no spring and did not press at the last evaluation exerts
    // nothing, dissipates nothing and keeps what it kept: the line of centres, the normal law
    // and the spring are not needed. About half the candidates are such pairs, in no order a
    // processor predicts: Hertz's law alone is faster without this branch (docs/design.md §9).
    let spring_free = !FRICTION || state.shear_force == 0.0;
    let pose_kept = PLASTIC && MEMORY && state.touching;
    if (PLASTIC || FRICTION) && !overlapping && spring_free && !pose_kept {
        if PLASTIC && !MEMORY {
            // Without eq. (6) a pair forgets its flat once the elements are really apart.
            state.normal = NormalState::default();
        }
        state.touching = false;
        state.overlapping = false;
        // The zero force and torque of the full evaluation, to the sign of each zero: the
        // offset points as the unit normal does.
        let force_on_i = if FRICTION {
            offset * 0.0 + Vector2::new(-offset.y, offset.x) * state.shear_force
        } else {
            offset * 0.0
        };
        return Ok(PairOutcome {
            force_on_i,
            torque: -(law.radius - approach) * state.shear_force,
            approach,
            normal_force: 0.0,
            branch: Branch::Apart,
            plastic_dissipation: 0.0,
            friction_dissipation: 0.0,
        });
    }
    let normal = offset / distance;
    if PLASTIC && MEMORY && overlapping && !state.overlapping {
        // The elements meet again: do the flats still face each other (eq. 6)?
        if let Some(then) = *pose {
            let now = SeparationPose {
                angle_i: i.angle,
                angle_j: j.angle,
                line_angle: normal.y.atan2(normal.x),
            };
            state.normal = recall(law, state.normal, then, now);
            if state.normal == NormalState::default() {
                *pose = None;
            }
        }
    }

    let response = normal_force_as::<PLASTIC>(law, approach, state.normal);
    let plastic = if PLASTIC && response.branch == Branch::Plastic {
        plastic_dissipation(law, response.state.max_approach)
            - plastic_dissipation(law, state.normal.max_approach)
    } else {
        0.0
    };
    state.normal = response.state;

    let mut friction_loss = 0.0;
    if let Some(dt) = dt {
        if FRICTION && (response.force > 0.0 || state.shear_force != 0.0) {
            let (mid_normal, mid_approach) = line_of_centres(
                law,
                i.position - i.velocity * (0.5 * dt),
                j.position - j.velocity * (0.5 * dt),
            )?;
            let mid_tangent = Vector2::new(-mid_normal.y, mid_normal.x);
            let w = slip_velocity(
                (i.velocity - j.velocity).dot(&mid_tangent),
                law.radius - mid_approach,
                i.spin + j.spin,
            );
            let tangential =
                tangential_force(law, law.friction, state.shear_force, response.force, w, dt);
            state.shear_force = tangential.force;
            friction_loss = tangential.dissipation;
        }
    }

    let touching = response.force > 0.0;
    if PLASTIC && MEMORY {
        // Only a law with memory keeps a pose; the others never branch on it.
        if touching {
            // A pose is dropped when the pair presses again, and none is taken while it
            // presses: a pair that pressed before has none to drop, and the pose column is left
            // alone.
            if !state.touching {
                *pose = None;
            }
        } else if state.touching && state.normal.residual_approach > 0.0 {
            *pose = Some(SeparationPose {
                angle_i: i.angle,
                angle_j: j.angle,
                line_angle: normal.y.atan2(normal.x),
            });
        }
    }
    if PLASTIC && !MEMORY && !overlapping {
        // Without eq. (6) a pair forgets its flat once the elements are really apart.
        state.normal = NormalState::default();
    }
    state.touching = touching;
    state.overlapping = overlapping;

    let force_on_i = if FRICTION {
        let tangent = Vector2::new(-normal.y, normal.x);
        normal * response.force + tangent * state.shear_force
    } else {
        normal * response.force
    };
    Ok(PairOutcome {
        force_on_i,
        torque: -(law.radius - approach) * state.shear_force,
        approach,
        normal_force: response.force,
        branch: response.branch,
        plastic_dissipation: plastic,
        friction_dissipation: friction_loss,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::energy::stored_normal_energy;
    use crate::contact::normal::{hertz_force, normal_force};
    use crate::contact::tests::paper_law;

    /// The paper's law with steel's modulus: δ_pl ≈ 0.004 r at P_pl = 1e9 Pa.
    fn steel_law(plastic_limit: f64) -> ContactLaw {
        ContactLaw {
            hertz: crate::contact::HertzConstant::Paper.value(2.0e11, 0.29, 0.01),
            ..paper_law(plastic_limit)
        }
    }

    fn at(x: f64, vx: f64, spin: f64) -> Element {
        Element {
            position: Vector2::new(x, 0.0),
            velocity: Vector2::new(vx, 0.0),
            angle: 0.0,
            spin,
        }
    }

    #[test]
    fn a_sliding_spinning_pair_conserves_angular_momentum_about_any_point() {
        // The torques −(r − δ)F_s on both elements balance the moment of the contact force
        // about any point only because the lever arms add up to the centre distance
        // d = 2(r − δ): (x_i − x_j) × F = d·F_s.
        let law = paper_law(1e9);
        let mut state = PairState::default();
        let line = Vector2::new(0.6, 0.8);
        let i = Element {
            position: Vector2::new(0.3, -0.2) + line * 0.0099,
            velocity: Vector2::new(-1.0, 0.4),
            angle: 0.0,
            spin: 3.0,
        };
        let j = Element {
            position: Vector2::new(0.3, -0.2) - line * 0.0099,
            velocity: Vector2::new(1.0, -2.0),
            angle: 0.0,
            spin: 50.0,
        };
        let mut pose = None;
        let mut out = evaluate(&law, &i, &j, Some(1e-6), &mut state, &mut pose).unwrap();
        for _ in 0..3 {
            out = evaluate(&law, &i, &j, Some(1e-6), &mut state, &mut pose).unwrap();
        }
        assert!(
            state.shear_force.abs() > 1e-3 * out.normal_force,
            "{state:?}"
        );
        let cross = |a: Vector2<f64>, b: Vector2<f64>| a.x * b.y - a.y * b.x;
        for origin in [Vector2::zeros(), Vector2::new(-4.0, 7.0)] {
            let moment = cross(i.position - origin, out.force_on_i)
                + cross(j.position - origin, -out.force_on_i)
                + 2.0 * out.torque;
            let scale = (i.position - origin).norm() * out.force_on_i.norm();
            assert!(moment.abs() < 1e-12 * scale, "{moment} of {scale}");
        }
    }

    /// The pair apart by `distance` along x, evaluated from `state` without touching it.
    fn normal_at(law: &ContactLaw, distance: f64, state: PairState) -> (f64, f64) {
        let mut probe = state;
        let i = at(0.5 * distance, 0.0, 0.0);
        let j = at(-0.5 * distance, 0.0, 0.0);
        let out = evaluate(law, &i, &j, None, &mut probe, &mut None).unwrap();
        let energy = stored_normal_energy(law, out.approach, state.normal);
        (out.normal_force, energy)
    }

    #[test]
    fn the_normal_force_is_minus_the_gradient_of_the_stored_energy_along_the_centre_distance() {
        let law = steel_law(1e9);
        let mut loaded = PairState::default();
        let deep = 2.0 * (law.radius - 4.0 * law.yield_approach());
        evaluate(
            &law,
            &at(deep / 2.0, 0.0, 0.0),
            &at(-deep / 2.0, 0.0, 0.0),
            None,
            &mut loaded,
            &mut None,
        )
        .unwrap();
        assert!(loaded.normal.residual_approach > 0.0);
        // Virgin elastic (below δ_pl) and reloading along eq. (4) below δ_m.
        let cases = [
            (PairState::default(), 0.5 * law.yield_approach()),
            (
                loaded,
                0.5 * (loaded.normal.residual_approach + loaded.normal.max_approach),
            ),
        ];
        for (state, approach) in cases {
            let distance = 2.0 * (law.radius - approach);
            let h = 1e-4 * approach;
            let (force, _) = normal_at(&law, distance, state);
            let (_, closer) = normal_at(&law, distance - h, state);
            let (_, farther) = normal_at(&law, distance + h, state);
            let slope = (farther - closer) / (2.0 * h);
            assert!((-slope / force - 1.0).abs() < 1e-6, "{slope} vs {force}");
        }
    }

    #[test]
    fn without_memory_a_pair_apart_reloads_as_new_and_with_memory_on_its_flat() {
        let press = |law: &ContactLaw, (state, pose): &mut (PairState, Pose), approach: f64| {
            let half = law.radius - approach;
            let (i, j) = (at(half, 0.0, 0.0), at(-half, 0.0, 0.0));
            evaluate(law, &i, &j, None, state, pose).unwrap()
        };
        for memory in [true, false] {
            let law = ContactLaw {
                memory,
                ..steel_law(1e9)
            };
            let mut state = (PairState::default(), None);
            press(&law, &mut state, 4.0 * law.yield_approach());
            let residual = state.0.normal.residual_approach;
            // Unloaded but still overlapping: both laws keep the flat.
            press(&law, &mut state, 0.5 * residual);
            assert_eq!(state.0.normal.residual_approach, residual);
            // Apart, then pressed again to 2δ_k.
            press(&law, &mut state, -1e-6);
            let again = press(&law, &mut state, 2.0 * residual);
            let expected = if memory {
                hertz_force(&law, residual)
            } else {
                normal_force(&law, 2.0 * residual, NormalState::default()).force
            };
            assert!(
                (again.normal_force / expected - 1.0).abs() < 1e-12,
                "{memory}"
            );
        }
    }

    #[test]
    fn coinciding_centres_are_refused() {
        let law = paper_law(1e9);
        let mut state = PairState::default();
        let e = at(0.0, 0.0, 0.0);
        assert!(evaluate(&law, &e, &e, None, &mut state, &mut None).is_err());
    }

    #[test]
    fn a_plastic_pair_remembers_its_flat_after_separation() {
        let law = steel_law(1e9);
        let (mut state, mut pose) = (PairState::default(), None);
        let deep = 2.0 * (law.radius - 3.0 * law.yield_approach());
        evaluate(
            &law,
            &at(deep / 2.0, 0.0, 0.0),
            &at(-deep / 2.0, 0.0, 0.0),
            None,
            &mut state,
            &mut pose,
        )
        .unwrap();
        assert!(state.normal.residual_approach > 0.0);
        let apart = 2.0 * law.radius;
        evaluate(
            &law,
            &at(apart / 2.0, 0.0, 0.0),
            &at(-apart / 2.0, 0.0, 0.0),
            None,
            &mut state,
            &mut pose,
        )
        .unwrap();
        assert!(!state.touching && pose.is_some());
        assert!(state.normal.residual_approach > 0.0);
    }
}
