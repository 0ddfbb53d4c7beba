//! The pair pass, block by block: each block's pairs evaluated in order by the compiled law
//! ([`evaluate_block`], the loop of docs/design.md §9), its forces added to the elements on one
//! thread ([`serial_pairs`]) or gathered per element from the threads ([`parallel_pairs`]), and
//! what it books taken into the accounts and the pair store in block order ([`book`]).

use nalgebra::Vector2;

use super::super::fault::Fault;
use super::super::ledger::Accounts;
use super::super::medium::Medium;
use super::super::pairs::{Listed, Pair, PairStore};
use super::super::parallel::{Adder, PairForce, Parallel};
use super::super::state::Elements;
use super::super::tally::{Event, Stop, Tally};
use super::packed::{PackedRun, RUN};
use crate::contact::law::{Account, Body, Branch, NormalLaw};
use crate::contact::model::ContactModel;
use crate::contact::pair::{packed_outcome, CentresCoincide, Element, PairOutcome, Pose};

/// The columns the law reads, each cut to the number of elements: one bounds check on an
/// index then covers all six.
#[derive(Clone, Copy)]
pub(super) struct Columns<'a> {
    pub(super) x: &'a [f64],
    pub(super) y: &'a [f64],
    vx: &'a [f64],
    vy: &'a [f64],
    angle: &'a [f64],
    spin: &'a [f64],
    /// Radii and masses in a polydisperse medium, empty in a medium of one size.
    radius: &'a [f64],
    mass: &'a [f64],
}

impl<'a> Columns<'a> {
    /// The same columns, each cut to the length of `x`.
    #[inline(always)]
    fn cut(self) -> Self {
        let n = self.x.len();
        Columns {
            x: self.x,
            y: &self.y[..n],
            vx: &self.vx[..n],
            vy: &self.vy[..n],
            angle: &self.angle[..n],
            spin: &self.spin[..n],
            radius: if self.radius.is_empty() {
                self.radius
            } else {
                &self.radius[..n]
            },
            mass: if self.mass.is_empty() {
                self.mass
            } else {
                &self.mass[..n]
            },
        }
    }

    /// The bodies of elements i and j in a polydisperse medium (`poly`), else `None`.
    #[inline(always)]
    fn bodies(&self, poly: bool, i: usize, j: usize) -> Option<[Body; 2]> {
        poly.then(|| {
            [i, j].map(|k| Body {
                radius: self.radius[k],
                mass: self.mass[k],
            })
        })
    }

    /// Element k as the law sees it.
    #[inline(always)]
    fn element(&self, k: usize) -> Element {
        Element {
            position: Vector2::new(self.x[k], self.y[k]),
            velocity: Vector2::new(self.vx[k], self.vy[k]),
            angle: self.angle[k],
            spin: self.spin[k],
        }
    }
}

/// The force columns a pass adds to: `fx`, `fy`, torque.
type ForceColumns<'a> = (&'a mut [f64], &'a mut [f64], &'a mut [f64]);

/// The columns the law reads and the force columns the pass adds to, borrowed apart, each cut
/// to the number of elements.
#[inline(always)]
fn split(e: &mut Elements) -> (Columns<'_>, ForceColumns<'_>) {
    let all = e.run(0..e.len());
    // Cut again, to the length of `x`: without it the pair pass ran 11 % (Hertz's law alone)
    // to 22 % (the full law) more instructions (callgrind over `dem2d bench`).
    let columns = Columns {
        x: all.x,
        y: all.y,
        vx: all.vx,
        vy: all.vy,
        angle: all.angle,
        spin: all.spin,
        radius: all.radius,
        mass: all.mass,
    }
    .cut();
    let n = columns.x.len();
    (
        columns,
        (&mut all.fx[..n], &mut all.fy[..n], &mut all.torque[..n]),
    )
}

/// What every pair of one force pass shares: the law, the elements, the step and the limits.
#[derive(Clone, Copy)]
struct Pass<'a, M> {
    model: M,
    columns: Columns<'a>,
    dt: Option<f64>,
    limits: Limits,
}

/// The limits a pair is held to.
#[derive(Clone, Copy)]
pub(super) struct Limits {
    pub(super) safe_approach: f64,
    loaded_force: f64,
}

/// Whether a pair exerts a force, normal or (with friction) tangential.
#[inline(always)]
fn exerts<M: ContactModel>(out: &PairOutcome) -> bool {
    out.normal_force != 0.0 || (M::FRICTION && out.force_on_i != Vector2::zeros())
}

/// Whether the pass skips the pairs that exert nothing (`continue`), or takes them through
/// without a branch. A pair that exerts nothing adds `±0` to the forces and dissipations,
/// which leaves every sum as it was (a sum of forces is never `−0`), none of its firsts is
/// true, and it counts as approach 0 for the largest approach and the overlap limit: the two
/// give the same bits. About half the candidates are apart, in an order no processor predicts;
/// where the pair law itself branches on that (a tangential spring, a plastic memory), the skip
/// saves the rest of the pass, and in Hertz's law alone the branch costs more than it saves
/// (`dem2d bench`, docs/design.md §9).
#[inline(always)]
const fn skips_idle_pairs<M: ContactModel>() -> bool {
    !packed::<M>()
}

/// Whether the pairs are evaluated in packed runs: a frictionless scene of elements of one size
/// under a law that is [`NormalLaw::PACKED`], by the law's own choice.
#[inline(always)]
const fn packed<M: ContactModel>() -> bool {
    M::Law::PACKED && !M::FRICTION && !M::POLY
}

/// Whether the law books a dissipation.
#[inline(always)]
const fn dissipates<M: ContactModel>() -> bool {
    M::Law::ACCOUNT.is_some()
}

/// What a pair that exerts a force did for the first time at this evaluation, given whether it
/// pressed before: touched, carried a real load (F_n above the threshold, or yielding), yielded.
/// Marks nothing: the loop tests the three flags, and only the rare path that books an event
/// marks the pair.
#[inline(always)]
fn firsts<M: ContactModel>(
    pair: &Pair,
    was_touching: bool,
    out: &PairOutcome,
    loaded_force: f64,
) -> (bool, bool, bool) {
    let touched = !was_touching & pair.state.touching;
    // A pair that yields has carried a real load, whatever the threshold.
    let yields = M::Law::YIELDS && out.branch == Branch::Plastic;
    let loaded = !pair.loaded & ((out.normal_force > loaded_force) | yields);
    let yielded = yields & !pair.yielded;
    (touched, loaded, yielded)
}

/// How evaluating pairs came to halt.
enum Halt {
    /// Every pair was evaluated.
    End,
    /// The pair at this index did something for the first time; it is evaluated and exerted.
    Event(usize, Event),
    /// The pass stops at this pair, which exerted nothing.
    Stop(Stop),
}

/// The running sums of a block: its dissipations and its largest approach.
#[derive(Clone, Copy, Default)]
struct Sums {
    friction: f64,
    normal: f64,
    max_approach: f64,
}

/// Evaluates `pairs` in order, each by `evaluate` (given its index and the pair), adding to
/// `sums`, writing each pair's last evaluation and what it now remembers into it and handing
/// each pair's force to `exert` (with its index and elements), until the end, the first event
/// or the first pair that stops the pass.
///
/// The loop makes no call: what an event books (a set insertion) is left to the caller, so that
/// the optimiser keeps the sums and the columns in registers.
#[inline(always)]
fn evaluate_until<M: ContactModel>(
    limits: Limits,
    pairs: &mut [Pair],
    poses: &mut [Pose],
    sums: &mut Sums,
    evaluate: &mut impl FnMut(usize, &mut Pair, &mut Pose) -> Result<PairOutcome, CentresCoincide>,
    exert: &mut impl FnMut(usize, usize, usize, PairForce),
) -> Halt {
    let Sums {
        mut friction,
        mut normal,
        mut max_approach,
    } = *sums;
    let mut halt = Halt::End;
    for (k, (pair, pose)) in pairs.iter_mut().zip(poses.iter_mut()).enumerate() {
        let was_touching = pair.state.touching;
        let (i, j) = (pair.i as usize, pair.j as usize);
        let outcome = evaluate(k, pair, pose);
        let Ok(out) = outcome else {
            halt = Halt::Stop(Stop::Coincide(pair.i, pair.j));
            break;
        };
        pair.approach = out.approach;
        pair.normal_force = out.normal_force;
        pair.branch = out.branch;
        if M::FRICTION {
            friction += out.friction_dissipation;
        }
        if M::Law::RATE {
            // A dashpot's last half-step is booked by a pair that exerts nothing (it has just
            // separated, or the clamp F_n ≥ 0 holds it at 0).
            normal += out.normal_dissipation;
        }
        let exerts = exerts::<M>(&out);
        if skips_idle_pairs::<M>() && !exerts {
            continue;
        }
        let pressing = if exerts { out.approach } else { 0.0 };
        // Not `f64::max`, whose care for NaN costs four instructions: δ is never NaN here.
        if pressing > max_approach {
            max_approach = pressing;
        }
        if pressing > limits.safe_approach {
            halt = Halt::Stop(Stop::Overlap(pair.i, pair.j, out.approach));
            break;
        }
        if dissipates::<M>() && !M::Law::RATE {
            normal += out.normal_dissipation;
        }
        let (torque_i, torque_j) = if M::FRICTION {
            (out.torque, out.torque_j)
        } else {
            (0.0, 0.0)
        };
        exert(
            k,
            i,
            j,
            [out.force_on_i.x, out.force_on_i.y, torque_i, torque_j],
        );
        let (touched, loaded, yielded) = firsts::<M>(pair, was_touching, &out, limits.loaded_force);
        if touched | loaded | yielded {
            pair.loaded |= loaded;
            pair.yielded |= yielded;
            let event = Event {
                i: pair.i,
                j: pair.j,
                touched,
                loaded,
                yielded,
            };
            halt = Halt::Event(k, event);
            break;
        }
    }
    *sums = Sums {
        friction,
        normal,
        max_approach,
    };
    halt
}

/// Evaluates the block `pairs`: writes each pair's last evaluation and what it now remembers
/// into it, books the block into `tally` and hands each pair's force to `exert` (with its index
/// and its elements), until the end of the block or the first pair that stops the pass.
///
/// Under a packed law without friction the pairs go in runs of [`RUN`], whose contacts are
/// found first, all at once ([`PackedRun`]), then taken into their pairs one by one: the same
/// arithmetic, pair by pair, in the same order.
#[inline(always)]
fn evaluate_block<M: ContactModel>(
    pass: Pass<M>,
    pairs: &mut [Pair],
    poses: &mut [Pose],
    tally: &mut Tally,
    mut exert: impl FnMut(usize, usize, usize, PairForce),
) {
    let Pass {
        model,
        columns,
        dt,
        limits,
    } = pass;
    // Cut here, where the pairs are looped over: the threads' pass gets its columns through a
    // closure, which hides from the compiler that they are cut already (callgrind over
    // `dem2d bench --threads 2`: 43 % more instructions in the pair pass without).
    let columns = columns.cut();
    let mut sums = Sums::default();
    let mut one_by_one = |_: usize, pair: &mut Pair, pose: &mut Pose| {
        let (i, j) = (pair.i as usize, pair.j as usize);
        let (ei, ej) = (columns.element(i), columns.element(j));
        let bodies = columns.bodies(M::POLY, i, j);
        model.pair(&ei, &ej, bodies, dt, &mut pair.state, pose)
    };
    if !packed::<M>() {
        evaluate_run::<M>(
            limits,
            pairs,
            poses,
            &mut sums,
            tally,
            &mut one_by_one,
            &mut exert,
        );
    } else {
        let (law, radius) = (*model.law(), model.radius());
        let mut run = PackedRun::default();
        for (r, (pairs, poses)) in pairs.chunks_mut(RUN).zip(poses.chunks_mut(RUN)).enumerate() {
            let mut exert = |k, i, j, force| exert(r * RUN + k, i, j, force);
            // A run with a pair whose centres coincide goes one by one, which reports it.
            let stopped = if run.find(&law, radius, &columns, pairs) {
                let mut found = |k: usize, pair: &mut Pair, _: &mut Pose| {
                    Ok(packed_outcome([radius; 2], run.contact(k), &mut pair.state))
                };
                evaluate_run::<M>(
                    limits, pairs, poses, &mut sums, tally, &mut found, &mut exert,
                )
            } else {
                evaluate_run::<M>(
                    limits,
                    pairs,
                    poses,
                    &mut sums,
                    tally,
                    &mut one_by_one,
                    &mut exert,
                )
            };
            if stopped {
                break;
            }
        }
    }
    tally.friction = sums.friction;
    tally.normal = sums.normal;
    tally.max_approach = sums.max_approach;
}

/// [`evaluate_until`] over `pairs` and their `poses`, resumed after each event, which it books
/// into `tally`; true if a pair stopped the pass.
#[inline(always)]
fn evaluate_run<M: ContactModel>(
    limits: Limits,
    pairs: &mut [Pair],
    poses: &mut [Pose],
    sums: &mut Sums,
    tally: &mut Tally,
    evaluate: &mut impl FnMut(usize, &mut Pair, &mut Pose) -> Result<PairOutcome, CentresCoincide>,
    exert: &mut impl FnMut(usize, usize, usize, PairForce),
) -> bool {
    let mut start = 0;
    loop {
        let mut shifted_evaluate =
            |k, pair: &mut Pair, pose: &mut Pose| evaluate(start + k, pair, pose);
        let mut shifted_exert = |k, i, j, force| exert(start + k, i, j, force);
        match evaluate_until::<M>(
            limits,
            &mut pairs[start..],
            &mut poses[start..],
            sums,
            &mut shifted_evaluate,
            &mut shifted_exert,
        ) {
            Halt::End => return false,
            Halt::Event(k, event) => {
                tally.events.push(event);
                start += k + 1;
            }
            Halt::Stop(stop) => {
                tally.stop = Some(stop);
                return true;
            }
        }
    }
}

/// Takes a block's tally into the accounts (the normal law's dissipation into `account`) and the
/// store (`y`: the elements' heights, for where a pair first yielded); where the block stopped,
/// if it did.
fn book(
    accounts: &mut Accounts,
    account: Option<Account>,
    store: &mut PairStore,
    y: &[f64],
    tally: &Tally,
) -> Option<Stop> {
    accounts.friction += tally.friction;
    match account {
        Some(Account::Plastic) => accounts.plastic += tally.normal,
        Some(Account::Viscous) => accounts.viscous += tally.normal,
        None => {}
    }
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
fn fault(medium: &Medium, radius: f64, stop: Stop) -> Fault {
    let radius = medium.smallest_radius(radius);
    let pair = |i, j| format!("elements {i} and {j}");
    match stop {
        Stop::Coincide(i, j) => medium.overlap(pair(i, j), radius, radius),
        Stop::Overlap(i, j, approach) => medium.overlap(pair(i, j), approach, radius),
    }
}

/// The limits of a medium of elements of `radius` (its smallest, in a polydisperse medium).
pub(super) fn limits(medium: &Medium, radius: f64) -> Limits {
    Limits {
        safe_approach: medium.settings.max_approach_over_r * medium.smallest_radius(radius),
        loaded_force: medium.settings.loaded_force,
    }
}

/// The pairs on one thread, block by block: each pair's force added to its elements as it is
/// evaluated (`+F` to i, `−F` to j, in pair order), each block booked when it ends.
pub(super) fn serial_pairs<M: ContactModel>(
    medium: &mut Medium,
    model: &M,
    listed: &mut Listed,
    dt: Option<f64>,
) -> Result<(), Fault> {
    // Only a tangential spring, between elements or against a wall, exerts a torque.
    medium
        .elements
        .clear_forces(M::FRICTION || M::WALL_FRICTION);
    let limits = limits(medium, model.radius());
    let (columns, (fx, fy, torque)) = split(&mut medium.elements);
    let pass = Pass {
        model: *model,
        columns,
        dt,
        limits,
    };
    let mut adder = Adder::new(0, fx, fy, torque);
    let mut tally = Tally::default();
    let mut stop = None;
    let mut start = 0;
    for &length in &listed.blocks {
        tally.clear();
        let range = start..start + length;
        let (block, poses) = (&mut listed.pairs[range.clone()], &mut listed.poses[range]);
        start += length;
        if stop.is_some() {
            // The threaded pass evaluates every block, each up to its own first stop: so does
            // this one past the stop, booking nothing, so that the pairs' state after a fault
            // (and the stored energy the summary reports) does not depend on the number of
            // threads.
            evaluate_block(pass, block, poses, &mut tally, |_, _, _, _| {});
        } else {
            evaluate_block(pass, block, poses, &mut tally, |_, i, j, force| {
                adder.add(i, j, force, M::FRICTION);
            });
            stop = book(
                &mut medium.accounts,
                M::Law::ACCOUNT,
                &mut medium.pairs,
                columns.y,
                &tally,
            );
        }
    }
    match stop {
        Some(stop) => Err(fault(medium, model.radius(), stop)),
        None => Ok(()),
    }
}

/// The pairs on the threads ([`super::parallel`]): the blocks evaluated at once, booked in block
/// order, each element's force gathered from its pairs in pair order: the bits of
/// [`serial_pairs`].
pub(super) fn parallel_pairs<M: ContactModel>(
    medium: &mut Medium,
    model: &M,
    parallel: &mut Parallel,
    listed: &mut Listed,
    dt: Option<f64>,
) -> Result<(), Fault> {
    if parallel.stale {
        parallel.rebuild(&listed.pairs, &listed.blocks, medium.elements.len());
    }
    let limits = limits(medium, model.radius());
    let (columns, (fx, fy, torque)) = split(&mut medium.elements);
    let pass = Pass {
        model: *model,
        columns,
        dt,
        limits,
    };
    let turning = M::FRICTION || M::WALL_FRICTION;
    parallel.blocks(
        listed,
        (&mut *fx, &mut *fy, &mut *torque),
        turning,
        |block, poses, sink, tally| {
            if sink.gathers {
                evaluate_block(pass, block, poses, tally, |k, i, j, force| {
                    sink.exert(k, i, j, force, M::FRICTION);
                });
            } else {
                evaluate_block(pass, block, poses, tally, |_, i, j, force| {
                    sink.adder.add(i, j, force, M::FRICTION);
                });
            }
        },
    );
    for tally in parallel.tallies.iter().flatten() {
        if let Some(stop) = book(
            &mut medium.accounts,
            M::Law::ACCOUNT,
            &mut medium.pairs,
            columns.y,
            tally,
        ) {
            return Err(fault(medium, model.radius(), stop));
        }
    }
    parallel.gather(fx, fy, torque, M::FRICTION);
    Ok(())
}
