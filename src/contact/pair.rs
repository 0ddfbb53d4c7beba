//! One pair of elements evaluated end to end under any normal law ([`super::law`]): geometry
//! (eq. 1), memory across separation (eq. 6 for the paper's law), the normal law, the
//! tangential spring (eqs. 7–9), the force and torques on both elements and the step's
//! dissipation. Both engines call [`evaluate_as`] on the same candidate pairs.
//!
//! Timing (docs/model.md §6): positions are those at the end of the step, velocities and spins the
//! half-step ones of velocity Verlet. The normal force and the directions of the force use the
//! end-of-step geometry; the tangential increment `−C_s·w_t·dt` uses the half-step velocities
//! with the mid-step geometry (`x − v·dt/2`), which keeps the energy balance of a frictional
//! scene second order in dt, and so does the approach rate of a law that reads one. At the
//! initial evaluation (no step yet) the spring is not advanced.
//!
//! Separation and memory. A plastic pair stops pressing (`F_n = 0`) at `δ = δ_k`, while its
//! elements still overlap geometrically; it then keeps its history and, under a law that
//! recalls it by pose ([`Recall::Pose`]), its orientation. The rotation test of eq. (6) is made
//! when the elements overlap again after having been apart (δ rising through 0), so that a
//! forgotten flat changes the force only from `δ ≈ 0` and never creates stored energy out of
//! nothing. A law whose history lasts [`Recall::UntilApart`] forgets it once the elements are
//! apart (δ ≤ 0), for the same reason.

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use super::law::{Body, Branch, Equivalent, History, NormalLaw, Recall};
use super::tangential::{slip_velocity, tangential_force, unequal_slip_velocity, Tangential};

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
    /// The normal law's [`History`], as its two values (the paper's law: `δ_m`, `δ_k`); always
    /// fresh under a law without history.
    pub history: [f64; 2],
    /// Tangential spring `F_s` (N) along `t`; 0 when apart or frictionless.
    pub shear_force: f64,
    /// Whether the pair pressed on each other (`F_n > 0`) after the last evaluation.
    pub touching: bool,
    /// Whether the elements overlapped geometrically (δ > 0) at the last evaluation.
    pub overlapping: bool,
}

/// Orientation of a pair when it separated (rad).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SeparationPose {
    /// Body angle of element i.
    pub angle_i: f64,
    /// Body angle of element j.
    pub angle_j: f64,
    /// Angle of the line of centres `n = (x_i − x_j)/d`.
    pub line_angle: f64,
}

/// The orientation at the last separation of a pair that keeps a plastic flat (eq. 6), kept
/// beside its [`PairState`]: only a law that recalls by pose reads or writes it, and only when
/// the pair separates or meets again, so a pass over many pairs need not carry it.
pub type Pose = Option<SeparationPose>;

impl PairState {
    /// True when nothing needs to be remembered: the pair can be forgotten.
    pub fn is_blank(&self) -> bool {
        !self.touching && !self.overlapping && self.shear_force == 0.0 && self.history == [0.0; 2]
    }
}

/// What one evaluation produced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairOutcome {
    /// Force on i (N); j receives its opposite.
    pub force_on_i: Vector2<f64>,
    /// Torque on i (N·m): `−(r_i − δ)·F_s`.
    pub torque: f64,
    /// Torque on j (N·m): `−(r_j − δ)·F_s`, the torque on i between equal elements.
    pub torque_j: f64,
    /// Approach δ from eq. (1) (m).
    pub approach: f64,
    /// `F_n` (N).
    pub normal_force: f64,
    /// Branch of the normal law.
    pub branch: Branch,
    /// What the normal law dissipated during this evaluation (J), booked to its account.
    pub normal_dissipation: f64,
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
    radius: f64,
    xi: Vector2<f64>,
    xj: Vector2<f64>,
) -> Result<(Vector2<f64>, f64), CentresCoincide> {
    let (offset, distance) = separation(xi, xj)?;
    Ok((offset / distance, approach(radius, distance)))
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

/// What a [`NormalLaw::PACKED`] law makes of a frictionless pair's geometry: all of its
/// evaluation that does not depend on the pair's state. A pass over many pairs finds these for
/// a run of pairs at once, on packed registers, before [`packed_outcome`] takes each into its
/// pair (docs/design.md §9); [`evaluate_as`] composes the two for one pair.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PackedContact {
    /// Approach δ (eq. 1) (m).
    pub approach: f64,
    /// `F_n` (N), the law's [`NormalLaw::packed_force`].
    pub normal_force: f64,
    /// `F_n·n` (N).
    pub force_on_i: Vector2<f64>,
}

/// The [`PackedContact`] of centres `offset = x_i − x_j` apart, `distance = |offset|` (which
/// [`has_direction`]).
#[inline(always)]
pub fn packed_contact<L: NormalLaw>(
    law: &L,
    reach: f64,
    offset: Vector2<f64>,
    distance: f64,
) -> PackedContact {
    let approach = approach(reach, distance);
    let normal = offset / distance;
    let normal_force = law.packed_force(approach);
    PackedContact {
        approach,
        normal_force,
        force_on_i: normal * normal_force,
    }
}

/// The evaluation of a frictionless pair of elements of radii `radii` under a packed law, from
/// its [`PackedContact`]; updates its state (whether it presses, whether the elements overlap).
#[inline(always)]
pub fn packed_outcome(
    [radius_i, radius_j]: [f64; 2],
    contact: PackedContact,
    state: &mut PairState,
) -> PairOutcome {
    state.touching = contact.normal_force > 0.0;
    state.overlapping = contact.approach > 0.0;
    PairOutcome {
        force_on_i: contact.force_on_i,
        torque: -(radius_i - contact.approach) * state.shear_force,
        torque_j: -(radius_j - contact.approach) * state.shear_force,
        approach: contact.approach,
        normal_force: contact.normal_force,
        branch: if contact.approach > 0.0 {
            Branch::Elastic
        } else {
            Branch::Apart
        },
        normal_dissipation: 0.0,
        friction_dissipation: 0.0,
    }
}

/// The paper's approach, the half overlap `δ = r − d/2` of two elements of radius `r` whose
/// centres are `d` apart (eq. 1); between unequal elements `r` is the mean radius
/// `(r_i + r_j)/2` (docs/model.md §16), the pair's `reach`.
pub fn approach(reach: f64, distance: f64) -> f64 {
    reach - 0.5 * distance
}

/// Half the sum of two radii, the `r` of eq. (1) between unequal elements.
#[inline(always)]
pub fn reach([radius_i, radius_j]: [f64; 2]) -> f64 {
    0.5 * (radius_i + radius_j)
}

/// The approach rate `δ̇ = −½(v_i − v_j)·n` (m/s) of half-step velocities, with the line of
/// centres at mid-step (`x − v·dt/2`; at the end-of-step `normal` at the initial evaluation).
#[inline(always)]
fn approach_rate(
    radius: f64,
    i: &Element,
    j: &Element,
    dt: Option<f64>,
    normal: Vector2<f64>,
) -> f64 {
    let mid = dt.and_then(|dt| {
        line_of_centres(
            radius,
            i.position - i.velocity * (0.5 * dt),
            j.position - j.velocity * (0.5 * dt),
        )
        .ok()
    });
    let direction = mid.map_or(normal, |(mid_normal, _)| mid_normal);
    -0.5 * (i.velocity - j.velocity).dot(&direction)
}

/// Evaluates the pair (i, j) under `law` and the spring `tangential` (on with `FRICTION`) over
/// a step of length `dt` (`None` for the initial evaluation), and updates its state: between
/// elements of radius `radius`, or, with `POLY`, of the `bodies` given, under `law` taken
/// [`NormalLaw::between`] them (docs/model.md §16). What the law does not need is not
/// compiled: a packed frictionless law is its [`PackedContact`] alone.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn evaluate_as<L: NormalLaw, const FRICTION: bool, const POLY: bool>(
    law: &L,
    radius: f64,
    tangential: &Tangential,
    i: &Element,
    j: &Element,
    bodies: Option<[Body; 2]>,
    dt: Option<f64>,
    state: &mut PairState,
    pose: &mut Pose,
) -> Result<PairOutcome, CentresCoincide> {
    let bodies = if POLY {
        bodies.expect("a polydisperse pair is given its bodies")
    } else {
        [Body {
            radius,
            mass: f64::NAN,
        }; 2]
    };
    let radii = bodies.map(|b| b.radius);
    let reach = if POLY { reach(radii) } else { radius };
    let pair_law = |law: &L| {
        if POLY {
            law.between(Equivalent::of_pair(bodies[0], bodies[1]))
        } else {
            *law
        }
    };
    // What the pair carries is read before its geometry: the test of an idle pair below then
    // branches on the spring first, as the pass did before the laws became plug-ins; on the
    // other order the frictional pass of `dem2d bench` ran 9–12 % slower (issue 18).
    let recall_by_pose = L::RECALL == Recall::Pose;
    let spring_free = !FRICTION || state.shear_force == 0.0;
    let pose_kept = recall_by_pose && state.touching;
    // A law that reads the rate books its loss with the force of the evaluation before: its
    // pair is idle only once that is booked and gone.
    let history_free = !L::RATE || state.history == [0.0; 2];
    let (offset, distance) = separation(i.position, j.position)?;
    if L::PACKED && !FRICTION {
        return Ok(packed_outcome(
            radii,
            packed_contact(&pair_law(law), reach, offset, distance),
            state,
        ));
    }
    let forgets_apart = L::RECALL == Recall::UntilApart;
    let approach = approach(reach, distance);
    let overlapping = approach > 0.0;
    // A pair apart that carries no spring and did not press at the last evaluation exerts
    // nothing, dissipates nothing and keeps what it kept: the line of centres, the normal law
    // and the spring are not needed. About half the candidates are such pairs, in no order a
    // processor predicts: a packed law alone is faster without this branch (docs/design.md §9).
    if spring_free && history_free && !pose_kept && !overlapping {
        if forgets_apart {
            // The history lasts while the elements overlap.
            state.history = [0.0; 2];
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
            torque: -(radii[0] - approach) * state.shear_force,
            torque_j: -(radii[1] - approach) * state.shear_force,
            approach,
            normal_force: 0.0,
            branch: Branch::Apart,
            normal_dissipation: 0.0,
            friction_dissipation: 0.0,
        });
    }
    let law = &pair_law(law);
    let normal = offset / distance;
    let mut history = L::History::from_values(state.history);
    if recall_by_pose && overlapping && !state.overlapping {
        // The elements meet again: does the law still recall its history (eq. 6)?
        if let Some(then) = *pose {
            let now = SeparationPose {
                angle_i: i.angle,
                angle_j: j.angle,
                line_angle: normal.y.atan2(normal.x),
            };
            history = law.recall(history, then, now, radii);
            if history == L::History::default() {
                *pose = None;
            }
        }
    }

    let rate = if L::RATE {
        approach_rate(reach, i, j, dt, normal)
    } else {
        0.0
    };
    let response = law.normal(approach, rate, dt, &mut history);
    state.history = history.values();

    let mut friction_loss = 0.0;
    if let Some(dt) = dt {
        if FRICTION && (response.force > 0.0 || state.shear_force != 0.0) {
            let (mid_normal, mid_approach) = line_of_centres(
                reach,
                i.position - i.velocity * (0.5 * dt),
                j.position - j.velocity * (0.5 * dt),
            )?;
            let mid_tangent = Vector2::new(-mid_normal.y, mid_normal.x);
            let sliding = (i.velocity - j.velocity).dot(&mid_tangent);
            let w = if POLY {
                unequal_slip_velocity(
                    sliding,
                    [radii[0] - mid_approach, radii[1] - mid_approach],
                    [i.spin, j.spin],
                )
            } else {
                slip_velocity(sliding, radius - mid_approach, i.spin + j.spin)
            };
            let spring = tangential_force(
                tangential,
                tangential.friction,
                state.shear_force,
                response.force,
                w,
                dt,
            );
            state.shear_force = spring.force;
            friction_loss = spring.dissipation;
        }
    }

    let touching = response.force > 0.0;
    if recall_by_pose {
        // Only a law that recalls by pose keeps one; the others never branch on it.
        if touching {
            // A pose is dropped when the pair presses again, and none is taken while it
            // presses: a pair that pressed before has none to drop, and the pose column is left
            // alone.
            if !state.touching {
                *pose = None;
            }
        } else if state.touching && law.keeps_pose(&history) {
            *pose = Some(SeparationPose {
                angle_i: i.angle,
                angle_j: j.angle,
                line_angle: normal.y.atan2(normal.x),
            });
        }
    }
    if forgets_apart && !overlapping {
        // The history lasts while the elements overlap.
        state.history = [0.0; 2];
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
        torque: -(radii[0] - approach) * state.shear_force,
        torque_j: -(radii[1] - approach) * state.shear_force,
        approach,
        normal_force: response.force,
        branch: response.branch,
        normal_dissipation: response.dissipation,
        friction_dissipation: friction_loss,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::laws::danylenko_mykulyak::energy::stored_normal_energy;
    use crate::contact::laws::danylenko_mykulyak::normal::{
        hertz_force, normal_force, NormalState,
    };
    use crate::contact::laws::danylenko_mykulyak::tests::paper_law;
    use crate::contact::laws::danylenko_mykulyak::{self, DanylenkoMykulyak};

    /// The pair under the paper's law and its springs (C_s = 2.7e6 N/m, C_k = 0.1).
    fn evaluate(
        law: &DanylenkoMykulyak,
        i: &Element,
        j: &Element,
        dt: Option<f64>,
        state: &mut PairState,
        pose: &mut Pose,
    ) -> Result<PairOutcome, CentresCoincide> {
        let springs = Tangential {
            shear_stiffness: 2.7e6,
            friction: 0.1,
            wall_friction: 0.0,
        };
        danylenko_mykulyak::evaluate(law, &springs, i, j, dt, state, pose)
    }

    /// What the paper's law remembers of a pair.
    fn flat(state: &PairState) -> NormalState {
        NormalState::from_values(state.history)
    }

    /// The paper's law with steel's modulus: δ_pl ≈ 0.004 r at P_pl = 1e9 Pa.
    fn steel_law(plastic_limit: f64) -> DanylenkoMykulyak {
        DanylenkoMykulyak {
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
    fn normal_at(law: &DanylenkoMykulyak, distance: f64, state: PairState) -> (f64, f64) {
        let mut probe = state;
        let i = at(0.5 * distance, 0.0, 0.0);
        let j = at(-0.5 * distance, 0.0, 0.0);
        let out = evaluate(law, &i, &j, None, &mut probe, &mut None).unwrap();
        let energy = stored_normal_energy(law, out.approach, flat(&state));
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
        assert!(flat(&loaded).residual_approach > 0.0);
        // Virgin elastic (below δ_pl) and reloading along eq. (4) below δ_m.
        let cases = [
            (PairState::default(), 0.5 * law.yield_approach()),
            (
                loaded,
                0.5 * (flat(&loaded).residual_approach + flat(&loaded).max_approach),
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
        let press =
            |law: &DanylenkoMykulyak, (state, pose): &mut (PairState, Pose), approach: f64| {
                let half = law.radius - approach;
                let (i, j) = (at(half, 0.0, 0.0), at(-half, 0.0, 0.0));
                evaluate(law, &i, &j, None, state, pose).unwrap()
            };
        for memory in [true, false] {
            let law = DanylenkoMykulyak {
                memory,
                ..steel_law(1e9)
            };
            let mut state = (PairState::default(), None);
            press(&law, &mut state, 4.0 * law.yield_approach());
            let residual = flat(&state.0).residual_approach;
            // Unloaded but still overlapping: both laws keep the flat.
            press(&law, &mut state, 0.5 * residual);
            assert_eq!(flat(&state.0).residual_approach, residual);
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
        assert!(flat(&state).residual_approach > 0.0);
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
        assert!(flat(&state).residual_approach > 0.0);
    }
}
