//! Packed runs: under a law that is a function of the approach alone ([`NormalLaw::PACKED`])
//! and without friction, the contacts of a run of pairs are found at once, on packed registers,
//! before each is taken into its pair (docs/design.md §9).

use nalgebra::Vector2;

use super::super::pairs::Pair;
use super::blocks::Columns;
use crate::contact::law::NormalLaw;
use crate::contact::pair::{has_direction, packed_contact, PackedContact};

/// Pairs whose packed contacts are found at once.
pub(super) const RUN: usize = 32;

/// The [`PackedContact`]s of a run of at most [`RUN`] pairs, column by column, so that the loop
/// that finds them (two square roots and two divisions a pair under Hertz's law) runs on packed
/// registers.
pub(super) struct PackedRun {
    approach: [f64; RUN],
    normal_force: [f64; RUN],
    fx: [f64; RUN],
    fy: [f64; RUN],
}

impl Default for PackedRun {
    fn default() -> Self {
        PackedRun {
            approach: [0.0; RUN],
            normal_force: [0.0; RUN],
            fx: [0.0; RUN],
            fy: [0.0; RUN],
        }
    }
}

impl PackedRun {
    /// Finds the contacts of `pairs` under `law` between elements of radius `radius`; false if
    /// the centres of one of them coincide.
    #[inline(always)]
    pub(super) fn find<L: NormalLaw>(
        &mut self,
        law: &L,
        radius: f64,
        columns: &Columns,
        pairs: &[Pair],
    ) -> bool {
        let n = pairs.len();
        let (mut dx, mut dy) = ([0.0; RUN], [0.0; RUN]);
        let (dx, dy) = (&mut dx[..n], &mut dy[..n]);
        for (k, pair) in pairs.iter().enumerate() {
            let (i, j) = (pair.i as usize, pair.j as usize);
            dx[k] = columns.x[i] - columns.x[j];
            dy[k] = columns.y[i] - columns.y[j];
        }
        let approach = &mut self.approach[..n];
        let normal_force = &mut self.normal_force[..n];
        let (fx, fy) = (&mut self.fx[..n], &mut self.fy[..n]);
        let mut directed = true;
        for k in 0..n {
            let offset = Vector2::new(dx[k], dy[k]);
            let distance = offset.norm();
            directed &= has_direction(distance);
            let contact = packed_contact(law, radius, offset, distance);
            approach[k] = contact.approach;
            normal_force[k] = contact.normal_force;
            fx[k] = contact.force_on_i.x;
            fy[k] = contact.force_on_i.y;
        }
        directed
    }

    /// The contact of the run's `k`-th pair.
    #[inline(always)]
    pub(super) fn contact(&self, k: usize) -> PackedContact {
        PackedContact {
            approach: self.approach[k],
            normal_force: self.normal_force[k],
            force_on_i: Vector2::new(self.fx[k], self.fy[k]),
        }
    }
}
