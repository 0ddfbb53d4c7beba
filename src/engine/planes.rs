//! The planes of the box: the left wall (x = 0), the right wall (x = W), the floor (y = 0)
//! and the piston's face (y = Y), each touched by the mirror law (docs/model.md §5).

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
