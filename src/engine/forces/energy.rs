//! The elastic energy the pairs, the planes and the springs store: the `E_p` of the ledger.

use super::super::medium::Medium;
use crate::contact::model::ContactModel;

/// Elastic energy stored in every pair, wall contact and spring of `medium` under `model` (J),
/// the `E_p` of the ledger, and the pairs pressing now with those of them on the plastic branch:
/// one pass over the pairs for both, which a recorded row reads together (the list is a few MB).
pub(crate) fn stored_energy<M: ContactModel>(model: &M, medium: &Medium) -> (f64, (usize, usize)) {
    let (mut potential, mut contacts) = (0.0, (0, 0));
    let e = &medium.elements;
    for p in medium.pairs.pairs() {
        let bodies = if M::POLY {
            e.body(p.i as usize)
                .zip(e.body(p.j as usize))
                .map(|(i, j)| [i, j])
        } else {
            None
        };
        potential += model.pair_energy(p.approach, &p.state, bodies);
        let (pressing, plastic) = p.contact();
        contacts = (contacts.0 + pressing, contacts.1 + plastic);
    }
    // A plane stores energy only where an element presses on it or a spring holds it, a few
    // hundred of the 4n element–plane pairs: the others, whose energy is exactly +0, are
    // not added, which leaves the sum as it was and spares a chain of 4n additions.
    if let Some(b) = &medium.boundaries {
        for k in 0..medium.elements.len() {
            let body = if M::POLY { e.body(k) } else { None };
            let radius = model.radius_of(body);
            let distances = medium.wall_distances(b.width, k);
            for (wall, distance) in distances.iter().enumerate() {
                if *distance < radius {
                    potential += model.wall_energy(radius - distance, body);
                }
                if M::WALL_FRICTION && medium.wall_shear[k][wall] != 0.0 {
                    potential += model.spring_energy(medium.wall_shear[k][wall]);
                }
            }
        }
    }
    (potential, contacts)
}
