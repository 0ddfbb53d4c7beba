//! The elastic energy the pairs, the planes and the springs store: the `E_p` of the ledger.

use super::super::core::Core;
use super::wall_distances;
use crate::contact::model::ContactModel;

/// [`super::stored_energy`] under `model`.
pub(crate) fn stored_energy_of<M: ContactModel>(model: &M, core: &Core) -> (f64, (usize, usize)) {
    let (mut potential, mut contacts) = (0.0, (0, 0));
    for p in core.pairs.pairs() {
        potential += model.pair_energy(p.approach, &p.state);
        let (pressing, plastic) = p.contact();
        contacts = (contacts.0 + pressing, contacts.1 + plastic);
    }
    // A plane stores energy only where an element presses on it or a spring holds it, a few
    // hundred of the 4n element–plane pairs: the others, whose energy is exactly +0, are
    // not added, which leaves the sum as it was and spares a chain of 4n additions.
    if let Some(b) = &core.boundaries {
        let radius = model.radius();
        for k in 0..core.elements.len() {
            let distances = wall_distances(core, b.width, k);
            for (wall, distance) in distances.iter().enumerate() {
                if *distance < radius {
                    potential += model.wall_energy(radius - distance);
                }
                if M::WALL_FRICTION && core.wall_shear[k][wall] != 0.0 {
                    potential += model.spring_energy(core.wall_shear[k][wall]);
                }
            }
        }
    }
    (potential, contacts)
}
