//! Random loose packing by random sequential addition: centres drawn uniformly in
//! [r, W − r] × [r, H − r] with `H = N·πr²/(φ·W)`, a draw that overlaps an earlier disc rejected.
//! The area fraction φ of this process jams near 0.547, so fractions up to 0.5 are allowed.

use super::{Grid, Rng01};

/// Largest number of rejected draws per element before the generator gives up.
const MAX_REJECTIONS: usize = 100_000;

/// Places `count` discs at area fraction `fraction` in a box of width `width`.
pub fn loose(
    count: usize,
    width: f64,
    radius: f64,
    fraction: f64,
    rng: &mut impl Rng01,
) -> Result<Vec<[f64; 2]>, String> {
    let height = count as f64 * std::f64::consts::PI * radius * radius / (fraction * width);
    if height < 2.0 * radius {
        return Err(format!(
            "{count} elements at fraction {fraction} make a layer thinner than one diameter"
        ));
    }
    let diameter = 2.0 * radius;
    let mut grid = Grid::new(width, diameter);
    let mut centres: Vec<[f64; 2]> = Vec::with_capacity(count);
    while centres.len() < count {
        let mut placed = false;
        for _ in 0..MAX_REJECTIONS {
            let c = [
                radius + rng.uniform() * (width - diameter),
                radius + rng.uniform() * (height - diameter),
            ];
            let free = grid.near(c[0], c[1], diameter).all(|k| {
                let [x, y] = centres[k];
                (x - c[0]).hypot(y - c[1]) >= diameter
            });
            if free {
                grid.insert(centres.len(), c);
                centres.push(c);
                placed = true;
                break;
            }
        }
        if !placed {
            return Err(format!(
                "random sequential addition found no room for element {} of {count} at fraction \
                 {fraction}",
                centres.len() + 1
            ));
        }
    }
    Ok(centres)
}
