//! The massif's micromechanics at an instant (docs/model.md §14): the coordination number,
//! the Love–Weber stress and the contact fabric, read off the pairs' last forces, the
//! element–plane contacts' virial booked by the force pass, and the positions.
//!
//! * **Stress** (compression positive, Pa): `σ = (1/V) Σ_p Σ_c (x_p − x_c) ⊗ f_c`, over every
//!   element p and each of its contacts c, `f_c` the force on p. A pair (i, j) gives
//!   `(x_i − x_j) ⊗ f_i`, `f_i = F_n n + F_s t` with `n = (x_i − x_j)/d`, `t = (−n_y, n_x)`;
//!   a plane gives `d_w N ⊗ f`, `d_w` the centre's distance from it and `N` its inward normal
//!   ([`super::planes::PlaneContact`], listed by the wall pass). `V = W·Y·2r`: the box's width, the piston's height
//!   and the thickness convention of the pressure, `P = F/(W·2r)`. At rest the sum of the
//!   planes' terms makes `σ_yy` the piston's pressure exactly (the internal forces cancel);
//!   moving, it is the static part of the stress, without the `Σ m v ⊗ v` term.
//!   `σ_xy` is the symmetric part.
//! * **Per element** (for the dumps): `σ_p = (1/V_p) Σ_c (x_p − x_c) ⊗ f_c` over p's own
//!   contacts, `V_p = π r²·2r` (the disc's area in the thickness convention), a pair's contact
//!   point taken halfway between the centres: each of i and j gets `½ (x_i − x_j) ⊗ f_i`, a
//!   plane its whole `d_w N ⊗ f`. So `Σ_p V_p σ_p = V σ`: the massif's stress is the elements'
//!   summed, exactly.
//! * **Coordination**: an element is a rattler when it has fewer than two contacts (pairs
//!   pressing, `F_n > 0`, and planes it overlaps), counting only contacts with elements that
//!   are not rattlers themselves (pruned until none is left); `z = 2 C/N` over the `N` others
//!   and the `C` pressing pairs between them (the planes' contacts decide who rattles, not
//!   `z`).
//! * **Fabric**: `φ = (1/C) Σ_c n ⊗ n` over every pressing pair, trace 1; zero with no pair
//!   pressing.

use serde::{Deserialize, Serialize};

use super::medium::Medium;
use super::planes::{wall_distances, Virial};

/// The stress tensor's three components in 2D, `[xx, yy, xy]`.
pub type Symmetric = [f64; 3];

/// The micromechanics of a row.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Micromechanics {
    /// Mean contacts per element that is not a rattler, `z`.
    pub coordination: f64,
    /// Elements with fewer than two contacts, pruned.
    pub rattlers: usize,
    /// Love–Weber stress `[σ_xx, σ_yy, σ_xy]` (Pa, compression positive).
    pub stress: Symmetric,
    /// Contact fabric `[φ_xx, φ_yy, φ_xy]`.
    pub fabric: Symmetric,
}

/// A pair pressing: its elements, `x_i − x_j`, `n` and `(F_n, F_s)`.
struct Pressing {
    i: usize,
    j: usize,
    offset: [f64; 2],
    normal: [f64; 2],
    forces: (f64, f64),
}

/// The micromechanics of `medium`, its elements of `radius`; `None` without a box.
pub(super) fn micromechanics(medium: &Medium, radius: f64) -> Option<Micromechanics> {
    let width = medium.boundaries.as_ref()?.width;
    let e = &medium.elements;
    let n = e.x.len();
    let pressing: Vec<Pressing> = medium
        .pairs
        .pairs()
        .iter()
        .filter(|p| p.state.touching)
        .filter_map(|p| {
            let (i, j) = (p.i as usize, p.j as usize);
            let offset = [e.x[i] - e.x[j], e.y[i] - e.y[j]];
            let distance = (offset[0] * offset[0] + offset[1] * offset[1]).sqrt();
            (distance > 0.0).then_some(Pressing {
                i,
                j,
                offset,
                normal: [offset[0] / distance, offset[1] / distance],
                forces: (p.normal_force, p.state.shear_force),
            })
        })
        .collect();
    let mut sum = Virial::of_planes(&medium.plane_contacts);
    let mut fabric = [0.0; 3];
    for contact in &pressing {
        let normal = contact.normal;
        let tangent = [-normal[1], normal[0]];
        let (f_n, f_s) = contact.forces;
        let force = [
            normal[0] * f_n + tangent[0] * f_s,
            normal[1] * f_n + tangent[1] * f_s,
        ];
        sum.add(contact.offset, force);
        fabric[0] += normal[0] * normal[0];
        fabric[1] += normal[1] * normal[1];
        fabric[2] += normal[0] * normal[1];
    }
    if !pressing.is_empty() {
        let count = pressing.len() as f64;
        fabric = fabric.map(|f| f / count);
    }
    let volume = width * medium.piston.y * 2.0 * radius;
    let [xx, xy, yx, yy] = sum.0;
    let stress = [xx / volume, yy / volume, 0.5 * (xy + yx) / volume];
    let walls: Vec<u32> = (0..n)
        .map(|k| {
            let distances = wall_distances(e.x[k], e.y[k], width, medium.piston.y);
            let radius = e.body(k).map_or(radius, |body| body.radius);
            distances.iter().filter(|&&d| d < radius).count() as u32
        })
        .collect();
    let pairs: Vec<(usize, usize)> = pressing.iter().map(|c| (c.i, c.j)).collect();
    let (coordination, rattlers) = coordination(n, &pairs, &walls);
    Some(Micromechanics {
        coordination,
        rattlers,
        stress,
        fabric,
    })
}

/// Every element's own stress `[σ_xx, σ_yy, σ_xy]` (Pa, compression positive) over
/// `V_p = 2π r³`: half of each pressing pair's `(x_i − x_j) ⊗ f_i` to each of its elements, and
/// each plane contact's `d_w N ⊗ f` to its element. Between unequal elements each takes the
/// part of the branch from its centre to the contact point, `(r_k − δ)/d` of it, over its own
/// `π r_k²·2r`, its area over the medium's thickness (`r` the law's radius).
pub(super) fn element_stresses(medium: &Medium, radius: f64) -> Vec<Symmetric> {
    let e = &medium.elements;
    let mut virials = vec![Virial::default(); e.x.len()];
    for p in medium.pairs.pairs().iter().filter(|p| p.state.touching) {
        let (i, j) = (p.i as usize, p.j as usize);
        let offset = [e.x[i] - e.x[j], e.y[i] - e.y[j]];
        let distance = (offset[0] * offset[0] + offset[1] * offset[1]).sqrt();
        if distance == 0.0 {
            continue;
        }
        let normal = [offset[0] / distance, offset[1] / distance];
        let (f_n, f_s) = (p.normal_force, p.state.shear_force);
        let force = [
            normal[0] * f_n - normal[1] * f_s,
            normal[1] * f_n + normal[0] * f_s,
        ];
        match (e.body(i), e.body(j)) {
            (Some(body_i), Some(body_j)) => {
                let approach = p.approach;
                let share_i = (body_i.radius - approach) / distance;
                let share_j = (body_j.radius - approach) / distance;
                virials[i].add([share_i * offset[0], share_i * offset[1]], force);
                virials[j].add([share_j * offset[0], share_j * offset[1]], force);
            }
            _ => {
                let half = [0.5 * offset[0], 0.5 * offset[1]];
                virials[i].add(half, force);
                virials[j].add(half, force);
            }
        }
    }
    for contact in &medium.plane_contacts {
        virials[contact.element as usize].add(contact.branch(), contact.force);
    }
    let volume = 2.0 * std::f64::consts::PI * radius.powi(3);
    virials
        .iter()
        .enumerate()
        .map(|(k, v)| {
            // A disc's own area over the medium's thickness 2r (of `radius`, the law's).
            let volume = e.body(k).map_or(volume, |body| {
                std::f64::consts::PI * body.radius * body.radius * 2.0 * radius
            });
            let [xx, xy, yx, yy] = v.0;
            [xx / volume, yy / volume, 0.5 * (xy + yx) / volume]
        })
        .collect()
}

/// `z` and the rattlers of `n` elements with the pressing pairs `pressing` and `walls[k]`
/// plane contacts each: elements with fewer than two contacts are pruned, and their pairs with
/// them, until every element left has two.
fn coordination(n: usize, pressing: &[(usize, usize)], walls: &[u32]) -> (f64, usize) {
    // Each element's neighbours, in one array (offsets by element).
    let mut contacts: Vec<u32> = walls.to_vec();
    for &(i, j) in pressing {
        contacts[i] += 1;
        contacts[j] += 1;
    }
    let mut start = vec![0usize; n + 1];
    for k in 0..n {
        start[k + 1] = start[k] + (contacts[k] - walls[k]) as usize;
    }
    let mut filled = start.clone();
    let mut neighbours = vec![0usize; start[n]];
    for &(i, j) in pressing {
        neighbours[filled[i]] = j;
        filled[i] += 1;
        neighbours[filled[j]] = i;
        filled[j] += 1;
    }
    let mut rattler: Vec<bool> = contacts.iter().map(|&c| c < 2).collect();
    let mut pruned: Vec<usize> = (0..n).filter(|&k| rattler[k]).collect();
    while let Some(k) = pruned.pop() {
        for &m in &neighbours[start[k]..start[k + 1]] {
            contacts[m] -= 1;
            if !rattler[m] && contacts[m] < 2 {
                rattler[m] = true;
                pruned.push(m);
            }
        }
    }
    let rattlers = rattler.iter().filter(|&&r| r).count();
    let held = pressing
        .iter()
        .filter(|&&(i, j)| !rattler[i] && !rattler[j])
        .count();
    let z = match n - rattlers {
        0 => 0.0,
        others => 2.0 * held as f64 / others as f64,
    };
    (z, rattlers)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_chain_of_rattlers_is_pruned_to_its_core() {
        // A triangle 0-1-2 (each two contacts) with a tail 2-3-4: 4 has one contact, and once
        // it goes, 3 has one. The triangle stays: z = 2·3/3.
        let pressing = [(0, 1), (1, 2), (0, 2), (2, 3), (3, 4)];
        let (z, rattlers) = coordination(5, &pressing, &[0; 5]);
        assert_eq!((z, rattlers), (2.0, 2));
        // A wall holds the tail's end: nothing rattles; z counts the pairs only.
        let (z, rattlers) = coordination(5, &pressing, &[0, 0, 0, 0, 1]);
        assert_eq!((z, rattlers), (2.0 * 5.0 / 5.0, 0));
    }
}
