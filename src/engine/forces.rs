//! The force pass both engines run, and the stored energy it implies.
//!
//! Every candidate pair is evaluated in (i, j) order, then every element–plane contact in
//! (element, plane) order, so that two engines given the same candidates sum the same forces in
//! the same order. With `run.threads` above 1 the pairs are evaluated on several threads and
//! their forces summed per element in the same order ([`super::parallel`]): the same bits. The pass is compiled once per variant of the contact model
//! ([`crate::contact::model`]): a scene without friction or plasticity runs a pass without them.
//! The planes are the left wall (x = 0), the right wall (x = W), the floor (y = 0) and the
//! piston's face, each touched by the mirror law (docs/model.md §5).

use std::time::Instant;

use nalgebra::Vector2;

use super::core::Core;
use super::ledger::Accounts;
use super::pairs::Pair;
use super::pairs::PairStore;
use super::parallel::{block_of, blocks_of, PairForce, Parallel};
use super::phases::lap;
use super::state::Elements;
use super::Fault;
use crate::contact::model::{with_model, ContactModel, WithModel};
use crate::contact::normal::Branch;
use crate::contact::pair::{Element, PairOutcome};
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
        let mut clock = Instant::now();
        let mut pairs = std::mem::take(&mut core.pairs.listed);
        let parallel = core.parallel.take();
        let outcome = match parallel {
            Some(mut parallel) if parallel.worth(pairs.len()) => {
                let outcome = parallel_pairs(core, &model, &mut parallel, &mut pairs, dt);
                core.parallel = Some(parallel);
                outcome
            }
            other => {
                core.parallel = other;
                serial_pairs(core, &model, &mut pairs, dt)
            }
        };
        core.pairs.listed = pairs;
        lap(&mut core.phases.pairs, &mut clock);
        outcome?;
        let Some(width) = core.boundaries.as_ref().map(|b| b.width) else {
            return Ok(());
        };
        core.piston.reaction = 0.0;
        let outcome = wall_pass(core, &model, width, walls, dt, limits(core).safe_approach);
        lap(&mut core.phases.walls, &mut clock);
        outcome
    }
}

/// Why the pair pass stopped at a pair.
#[derive(Clone, Copy, Debug)]
enum Stop {
    /// The centres of (i, j) coincide.
    Coincide(u32, u32),
    /// (i, j) overlap past the limit, at this approach (m).
    Overlap(u32, u32, f64),
}

/// What a pair did for the first time at this evaluation.
#[derive(Clone, Copy, Debug)]
struct Event {
    i: u32,
    j: u32,
    touched: bool,
    loaded: bool,
    yielded: bool,
}

/// What a block of pairs books, taken into the store and the accounts in block order: the sums
/// of its dissipations (each over the block in pair order, from zero), its largest approach, the
/// pairs that first touched, carried a load or yielded, and where it stopped, if it did.
#[derive(Clone, Debug, Default)]
pub struct Tally {
    friction: f64,
    plastic: f64,
    max_approach: f64,
    events: Vec<Event>,
    stop: Option<Stop>,
}

impl Tally {
    /// Empty, for the next block.
    pub fn clear(&mut self) {
        self.friction = 0.0;
        self.plastic = 0.0;
        self.max_approach = 0.0;
        self.events.clear();
        self.stop = None;
    }
}

/// Element k as the law sees it.
#[inline(always)]
fn element(e: &Elements, k: usize) -> Element {
    Element {
        position: Vector2::new(e.x[k], e.y[k]),
        velocity: Vector2::new(e.vx[k], e.vy[k]),
        angle: e.angle[k],
        spin: e.spin[k],
    }
}

/// The limits a pair is held to.
#[derive(Clone, Copy)]
struct Limits {
    safe_approach: f64,
    loaded_force: f64,
}

/// What a pair that exerts a force did for the first time at this evaluation, given whether it
/// pressed before: touched, carried a real load (F_n above the threshold, or yielding), yielded.
/// Marks the pair loaded and yielded accordingly.
#[inline(always)]
fn firsts<M: ContactModel>(
    pair: &mut Pair,
    was_touching: bool,
    out: &PairOutcome,
    loaded_force: f64,
) -> (bool, bool, bool) {
    let touched = !was_touching && pair.state.touching;
    // A pair that yields has carried a real load, whatever the threshold.
    let yields = M::PLASTIC && out.branch == Branch::Plastic;
    let loaded = !pair.loaded && (out.normal_force > loaded_force || yields);
    let yielded = yields && !pair.yielded;
    pair.loaded |= loaded;
    pair.yielded |= yielded;
    (touched, loaded, yielded)
}

/// Evaluates a block of pairs: writes each pair's last evaluation and what it now remembers
/// into it, books the block into `tally` and hands each pair that exerts a force to `exert`
/// with its force, until the end or the first pair that stops the pass.
#[inline(always)]
fn evaluate_block<M: ContactModel>(
    model: M,
    elements: &Elements,
    pairs: &mut [Pair],
    dt: Option<f64>,
    limits: Limits,
    tally: &mut Tally,
    mut exert: impl FnMut(usize, PairForce),
) {
    // Locals, which the optimiser keeps in registers through the loop.
    let (mut friction, mut plastic, mut max_approach) = (0.0, 0.0, 0.0f64);
    for (local, pair) in pairs.iter_mut().enumerate() {
        let was_touching = pair.state.touching;
        let (i, j) = (pair.i as usize, pair.j as usize);
        let outcome = model.pair(
            &element(elements, i),
            &element(elements, j),
            dt,
            &mut pair.state,
        );
        let Ok(out) = outcome else {
            tally.stop = Some(Stop::Coincide(pair.i, pair.j));
            break;
        };
        pair.approach = out.approach;
        pair.normal_force = out.normal_force;
        pair.branch = out.branch;
        if M::FRICTION {
            friction += out.friction_dissipation;
        }
        if out.normal_force == 0.0 && out.force_on_i == Vector2::zeros() {
            continue;
        }
        max_approach = max_approach.max(out.approach);
        if out.approach > limits.safe_approach {
            tally.stop = Some(Stop::Overlap(pair.i, pair.j, out.approach));
            break;
        }
        let (touched, loaded, yielded) = firsts::<M>(pair, was_touching, &out, limits.loaded_force);
        if touched || loaded || yielded {
            tally.events.push(Event {
                i: pair.i,
                j: pair.j,
                touched,
                loaded,
                yielded,
            });
        }
        if M::PLASTIC {
            plastic += out.plastic_dissipation;
        }
        let torque = if M::FRICTION { out.torque } else { 0.0 };
        exert(local, [out.force_on_i.x, out.force_on_i.y, torque]);
    }
    tally.friction = friction;
    tally.plastic = plastic;
    tally.max_approach = max_approach;
}

/// Takes a block's tally into the accounts and the store (`y`: the elements' heights, for where
/// a pair first yielded); where the block stopped, if it did.
fn book(accounts: &mut Accounts, store: &mut PairStore, y: &[f64], tally: &Tally) -> Option<Stop> {
    accounts.friction += tally.friction;
    accounts.plastic += tally.plastic;
    store.max_approach = store.max_approach.max(tally.max_approach);
    for event in &tally.events {
        let key = (event.i, event.j);
        if event.touched {
            store.touched.insert(key);
        }
        if event.loaded {
            store.loaded.insert(key);
        }
        if event.yielded && store.yielded.insert(key) {
            let (i, j) = (event.i as usize, event.j as usize);
            store.first_yields.push(0.5 * (y[i] + y[j]));
        }
    }
    tally.stop
}

/// The fault of a pair pass that stopped.
fn fault(core: &Core, stop: Stop) -> Fault {
    match stop {
        Stop::Coincide(i, j) => core.overlap(format!("elements {i} and {j}"), core.law.radius),
        Stop::Overlap(i, j, approach) => core.overlap(format!("elements {i} and {j}"), approach),
    }
}

fn limits(core: &Core) -> Limits {
    Limits {
        safe_approach: core.settings.max_approach_over_r * core.law.radius,
        loaded_force: core.settings.loaded_force,
    }
}

/// The pairs on one thread, block by block: each pair's force added to its elements as it is
/// evaluated (`+F` to i, `−F` to j, in pair order), each block booked when it ends.
fn serial_pairs<M: ContactModel>(
    core: &mut Core,
    model: &M,
    pairs: &mut [Pair],
    dt: Option<f64>,
) -> Result<(), Fault> {
    // Written out rather than through `evaluate_block`: this loop is the default pass, and in
    // this form it runs about 10 % faster (dem2d bench, docs/design.md §8). `tests/threads.rs`
    // holds the two to the same bits.
    core.elements.clear_forces();
    let model = *model;
    let limits = limits(core);
    let (mut friction, mut plastic) = (0.0, 0.0);
    let mut block = pairs.first().map_or(0, block_of);
    let mut stop = None;
    let mut evaluated = 0;
    for pair in pairs.iter_mut() {
        evaluated += 1;
        if block_of(pair) != block {
            core.accounts.friction += friction;
            core.accounts.plastic += plastic;
            (friction, plastic, block) = (0.0, 0.0, block_of(pair));
        }
        let (i, j) = (pair.i as usize, pair.j as usize);
        let was_touching = pair.state.touching;
        let e = &core.elements;
        let Ok(out) = model.pair(&element(e, i), &element(e, j), dt, &mut pair.state) else {
            stop = Some(Stop::Coincide(pair.i, pair.j));
            break;
        };
        pair.approach = out.approach;
        pair.normal_force = out.normal_force;
        pair.branch = out.branch;
        if M::FRICTION {
            friction += out.friction_dissipation;
        }
        if out.normal_force == 0.0 && out.force_on_i == Vector2::zeros() {
            continue;
        }
        let store = &mut core.pairs;
        store.max_approach = store.max_approach.max(out.approach);
        if out.approach > limits.safe_approach {
            stop = Some(Stop::Overlap(pair.i, pair.j, out.approach));
            break;
        }
        let (touched, loaded, yielded) = firsts::<M>(pair, was_touching, &out, limits.loaded_force);
        let key = (pair.i, pair.j);
        if touched {
            store.touched.insert(key);
        }
        if loaded {
            store.loaded.insert(key);
        }
        if yielded && store.yielded.insert(key) {
            let e = &core.elements;
            store.first_yields.push(0.5 * (e.y[i] + e.y[j]));
        }
        if M::PLASTIC {
            plastic += out.plastic_dissipation;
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
    core.accounts.friction += friction;
    core.accounts.plastic += plastic;
    let Some(stop) = stop else {
        return Ok(());
    };
    // The threaded pass evaluates every block, each up to its own first stop: so does this
    // one past the stop, booking nothing, so that the pairs' state after a fault (and the
    // stored energy the summary reports) does not depend on the number of threads.
    let later = pairs[evaluated..].partition_point(|p| block_of(p) == block) + evaluated;
    let rest = &mut pairs[later..];
    let mut discarded = Tally::default();
    for range in blocks_of(rest) {
        discarded.clear();
        evaluate_block(
            model,
            &core.elements,
            &mut rest[range],
            dt,
            limits,
            &mut discarded,
            |_, _| {},
        );
    }
    Err(fault(core, stop))
}

/// The pairs on the threads ([`super::parallel`]): the blocks evaluated at once, booked in block
/// order, each element's force gathered from its pairs in pair order: the bits of
/// [`serial_pairs`].
fn parallel_pairs<M: ContactModel>(
    core: &mut Core,
    model: &M,
    parallel: &mut Parallel,
    pairs: &mut [Pair],
    dt: Option<f64>,
) -> Result<(), Fault> {
    if parallel.stale {
        parallel.adjacency.rebuild(pairs, core.len());
        parallel.stale = false;
    }
    let limits = limits(core);
    let elements = &core.elements;
    parallel.blocks(pairs, elements.len(), |block, forces, tally| {
        forces.fill([0.0; 3]);
        evaluate_block(
            *model,
            elements,
            block,
            dt,
            limits,
            tally,
            |local, force| {
                forces[local] = force;
            },
        );
    });
    for tally in parallel.tallies.iter().flatten() {
        if let Some(stop) = book(&mut core.accounts, &mut core.pairs, &core.elements.y, tally) {
            return Err(fault(core, stop));
        }
    }
    let e = &mut core.elements;
    parallel.gather(&mut e.fx, &mut e.fy, &mut e.torque);
    Ok(())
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
