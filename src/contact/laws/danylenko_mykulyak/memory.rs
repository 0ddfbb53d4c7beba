//! What a pair remembers across separation, and the rotation test of eq. (6).
//!
//! When a pair with a plastic flat (`δ_k > 0`) separates, it keeps `(δ_m, δ_k)` and its
//! orientation at separation: both body angles and the angle of the line of centres. On the next
//! contact the memory is reused only if neither element's flat has turned away from the line of
//! centres by more than `φ = 2·arcsin(√(2δ_k/r))` (our reading: δ in φ is `δ_k`, the depth of
//! the flat, whose half-chord seen from the centre subtends `φ/2`). The turn of element k is the
//! change of its body angle minus the change of the line's angle since separation, wrapped to
//! (−π, π]. A flat deeper than `r/2` covers a half of the element: `φ = π`, any turn passes.
//! Otherwise the pair starts fresh; what it dissipated stays booked in the ledger.
//!
//! Between unequal elements (docs/model.md §16) the flat is the chord of radius `a` the two
//! circles share, `a² = 2·(2R*)·δ_k` to first order (`2δ_k` is the overlap, shared between the
//! caps in inverse proportion to the radii), and each element's own flat angle follows from
//! `sin²(φ_k/2) = a²/r_k² = (2δ_k/(2R*))·(2R*/r_k)²`: the law's radius is `2R*`, and for equal
//! elements the ratio is exactly 1.

use super::normal::NormalState;
use super::DanylenkoMykulyak;
use crate::contact::pair::SeparationPose;

/// The angle `φ = 2·arcsin(√(2δ_k/r))` within which a flat of depth `δ_k` is still met on an
/// element of radius `radius` (the law's own for equal elements): its turn is held to it (π
/// once the sine reaches 1).
pub fn flat_angle(law: &DanylenkoMykulyak, residual_approach: f64, radius: f64) -> f64 {
    let ratio = law.radius / radius;
    let sine_squared = 2.0 * residual_approach / law.radius * (ratio * ratio);
    if sine_squared >= 1.0 {
        std::f64::consts::PI
    } else {
        2.0 * sine_squared.sqrt().asin()
    }
}

/// Wraps an angle to (−π, π].
fn wrap(angle: f64) -> f64 {
    let turns = (angle / std::f64::consts::TAU).round();
    angle - turns * std::f64::consts::TAU
}

/// The normal state a pair of elements of radii `radii` brings into a new contact: its memory
/// if the flats still face each other (eq. 6), else a fresh state.
pub fn recall(
    law: &DanylenkoMykulyak,
    remembered: NormalState,
    at_separation: SeparationPose,
    now: SeparationPose,
    [radius_i, radius_j]: [f64; 2],
) -> NormalState {
    let limit_i = flat_angle(law, remembered.residual_approach, radius_i);
    let limit_j = flat_angle(law, remembered.residual_approach, radius_j);
    let line_turn = now.line_angle - at_separation.line_angle;
    let turn_i = wrap(now.angle_i - at_separation.angle_i - line_turn);
    let turn_j = wrap(now.angle_j - at_separation.angle_j - line_turn);
    if turn_i.abs() <= limit_i && turn_j.abs() <= limit_j {
        remembered
    } else {
        NormalState::default()
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::paper_law;
    use super::*;

    const POSE: SeparationPose = SeparationPose {
        angle_i: 0.3,
        angle_j: -1.0,
        line_angle: 2.0,
    };

    fn flat() -> NormalState {
        NormalState {
            max_approach: 2e-5,
            residual_approach: 1e-5,
        }
    }

    #[test]
    fn flat_angle_of_a_shallow_flat() {
        // For δ_k ≪ r, φ ≈ 2√(2δ_k/r).
        let law = paper_law(1e9);
        let phi = flat_angle(&law, 1e-7, law.radius);
        assert!((phi / (2.0 * (2e-7f64 / 0.01).sqrt()) - 1.0).abs() < 1e-5);
        assert_eq!(flat_angle(&law, 0.006, law.radius), std::f64::consts::PI);
    }

    #[test]
    fn memory_survives_a_small_turn_and_is_lost_past_phi() {
        let law = paper_law(1e9);
        let phi = flat_angle(&law, flat().residual_approach, law.radius);
        let small = SeparationPose {
            angle_i: POSE.angle_i + 0.9 * phi,
            ..POSE
        };
        assert_eq!(recall(&law, flat(), POSE, small, [law.radius; 2]), flat());
        let large = SeparationPose {
            angle_j: POSE.angle_j - 1.1 * phi,
            ..POSE
        };
        assert_eq!(
            recall(&law, flat(), POSE, large, [law.radius; 2]),
            NormalState::default()
        );
    }

    #[test]
    fn rolling_together_with_the_line_keeps_the_flats_facing() {
        // The pair turns as a rigid body by a large angle: the flats still face each other.
        let law = paper_law(1e9);
        let turned = SeparationPose {
            angle_i: POSE.angle_i + 2.5,
            angle_j: POSE.angle_j + 2.5,
            line_angle: POSE.line_angle + 2.5,
        };
        assert_eq!(recall(&law, flat(), POSE, turned, [law.radius; 2]), flat());
        let full_turn = SeparationPose {
            angle_i: POSE.angle_i + std::f64::consts::TAU,
            ..POSE
        };
        assert_eq!(
            recall(&law, flat(), POSE, full_turn, [law.radius; 2]),
            flat()
        );
    }

    #[test]
    fn between_unequal_elements_each_flat_subtends_its_own_angle() {
        // The pair's law is at r = 2R*; the chord a² = 2·(2R*)·δ_k is each element's flat, of
        // angle sin²(φ_k/2) = a²/r_k²: wider on the smaller element.
        let (small, large) = (0.01, 0.03);
        let law = paper_law(1e9).between(2.0 * small * large / (small + large));
        let depth = 1e-6;
        let chord_squared = 2.0 * law.radius * depth;
        for radius in [small, large] {
            let half = 0.5 * flat_angle(&law, depth, radius);
            let expected = chord_squared / (radius * radius);
            assert!((half.sin().powi(2) / expected - 1.0).abs() < 1e-12);
        }
        // A turn between the two angles keeps the flat on the small element, not on the large.
        let phi_small = flat_angle(&law, depth, small);
        let phi_large = flat_angle(&law, depth, large);
        assert!(phi_small > phi_large);
        let flat = NormalState {
            max_approach: 2.0 * depth,
            residual_approach: depth,
        };
        let turn = 0.5 * (phi_small + phi_large);
        let turned_i = SeparationPose {
            angle_i: POSE.angle_i + turn,
            ..POSE
        };
        assert_eq!(recall(&law, flat, POSE, turned_i, [small, large]), flat);
        let turned_j = SeparationPose {
            angle_j: POSE.angle_j + turn,
            ..POSE
        };
        assert_eq!(
            recall(&law, flat, POSE, turned_j, [small, large]),
            NormalState::default()
        );
    }
}
