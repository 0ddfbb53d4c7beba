//! The force pass both engines run, and the stored energy it implies.
//!
//! Every candidate pair is evaluated in (i, j) order, then every element–plane contact in
//! (element, plane) order, so that two engines given the same candidates sum the same forces in
//! the same order. The pass is compiled once per variant of the contact model
//! ([`crate::contact::model`]): a scene without friction or plasticity runs a pass without them.
//! The planes are the left wall (x = 0), the right wall (x = W), the floor (y = 0) and the
//! piston's face, each touched by the mirror law (docs/model.md §5).

use std::time::Instant;

use nalgebra::Vector2;

use super::core::Core;
use super::phases::lap;
use super::Fault;
use crate::contact::model::{with_model, ContactModel, WithModel};
use crate::contact::normal::Branch;
use crate::contact::pair::Element;
use crate::contact::wall::WallSlip;

/// The planes of the box, in the order the force pass takes them.
pub const WALLS: usize = 4;
/// Their names, for messages.
pub const WALL_NAMES: [&str; WALLS] = ["left wall", "right wall", "bottom wall", "piston"];
/// Their inward unit normals.
const INWARD: [[f64; 2]; WALLS] = [[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]];
/// Index of the piston among the planes.
pub const PISTON: usize = 3;

/// Forces and torques at the current positions: every candidate pair, then the listed
/// element–plane pairs `walls` (sorted). `dt` is the step just taken (`None` for the initial
/// evaluation).
pub(crate) fn compute_forces(
    core: &mut Core,
    dt: Option<f64>,
    walls: &[(u32, u8)],
) -> Result<(), Fault> {
    let law = core.law;
    with_model(&law, ForcePass { core, dt, walls })
}

/// Elastic energy stored in every pair, wall contact and spring (J), the `E_p` of the ledger.
pub(crate) fn stored_energy(core: &Core) -> f64 {
    let law = core.law;
    with_model(&law, StoredEnergy { core })
}

/// Distances of element k from the left, right, bottom and piston planes.
pub(crate) fn wall_distances(core: &Core, width: f64, k: usize) -> [f64; WALLS] {
    let e = &core.elements;
    [e.x[k], width - e.x[k], e.y[k], core.piston.y - e.y[k]]
}

struct ForcePass<'a, 'b> {
    core: &'a mut Core,
    dt: Option<f64>,
    walls: &'b [(u32, u8)],
}

impl WithModel for ForcePass<'_, '_> {
    type Output = Result<(), Fault>;

    fn apply<M: ContactModel>(self, model: M) -> Result<(), Fault> {
        let ForcePass { core, dt, walls } = self;
        core.elements.clear_forces();
        let radius = core.law.radius;
        let safe_approach = core.settings.max_approach_over_r * radius;
        let loaded_force = core.settings.loaded_force;
        let mut clock = Instant::now();
        let mut pairs = std::mem::take(&mut core.pairs.listed);
        let mut outcome = Ok(());
        for pair in pairs.iter_mut() {
            let (i, j) = (pair.i as usize, pair.j as usize);
            let was_touching = pair.state.touching;
            let result = model.pair(&element(core, i), &element(core, j), dt, &mut pair.state);
            let Ok(out) = result else {
                outcome = Err(core.overlap(format!("elements {i} and {j}"), radius));
                break;
            };
            pair.approach = out.approach;
            pair.normal_force = out.normal_force;
            pair.branch = out.branch;
            if M::FRICTION {
                core.accounts.friction += out.friction_dissipation;
            }
            if out.normal_force == 0.0 && out.force_on_i == Vector2::zeros() {
                continue;
            }
            let store = &mut core.pairs;
            store.max_approach = store.max_approach.max(out.approach);
            if out.approach > safe_approach {
                outcome = Err(core.overlap(format!("elements {i} and {j}"), out.approach));
                break;
            }
            let store = &mut core.pairs;
            if !was_touching && pair.state.touching {
                store.touched.insert((pair.i, pair.j));
            }
            // A pair that yields has carried a real load, whatever the threshold.
            let yields = M::PLASTIC && out.branch == Branch::Plastic;
            if !pair.loaded && (out.normal_force > loaded_force || yields) {
                pair.loaded = true;
                store.loaded.insert((pair.i, pair.j));
            }
            if M::PLASTIC {
                if out.branch == Branch::Plastic && !pair.yielded {
                    pair.yielded = true;
                    if store.yielded.insert((pair.i, pair.j)) {
                        let e = &core.elements;
                        store.first_yields.push(0.5 * (e.y[i] + e.y[j]));
                    }
                }
                core.accounts.plastic += out.plastic_dissipation;
            }
            let e = &mut core.elements;
            e.fx[i] += out.force_on_i.x;
            e.fy[i] += out.force_on_i.y;
            e.fx[j] -= out.force_on_i.x;
            e.fy[j] -= out.force_on_i.y;
            if M::FRICTION {
                e.torque[i] += out.torque;
                e.torque[j] += out.torque;
            }
        }
        core.pairs.listed = pairs;
        lap(&mut core.phases.pairs, &mut clock);
        outcome?;
        let Some(width) = core.boundaries.as_ref().map(|b| b.width) else {
            return Ok(());
        };
        core.piston.reaction = 0.0;
        let outcome = wall_pass(core, &model, width, walls, dt, safe_approach);
        lap(&mut core.phases.walls, &mut clock);
        outcome
    }
}

/// Every element–plane contact `walls` names, in (element, plane) order.
fn wall_pass<M: ContactModel>(
    core: &mut Core,
    model: &M,
    width: f64,
    walls: &[(u32, u8)],
    dt: Option<f64>,
    safe_approach: f64,
) -> Result<(), Fault> {
    for &(k, wall) in walls {
        wall_force(
            core,
            model,
            width,
            k as usize,
            wall as usize,
            dt,
            safe_approach,
        )?;
    }
    Ok(())
}

#[inline(always)]
fn element(core: &Core, k: usize) -> Element {
    let e = &core.elements;
    Element {
        position: Vector2::new(e.x[k], e.y[k]),
        velocity: Vector2::new(e.vx[k], e.vy[k]),
        angle: e.angle[k],
        spin: e.spin[k],
    }
}

fn wall_force<M: ContactModel>(
    core: &mut Core,
    model: &M,
    width: f64,
    k: usize,
    wall: usize,
    dt: Option<f64>,
    safe_approach: f64,
) -> Result<(), Fault> {
    let radius = core.law.radius;
    let distance = wall_distances(core, width, k)[wall];
    let shear = if M::WALL_FRICTION {
        core.wall_shear[k][wall]
    } else {
        0.0
    };
    if distance >= radius && shear == 0.0 {
        return Ok(());
    }
    if radius - distance > safe_approach {
        return Err(core.overlap(
            format!("element {k} and the {}", WALL_NAMES[wall]),
            radius - distance,
        ));
    }
    let inward = Vector2::new(INWARD[wall][0], INWARD[wall][1]);
    let e = &core.elements;
    let slip = dt.filter(|_| M::WALL_FRICTION).map(|dt| {
        let velocity = Vector2::new(e.vx[k], e.vy[k]);
        let mut closing = velocity.dot(&inward);
        if wall == PISTON {
            closing += core.piston.velocity;
        }
        WallSlip {
            velocity,
            spin: e.spin[k],
            mid_distance: distance - closing * 0.5 * dt,
            dt,
        }
    });
    let out = model.wall(inward, distance, shear, slip);
    if M::WALL_FRICTION {
        core.wall_shear[k][wall] = out.shear_force;
        core.accounts.friction += out.friction_dissipation;
    }
    let e = &mut core.elements;
    e.fx[k] += out.force.x;
    e.fy[k] += out.force.y;
    if M::WALL_FRICTION {
        e.torque[k] += out.torque;
    }
    if wall == PISTON {
        core.piston.reaction -= out.force.y;
    }
    Ok(())
}

struct StoredEnergy<'a> {
    core: &'a Core,
}

impl WithModel for StoredEnergy<'_> {
    type Output = f64;

    fn apply<M: ContactModel>(self, model: M) -> f64 {
        let core = self.core;
        let mut potential: f64 = core
            .pairs
            .pairs()
            .iter()
            .map(|p| model.pair_energy(p.approach, &p.state))
            .sum();
        if let Some(b) = &core.boundaries {
            let radius = core.law.radius;
            for k in 0..core.elements.len() {
                let distances = wall_distances(core, b.width, k);
                for (wall, distance) in distances.iter().enumerate() {
                    potential += model.wall_energy(radius - distance);
                    if M::WALL_FRICTION {
                        potential += model.spring_energy(core.wall_shear[k][wall]);
                    }
                }
            }
        }
        potential
    }
}
