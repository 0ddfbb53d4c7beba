//! Random dense packing by rolling deposition, in the manner of Visscher & Bolsterli (1972).
//!
//! Discs of radius r are dropped one by one at a uniform random x in [r, W − r] and move under a
//! fictitious gravity without inertia: a falling disc stops at the first disc (or the floor) it
//! meets; a disc resting on one support rolls around it, downhill, until it meets a second
//! support that holds it (the supports straddle it, so that the upward direction lies in the cone
//! of the two contact normals), a side wall, or the support's equator, from where it falls again.
//! The result is a random packing with area fraction near 0.82 in which every disc touches its
//! supports exactly (d = 2r up to round-off). A drop that ends in a configuration this simple
//! rule cannot settle (a support above the disc) is discarded and redrawn.
//!
//! Discs of several radii (`packing.radius_distribution`) deposit by the same rule, each with
//! its own radius: a disc of radius r touches disc k at `d = r + r_k`, rolls on an arc of radius
//! `r + r_pivot` and meets the walls at `r` from them. A redrawn drop keeps its radius.

use super::{Grid, Rng01};

/// Largest number of events (falls and rolls) one drop may take before it is redrawn.
const MAX_EVENTS: usize = 10_000;
/// Relative distance within which two discs count as touching.
const TOUCHING: f64 = 1e-9;
/// Largest number of redraws in a row before the generator gives up.
const MAX_REDRAWS: usize = 1_000;

/// Where a drop is: falling freely from a height, or rolling on a support.
enum Motion {
    Falling {
        x: f64,
        from_y: f64,
        skip: Option<usize>,
    },
    Rolling {
        pivot: usize,
        at: [f64; 2],
    },
}

/// Deposits discs of radii `radii`, in their order, in a box of width `width`; `Err` with a
/// reason if it cannot.
pub fn deposit(width: f64, radii: &[f64], rng: &mut impl Rng01) -> Result<Vec<[f64; 2]>, String> {
    let largest = radii.iter().copied().fold(0.0, f64::max);
    let mut grid = Grid::new(width, 2.0 * largest);
    let mut centres: Vec<[f64; 2]> = Vec::with_capacity(radii.len());
    let mut redraws = 0;
    while centres.len() < radii.len() {
        let radius = radii[centres.len()];
        let x = radius + rng.uniform() * (width - 2.0 * radius);
        let drop = Drop {
            radius,
            largest,
            radii: &radii[..centres.len()],
        };
        match settle(x, &centres, &grid, width, drop, rng) {
            Some(c) => {
                grid.insert(centres.len(), c);
                centres.push(c);
                redraws = 0;
            }
            None => {
                redraws += 1;
                if redraws > MAX_REDRAWS {
                    return Err(format!(
                        "rolling deposition could not settle element {} after {MAX_REDRAWS} drops",
                        centres.len()
                    ));
                }
            }
        }
    }
    Ok(centres)
}

/// A disc being dropped: its radius, the largest of all, and the radii of those down already.
#[derive(Clone, Copy)]
struct Drop<'a> {
    radius: f64,
    largest: f64,
    radii: &'a [f64],
}

impl Drop<'_> {
    /// The distance at which the disc touches disc k.
    fn contact(&self, k: usize) -> f64 {
        self.radius + self.radii[k]
    }
}

fn settle(
    x: f64,
    centres: &[[f64; 2]],
    grid: &Grid,
    width: f64,
    drop: Drop,
    rng: &mut impl Rng01,
) -> Option<[f64; 2]> {
    let radius = drop.radius;
    let mut motion = Motion::Falling {
        x,
        from_y: f64::INFINITY,
        skip: None,
    };
    for _ in 0..MAX_EVENTS {
        motion = match motion {
            Motion::Falling { x, from_y, skip } => {
                // The highest disc below whose top the falling disc first meets.
                let mut best: Option<(usize, f64)> = None;
                for k in grid.near_column(x, radius + drop.largest) {
                    let [xk, yk] = centres[k];
                    let dx = x - xk;
                    let contact = drop.contact(k);
                    if Some(k) == skip || dx.abs() >= contact {
                        continue;
                    }
                    let y = yk + (contact * contact - dx * dx).sqrt();
                    // A disc the drop touches as it starts falling (it rolled off a pivot's
                    // equator onto it) may lie a rounding error above the start: it is met at
                    // once, not fallen through.
                    if y <= from_y + TOUCHING * contact && best.is_none_or(|(_, b)| y > b) {
                        best = Some((k, y));
                    }
                }
                match best {
                    Some((pivot, y)) if y > radius => Motion::Rolling { pivot, at: [x, y] },
                    _ => return Some([x, radius]),
                }
            }
            Motion::Rolling { pivot, at } => {
                let [px, py] = centres[pivot];
                let arc = drop.contact(pivot);
                let side = if at[0] > px {
                    1.0
                } else if at[0] < px {
                    -1.0
                } else if rng.uniform() < 0.5 {
                    1.0
                } else {
                    -1.0
                };
                // Angle from the vertical through the pivot, increasing downhill.
                let angle_of = |c: [f64; 2]| (side * (c[0] - px)).atan2(c[1] - py);
                let start = angle_of(at);
                let on_arc = |angle: f64| [px + side * arc * angle.sin(), py + arc * angle.cos()];
                let mut first: Option<(f64, Option<usize>)> = None;
                let mut consider = |angle: f64, what: Option<usize>| {
                    if angle <= std::f64::consts::FRAC_PI_2 && first.is_none_or(|(a, _)| angle < a)
                    {
                        first = Some((angle, what));
                    }
                };
                // Direction of motion along the arc at the start.
                let heading = [side * start.cos(), -start.sin()];
                let wall_x = if side > 0.0 { width - radius } else { radius };
                let reach = side * (wall_x - px) / arc;
                if (0.0..=1.0).contains(&reach) {
                    // A disc that starts at the wall (dropped at x = W − r, or handed on there by
                    // a roll) may find the wall's angle a rounding error behind its own: it
                    // meets the wall at once, instead of rolling on through it.
                    consider(reach.asin().max(start), None);
                }
                // A disc larger than its pivot meets the floor before the pivot's equator, where
                // its centre comes down to its own radius (a plane, as a wall is). Discs of one
                // radius meet it only at the equator of a pivot on the floor, below.
                let floor = (radius - py) / arc;
                if radius != drop.radii[pivot] && (0.0..=1.0).contains(&floor) {
                    consider(floor.acos().max(start), None);
                }
                for k in grid.near(px, py, arc + radius + drop.largest) {
                    if k == pivot {
                        continue;
                    }
                    let [kx, ky] = centres[k];
                    let contact = drop.contact(k);
                    let away = [at[0] - kx, at[1] - ky];
                    if away[0].hypot(away[1]) <= contact * (1.0 + TOUCHING) {
                        // Touching already: an event now if the roll presses into it.
                        if away[0] * heading[0] + away[1] * heading[1] < 0.0 {
                            consider(start, Some(k));
                        }
                        continue;
                    }
                    for point in circle_intersections([px, py], arc, centres[k], contact) {
                        let angle = angle_of(point);
                        if angle > start {
                            consider(angle, Some(k));
                        }
                    }
                }
                match first {
                    None if radius == drop.radii[pivot] && py - radius <= 1e-12 * radius => {
                        return Some(on_arc(std::f64::consts::FRAC_PI_2));
                    }
                    None => {
                        let [x, y] = on_arc(std::f64::consts::FRAC_PI_2);
                        Motion::Falling {
                            x,
                            from_y: y,
                            skip: Some(pivot),
                        }
                    }
                    Some((angle, None)) => return Some(on_arc(angle)),
                    Some((angle, Some(k))) => {
                        let c = on_arc(angle);
                        if holds(c, centres[pivot], centres[k]) {
                            return Some(c);
                        }
                        if centres[k][1] < c[1] {
                            Motion::Rolling { pivot: k, at: c }
                        } else {
                            return None;
                        }
                    }
                }
            }
        };
    }
    None
}

/// Whether supports at `a` and `b` hold a disc at `c` against gravity: the upward direction is
/// a non-negative combination of the two contact normals.
fn holds(c: [f64; 2], a: [f64; 2], b: [f64; 2]) -> bool {
    let (na, nb) = ([c[0] - a[0], c[1] - a[1]], [c[0] - b[0], c[1] - b[1]]);
    if na[0] * nb[0] >= 0.0 {
        return false;
    }
    // Weights that cancel the horizontal parts: |nb_x|·na + |na_x|·nb.
    nb[0].abs() * na[1] + na[0].abs() * nb[1] > 0.0
}

/// The points at distance `da` from `a` and `db` from `b`.
fn circle_intersections(a: [f64; 2], da: f64, b: [f64; 2], db: f64) -> Vec<[f64; 2]> {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let distance = dx.hypot(dy);
    if distance == 0.0 || distance >= da + db || distance <= (da - db).abs() {
        return Vec::new();
    }
    let (ux, uy) = (-dy / distance, dx / distance);
    if da == db {
        // Equal distances: the midpoint, as the discs of one radius always had it.
        let half = 0.5 * distance;
        let h = (da * da - half * half).sqrt();
        let (mx, my) = (a[0] + 0.5 * dx, a[1] + 0.5 * dy);
        return vec![[mx + h * ux, my + h * uy], [mx - h * ux, my - h * uy]];
    }
    // The foot on the line a–b, `along` from a, and the height above it.
    let along = (da * da - db * db + distance * distance) / (2.0 * distance);
    let h = (da * da - along * along).max(0.0).sqrt();
    let (mx, my) = (a[0] + along * dx / distance, a[1] + along * dy / distance);
    vec![[mx + h * ux, my + h * uy], [mx - h * ux, my - h * uy]]
}
