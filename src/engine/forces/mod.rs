//! The force pass both engines run, and the stored energy it implies.
//!
//! Every candidate pair is evaluated in (i, j) order, then every element–plane contact in
//! (element, plane) order, so that two engines given the same candidates sum the same forces in
//! the same order. With `run.threads` above 1 the pairs are evaluated on several threads and
//! their forces summed per element in the same order ([`super::parallel`]): the same bits. The
//! pass is compiled once per variant of the contact model ([`crate::contact::model`], held by
//! [`super::law::Law`]): a scene without friction or plasticity runs a pass without them. The
//! pass reads and writes a [`Medium`]; the planes are [`super::planes`].
//!
//! * [`blocks`]: the pair pass, block by block, on one thread or several, and what a block books;
//! * [`packed`]: the packed runs of a law that is a function of the approach alone;
//! * [`walls`]: the element–plane contacts;
//! * [`energy`]: the stored energy of the pairs and the planes.

mod blocks;
mod energy;
mod packed;
mod walls;

use std::time::Instant;

use super::fault::Fault;
use super::medium::Medium;
use super::phases::lap;
use crate::contact::model::ContactModel;

use self::blocks::{limits, parallel_pairs, serial_pairs};
pub(crate) use self::energy::stored_energy;
use self::walls::wall_pass;

/// Forces and torques at the current positions under `model`: every candidate pair, then the
/// listed element–plane pairs `walls` (sorted). `dt` is the step just taken (`None` for the
/// initial evaluation).
pub(crate) fn force_pass<M: ContactModel>(
    model: &M,
    medium: &mut Medium,
    dt: Option<f64>,
    walls: &[(u32, u8)],
) -> Result<(), Fault> {
    let mut clock = Instant::now();
    let mut listed = medium.pairs.take_listed();
    let parallel = medium.parallel.take();
    let outcome = match parallel {
        Some(mut parallel) if parallel.worth(listed.pairs.len()) => {
            let outcome = parallel_pairs(medium, model, &mut parallel, &mut listed, dt);
            medium.parallel = Some(parallel);
            outcome
        }
        other => {
            medium.parallel = other;
            serial_pairs(medium, model, &mut listed, dt)
        }
    };
    medium.pairs.put_back(listed);
    lap(&mut medium.phases.pairs, &mut clock);
    outcome?;
    let Some(width) = medium.boundaries.as_ref().map(|b| b.width) else {
        return Ok(());
    };
    medium.piston.reaction = 0.0;
    medium.plane_contacts.clear();
    let outcome = wall_pass(
        medium,
        model,
        width,
        walls,
        dt,
        limits(medium, model.radius()).safe_approach,
    );
    lap(&mut medium.phases.walls, &mut clock);
    outcome
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector2;

    use super::packed::RUN;
    use crate::cells::close_pairs;
    use crate::contact::laws::danylenko_mykulyak::evaluate;
    use crate::contact::laws::danylenko_mykulyak::tests::paper_law;
    use crate::contact::laws::Builtin;
    use crate::contact::pair::Element;
    use crate::contact::pair::PairState;
    use crate::contact::tangential::Tangential;
    use crate::engine::{Core, Inertia, Law, Placement, Settings};

    /// Hertz's law alone over runs of pairs found at once gives, pair by pair, what [`evaluate`]
    /// gives one pair at a time: the same states and forces to the bit, with events (first
    /// touches) in the middle of runs and more pairs than several runs hold.
    #[test]
    fn hertz_runs_agree_with_the_pair_by_pair_law() {
        let paper = paper_law(f64::INFINITY);
        let springs = Tangential {
            shear_stiffness: 2.7e6,
            friction: 0.0,
            wall_friction: 0.0,
        };
        let law = Law::builtin(
            Builtin::DanylenkoMykulyak(paper),
            paper.radius,
            springs,
            None,
        );
        let r = paper.radius;
        let mut seed = 7u64;
        let mut jitter = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.02 * r
        };
        let placements: Vec<Placement> = (0..600)
            .map(|k| Placement {
                position: [
                    (k % 30) as f64 * 1.99 * r + jitter(),
                    (k / 30) as f64 * 1.99 * r + jitter(),
                ],
                velocity: [jitter(), jitter()],
                spin: 0.0,
            })
            .collect();
        let settings = Settings {
            dt: 1e-7,
            margin: 0.2 * r,
            max_approach_over_r: 0.5,
            loaded_force: 1e-3,
            threads: 1,
            local_damping: 0.0,
        };
        let inertia = Inertia {
            mass: 1.0,
            moment: 1.0,
        };
        let mut core = Core::new(law, inertia, settings, &placements, None);
        let e = core.elements();
        let candidates = close_pairs(&e.x, &e.y, core.pair_cutoff());
        assert!(candidates.len() > 20 * RUN);
        core.relist(&candidates);
        core.compute_forces(Some(1e-7), &[]).unwrap();

        let e = core.elements();
        let element = |k: usize| Element {
            position: Vector2::new(e.x[k], e.y[k]),
            velocity: Vector2::new(e.vx[k], e.vy[k]),
            angle: e.angle[k],
            spin: e.spin[k],
        };
        let (mut fx, mut fy) = (vec![0.0; e.len()], vec![0.0; e.len()]);
        let mut touching = 0;
        for (&(i, j), pair) in candidates.iter().zip(core.pairs()) {
            let (i, j) = (i as usize, j as usize);
            let mut state = PairState::default();
            let (ei, ej) = (element(i), element(j));
            let out = evaluate(
                &paper,
                &springs,
                &ei,
                &ej,
                Some(1e-7),
                &mut state,
                &mut None,
            )
            .unwrap();
            assert_eq!(pair.state, state);
            assert_eq!(pair.approach.to_bits(), out.approach.to_bits());
            assert_eq!(pair.normal_force.to_bits(), out.normal_force.to_bits());
            assert_eq!(pair.branch, out.branch);
            fx[i] += out.force_on_i.x;
            fy[i] += out.force_on_i.y;
            fx[j] -= out.force_on_i.x;
            fy[j] -= out.force_on_i.y;
            touching += usize::from(state.touching);
        }
        assert!(touching > 100 && touching < candidates.len() - 100);
        assert_eq!(core.pair_counts().0, touching);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&e.fx), bits(&fx));
        assert_eq!(bits(&e.fy), bits(&fy));
    }
}
