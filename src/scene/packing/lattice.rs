//! Jittered hexagonal lattice: rows of spacing `a = 2r(1 + j)` (j = `packing.jitter`), every
//! other row shifted by a/2, rows `a·√3/2` apart, filled from the bottom; each centre then moved
//! by a uniform random offset in a disc of radius j·r. Neighbours start at least `a − 2jr = 2r`
//! apart, so no two elements overlap.

use super::Rng01;

/// Places `count` discs on a jittered hexagonal lattice in a box of width `width`.
pub fn lattice(
    count: usize,
    width: f64,
    radius: f64,
    jitter: f64,
    rng: &mut impl Rng01,
) -> Result<Vec<[f64; 2]>, String> {
    let spacing = 2.0 * radius * (1.0 + jitter);
    let jitter_radius = jitter * radius;
    // The jitter must not push a centre outside [r, W − r].
    let usable = width - 2.0 * radius - 2.0 * jitter_radius;
    if usable < 0.0 {
        return Err(format!(
            "the box is narrower than one jittered element ({width} m)"
        ));
    }
    let per_row = (usable / spacing) as usize + 1;
    let mut centres = Vec::with_capacity(count);
    let mut row = 0usize;
    while centres.len() < count {
        let shift = if row % 2 == 1 { 0.5 * spacing } else { 0.0 };
        let fits = if shift > 0.0 && (per_row - 1) as f64 * spacing + shift > usable {
            per_row - 1
        } else {
            per_row
        };
        if fits == 0 {
            return Err("the box is too narrow for a shifted lattice row".into());
        }
        let y = radius + jitter_radius + row as f64 * spacing * 3f64.sqrt() / 2.0;
        for column in 0..fits {
            if centres.len() == count {
                break;
            }
            let x = radius + jitter_radius + shift + column as f64 * spacing;
            let (angle, reach) = (
                std::f64::consts::TAU * rng.uniform(),
                jitter_radius * rng.uniform().sqrt(),
            );
            centres.push([x + reach * angle.cos(), y + reach * angle.sin()]);
        }
        row += 1;
    }
    Ok(centres)
}
