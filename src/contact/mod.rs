//! Contact laws, engine-free and in f64.
//!
//! Geometry (eq. 1): for elements i and j of radius `r` at distance `d`, the unit normal is
//! `n = (x_i − x_j)/d` (from j to i), the tangent `t = (−n_y, n_x)`, and the paper's approach is the
//! half overlap `δ = r − d/2`. The force on i is `F_n·n + F_s·t`, on j its opposite.
//!
//! * [`law`]: the extension point, a normal law as one type implementing
//!   [`law::NormalLaw`] (docs/design.md §10, "Adding a law");
//! * [`laws`]: the laws dem2d ships, the paper's and three peers', and the scene's choice of one;
//! * [`tangential`]: the incremental spring with Coulomb cap, eqs. (7)–(9), for every law;
//! * [`wall`]: an element against a wall or the piston, through the law's mirror law (eq. 10's box);
//! * [`pair`]: one pair evaluated end to end;
//! * [`model`]: the [`model::ContactModel`] the engines call, a law and its springs compiled
//!   once per combination of the features a scene turns on.

pub mod law;
pub mod laws;
pub mod model;
pub mod pair;
pub mod tangential;
pub mod wall;

pub use laws::danylenko_mykulyak::HertzConstant;
