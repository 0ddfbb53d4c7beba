//! The planes of the box: the left wall (x = 0), the right wall (x = W), the floor (y = 0)
//! and the piston's face (y = Y), each touched by the mirror law (docs/model.md §5), their
//! contacts of a force pass and the contacts' virial.

use serde::{Deserialize, Serialize};

/// The planes of the box, in the order the force pass takes them.
pub const WALLS: usize = 4;
/// Their names, for messages.
pub const WALL_NAMES: [&str; WALLS] = ["left wall", "right wall", "bottom wall", "piston"];
/// Their inward unit normals.
pub const INWARD: [[f64; 2]; WALLS] = [[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]];
/// Index of the piston among the planes.
pub const PISTON: usize = 3;

/// Distances of the centre `(x, y)` from the left, right, bottom and piston planes, in a box of
/// `width` whose piston's face is at `piston_y`.
#[inline(always)]
pub fn wall_distances(x: f64, y: f64, width: f64, piston_y: f64) -> [f64; WALLS] {
    [x, width - x, y, piston_y - y]
}

/// One element–plane contact of a force pass: the element, the plane, the centre's distance
/// from it and the plane's force on the element (N).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlaneContact {
    /// The element.
    pub element: u32,
    /// The plane, an index of [`WALL_NAMES`].
    pub wall: u8,
    /// The centre's distance from the plane (m).
    pub distance: f64,
    /// The plane's force on the element.
    pub force: [f64; 2],
}

impl PlaneContact {
    /// `d_w N`: from the contact point on the plane to the centre.
    pub fn branch(&self) -> [f64; 2] {
        let [x, y] = INWARD[self.wall as usize];
        [x * self.distance, y * self.distance]
    }
}

/// `Σ d_w N ⊗ f` of the element–plane contacts of one force pass, `d_w` an element's distance
/// from a plane, `N` the plane's inward normal and `f` the plane's force on the element:
/// `[xx, xy, yx, yy]` (N·m), for the Love–Weber stress ([`super::micro`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Virial(pub [f64; 4]);

impl Virial {
    /// The sum over `contacts`, in their order.
    pub fn of_planes(contacts: &[PlaneContact]) -> Self {
        let mut virial = Virial::default();
        for contact in contacts {
            virial.add(contact.branch(), contact.force);
        }
        virial
    }

    /// Adds `branch ⊗ force`.
    #[inline(always)]
    pub fn add(&mut self, branch: [f64; 2], force: [f64; 2]) {
        let [xx, xy, yx, yy] = &mut self.0;
        *xx += branch[0] * force[0];
        *xy += branch[0] * force[1];
        *yx += branch[1] * force[0];
        *yy += branch[1] * force[1];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_virial_is_the_outer_product() {
        let mut virial = Virial::default();
        virial.add([1.0, 2.0], [3.0, 5.0]);
        assert_eq!(virial.0, [3.0, 5.0, 6.0, 10.0]);
        // The piston pressing an element down at 0.01 m: σ_yy's share F·d.
        let piston = PlaneContact {
            element: 0,
            wall: PISTON as u8,
            distance: 0.01,
            force: [0.0, -100.0],
        };
        assert_eq!(Virial::of_planes(&[piston]).0, [0.0, 0.0, 0.0, 1.0]);
    }
}
