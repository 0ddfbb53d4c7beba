//! The force pass on several threads, with the bits of the pass on one (`run.threads`).
//!
//! The pair pass takes the candidates in blocks: a block holds the pairs whose i lies in one run
//! of [`BLOCK_ELEMENTS`] elements, so that a candidate that exerts no force (and adds only zeros)
//! moves no other pair to another block, whoever found the candidates ([`super::forces`]). On one
//! thread each block is evaluated and its forces added to the elements as it goes, pair by pair
//! ([`Adder`]); then what the block booked (its sums of `E_pl` and `E_d`, its largest approach,
//! the pairs that first touched, carried a load or yielded) is taken into the store. On several
//! threads each member evaluates the blocks of the elements it owns ([`owned`]) and adds their
//! forces as one thread does, but for the elements on a boundary (some pair of them evaluated by
//! another member): those pairs write their forces to [`Parallel::forces`]. Once the members are
//! done the blocks' books are taken in block order, and each boundary element's force and torque
//! is gathered from its pairs in pair order ([`Adjacency`]). Every element receives the
//! same terms in the same order, starting from the same zero: the sums agree to the last bit,
//! and nothing depends on how many threads share the blocks. A block none of whose pairs has an
//! element on a boundary, most of them, goes through the one-thread pass's [`Adder`] alone.

use std::sync::{Arc, Mutex};

use super::pairs::{Listed, Pair, BLOCK_ELEMENTS};
use super::state::{Elements, Run};
use super::tally::Tally;
use super::team::Team;
use crate::contact::pair::Pose;

/// Fewest candidate pairs, and elements, per thread worth sharing among threads.
const PER_THREAD: usize = 1024;

/// The force of one pair: on i, `(F_x, F_y)` and the torque `τ_i`; j receives `(−F_x, −F_y)`
/// and `τ_j` (which is `τ_i` between equal elements).
pub type PairForce = [f64; 4];

/// The pairs of some elements (the boundary elements), in pair order: entry `2p` when the
/// element is pair p's i, `2p + 1` when it is its j.
#[derive(Clone, Debug, Default)]
pub struct Adjacency {
    /// Each element's place among those listed, [`Adjacency::UNLISTED`] if it is not.
    places: Vec<u32>,
    offsets: Vec<u32>,
    entries: Vec<u32>,
}

impl Adjacency {
    /// The place of an element that is not listed.
    const UNLISTED: u32 = u32::MAX;

    /// The pairs in the candidate list `pairs` (sorted by (i, j)) of `listed`, some of the
    /// `elements` elements, in order.
    pub fn rebuild(&mut self, pairs: &[Pair], listed: &[u32], elements: usize) {
        self.places.clear();
        self.places.resize(elements, Self::UNLISTED);
        for (place, &e) in listed.iter().enumerate() {
            self.places[e as usize] = place as u32;
        }
        let places = &self.places;
        let sides = |p: &Pair| {
            [(p.i, 0), (p.j, 1)]
                .map(|(e, side)| (places[e as usize], side))
                .into_iter()
                .filter(|&(place, _)| place != Self::UNLISTED)
        };
        self.offsets.clear();
        self.offsets.resize(listed.len() + 1, 0);
        for p in pairs {
            for (place, _) in sides(p) {
                self.offsets[place as usize + 1] += 1;
            }
        }
        for k in 0..listed.len() {
            self.offsets[k + 1] += self.offsets[k];
        }
        let mut next: Vec<u32> = self.offsets[..listed.len()].to_vec();
        self.entries.clear();
        self.entries.resize(self.offsets[listed.len()] as usize, 0);
        for (index, p) in pairs.iter().enumerate() {
            for (place, side) in sides(p) {
                let slot = &mut next[place as usize];
                self.entries[*slot as usize] = 2 * index as u32 + side;
                *slot += 1;
            }
        }
    }

    /// The entries of the listed element at `place`.
    pub fn of(&self, place: usize) -> &[u32] {
        &self.entries[self.offsets[place] as usize..self.offsets[place + 1] as usize]
    }
}

/// The threads of the force pass and what they share.
pub struct Parallel {
    /// The threads.
    pub team: Arc<Team>,
    /// This step's force of every candidate pair.
    pub forces: Vec<PairForce>,
    /// What each block booked, member by member.
    pub tallies: Vec<Vec<Tally>>,
    /// The boundary elements' pairs.
    pub adjacency: Adjacency,
    /// Whether each element is on a boundary: some pair of it is evaluated by a member that
    /// does not own it ([`Parallel::rebuild`]).
    pub boundary: Vec<bool>,
    /// The boundary elements, in order.
    pub boundary_elements: Vec<u32>,
    /// Whether each block of the candidates has a pair with an element on a boundary.
    pub gathering: Vec<bool>,
    /// True when the candidates changed since the adjacency was built.
    pub stale: bool,
}

/// Adds a pair's force to its elements as the one-thread pass does, as it meets the pair: `+F`
/// to i and `−F` to j, and (with friction) the torques, to force columns that begin at element
/// `first`. The one-thread pass adds with one from element 0; a member adds with one to the
/// elements it owns that are not on a boundary.
pub struct Adder<'a> {
    first: usize,
    fx: &'a mut [f64],
    fy: &'a mut [f64],
    torque: &'a mut [f64],
}

impl<'a> Adder<'a> {
    /// An adder to the columns of elements `first..first + fx.len()`; `fy` and `torque` are cut
    /// to the length of `fx`, so that one bounds check on an index covers the three.
    #[inline(always)]
    pub fn new(first: usize, fx: &'a mut [f64], fy: &'a mut [f64], torque: &'a mut [f64]) -> Self {
        let n = fx.len();
        Adder {
            first,
            fx,
            fy: &mut fy[..n],
            torque: &mut torque[..n],
        }
    }

    /// Pair (i, j) exerts `force`: `+F` on i, `−F` on j, the torque on both with `friction`.
    #[inline(always)]
    pub fn add(&mut self, i: usize, j: usize, force: PairForce, friction: bool) {
        self.add_to_i(i, force, friction);
        self.add_to_j(j, force, friction);
    }

    #[inline(always)]
    fn add_to_i(&mut self, i: usize, force: PairForce, friction: bool) {
        let i = i - self.first;
        self.fx[i] += force[0];
        self.fy[i] += force[1];
        if friction {
            self.torque[i] += force[2];
        }
    }

    #[inline(always)]
    fn add_to_j(&mut self, j: usize, force: PairForce, friction: bool) {
        let j = j - self.first;
        self.fx[j] -= force[0];
        self.fy[j] -= force[1];
        if friction {
            self.torque[j] += force[3];
        }
    }
}

/// Where a member puts the forces of a block's pairs. A block none of whose pairs has an
/// element on a boundary (the most) goes to an [`Adder`] on the columns of the elements the
/// member owns. In another block a pair's force goes to the adder for those of its elements not
/// on a boundary, and to the pair's slot in [`Parallel::forces`] when either is on one.
pub struct Sink<'a> {
    /// The member's slots of [`Parallel::forces`], from the block's first pair.
    pub forces: &'a mut [PairForce],
    /// [`Parallel::boundary`], for every element.
    pub boundary: &'a [bool],
    /// Whether some pair of the block has an element on a boundary.
    pub gathers: bool,
    /// The force columns of the elements the member owns.
    pub adder: Adder<'a>,
}

impl Sink<'_> {
    /// Pair `k` of the block (its i and j) exerts `force`, in a block that
    /// [gathers](Sink::gathers): added as the one-thread pass adds it, but for a boundary
    /// element, whose force is gathered afterwards from the pair's slot.
    #[inline(always)]
    pub fn exert(&mut self, k: usize, i: usize, j: usize, force: PairForce, friction: bool) {
        let (on_i, on_j) = (self.boundary[i], self.boundary[j]);
        if on_i || on_j {
            self.forces[k] = force;
        }
        if !on_i {
            self.adder.add_to_i(i, force, friction);
        }
        if !on_j {
            self.adder.add_to_j(j, force, friction);
        }
    }
}

/// The elements the `k`-th of `size` members owns: nearly equal numbers of whole blocks, in
/// order. The member moves them, checks them, evaluates the pairs whose i they hold and adds
/// their forces, so that their columns stay in its core's cache (unless it is late to a job and
/// a member done with its own share runs it: [`super::team`]).
fn owned(size: usize, elements: usize, k: usize) -> std::ops::Range<usize> {
    let blocks = elements.div_ceil(BLOCK_ELEMENTS);
    let cut = |k: usize| (blocks * k / size * BLOCK_ELEMENTS).min(elements);
    cut(k)..cut(k + 1)
}

/// [`owned`] for every member of `team`.
fn runs_of(team: &Team, elements: usize) -> Vec<std::ops::Range<usize>> {
    let size = team.size();
    (0..size).map(|k| owned(size, elements, k)).collect()
}

/// `job(k)` for every member k of `team`, on its threads; what each returned, in member order.
fn each_member<R: Send>(team: &Team, job: impl Fn(usize) -> R + Sync) -> Vec<R> {
    let results: Vec<Mutex<Option<R>>> = (0..team.size()).map(|_| Mutex::new(None)).collect();
    team.run(&|k| {
        let result = job(k);
        *results[k].lock().expect("a member's own result") = Some(result);
    });
    results
        .into_iter()
        .map(|r| r.into_inner().expect("a result").expect("every member ran"))
        .collect()
}

/// `job` on the range of elements each member owns (of `elements`), on `team`'s threads; what
/// each returned, in member order.
pub fn on_ranges<R: Send>(
    team: &Team,
    elements: usize,
    job: impl Fn(std::ops::Range<usize>) -> R + Sync,
) -> Vec<R> {
    let ranges = runs_of(team, elements);
    each_member(team, |k| job(ranges[k].clone()))
}

/// `job` on each member's run of `elements`, on `team`'s threads; what each returned, in member
/// order.
pub fn on_runs<R: Send>(
    team: &Team,
    elements: &mut Elements,
    job: impl Fn(&mut Run) -> R + Sync,
) -> Vec<R> {
    let ranges = runs_of(team, elements.len());
    let runs: Vec<Mutex<Run>> = elements.runs(&ranges).into_iter().map(Mutex::new).collect();
    each_member(team, |k| {
        job(&mut runs[k].lock().expect("a member's own run"))
    })
}

/// `slice` cut into consecutive parts of the given lengths, one per member, each behind a lock
/// that its member alone takes.
fn shares<T>(slice: &mut [T], lengths: impl Iterator<Item = usize>) -> Vec<Mutex<&mut [T]>> {
    let mut rest = slice;
    lengths
        .map(|length| {
            let (mine, later) = std::mem::take(&mut rest).split_at_mut(length);
            rest = later;
            Mutex::new(mine)
        })
        .collect()
}

impl Parallel {
    /// A team of `threads` threads (at least 2), the caller one of them.
    pub fn new(threads: usize) -> Self {
        Parallel {
            team: Arc::new(Team::new(threads)),
            forces: Vec::new(),
            tallies: Vec::new(),
            adjacency: Adjacency::default(),
            boundary: Vec::new(),
            boundary_elements: Vec::new(),
            gathering: Vec::new(),
            stale: true,
        }
    }

    /// Takes new candidates `pairs` (sorted by (i, j), in blocks of lengths `blocks`) of
    /// `elements` elements: the adjacency, the boundary elements (a pair is evaluated by the
    /// member owning its i; its j is on a boundary when another member owns it), the blocks that
    /// have a pair with an element on a boundary, and every pair's slot cleared.
    pub fn rebuild(&mut self, pairs: &[Pair], blocks: &[usize], elements: usize) {
        self.boundary.clear();
        self.boundary.resize(elements, false);
        // A member's pairs are a run of the list; a j past the member's elements (never before
        // them: j > i) is another member's.
        let mut first = 0;
        for run in runs_of(&self.team, elements) {
            let end = first + pairs[first..].partition_point(|p| (p.i as usize) < run.end);
            for p in &pairs[first..end] {
                if p.j as usize >= run.end {
                    self.boundary[p.j as usize] = true;
                }
            }
            first = end;
        }
        self.boundary_elements.clear();
        self.boundary_elements
            .extend((0..elements as u32).filter(|&e| self.boundary[e as usize]));
        self.adjacency
            .rebuild(pairs, &self.boundary_elements, elements);
        let on_boundary = |p: &Pair| self.boundary[p.i as usize] || self.boundary[p.j as usize];
        let mut start = 0;
        self.gathering.clear();
        for &length in blocks {
            self.gathering
                .push(pairs[start..start + length].iter().any(on_boundary));
            start += length;
        }
        self.forces.clear();
        self.forces.resize(pairs.len(), [0.0; 4]);
        self.stale = false;
    }

    /// Whether `pairs` candidates are worth the threads.
    pub fn worth(&self, pairs: usize) -> bool {
        pairs >= PER_THREAD * self.team.size()
    }

    /// Whether `elements` elements are worth the threads.
    pub fn worth_elements(&self, elements: usize) -> bool {
        elements >= PER_THREAD * self.team.size()
    }

    /// The pairs each member evaluates: those whose i it owns ([`owned`]), as lengths of
    /// consecutive runs of `pairs` (sorted by (i, j)).
    fn pair_shares(&self, pairs: &[Pair], elements: usize) -> Vec<usize> {
        let size = self.team.size();
        let end = |k: usize| {
            let last = owned(size, elements, k).end;
            pairs.partition_point(|p| (p.i as usize) < last)
        };
        (0..size)
            .map(|k| end(k) - if k == 0 { 0 } else { end(k - 1) })
            .collect()
    }

    /// Runs `block` on every block of `pairs` (`lengths` from [`super::pairs::block_lengths`]),
    /// each member on the blocks of the elements it owns: the block's pairs, a [`Sink`] for
    /// their forces (its slots from the block's first pair, whether it gathers) and the block's
    /// [`Tally`] (in [`Parallel::tallies`], member by member, block by block). Each member first
    /// clears the forces of the elements it owns (the torques with `turning`), as the one-thread
    /// pass does.
    pub(super) fn blocks(
        &mut self,
        listed: &mut Listed,
        (fx, fy, torque): (&mut [f64], &mut [f64], &mut [f64]),
        turning: bool,
        block: impl Fn(&mut [Pair], &mut [Pose], &mut Sink, &mut Tally) + Sync,
    ) {
        let elements = fx.len();
        let Listed {
            pairs,
            poses,
            blocks: lengths,
        } = listed;
        let shares_of_pairs = self.pair_shares(pairs, elements);
        // The members own whole blocks: each share is a run of consecutive blocks.
        let mut next = 0;
        let blocks_of_members: Vec<std::ops::Range<usize>> = shares_of_pairs
            .iter()
            .map(|&share| {
                let (first, mut total) = (next, 0);
                while total < share {
                    total += lengths[next];
                    next += 1;
                }
                first..next
            })
            .collect();
        self.tallies.resize_with(shares_of_pairs.len(), Vec::new);
        let runs = runs_of(&self.team, elements);
        let pairs = shares(pairs, shares_of_pairs.iter().copied());
        let poses = shares(poses, shares_of_pairs.iter().copied());
        let forces = shares(&mut self.forces, shares_of_pairs.iter().copied());
        let columns = [fx, fy, torque].map(|column| shares(column, runs.iter().map(|r| r.len())));
        let tallies: Vec<Mutex<&mut Vec<Tally>>> =
            self.tallies.iter_mut().map(Mutex::new).collect();
        let (boundary, gathering) = (&self.boundary, &self.gathering);
        self.team.run(&|k| {
            let mut pairs = pairs[k].lock().expect("a member's own pairs");
            let mut poses = poses[k].lock().expect("a member's own poses");
            let mut forces = forces[k].lock().expect("a member's own forces");
            let mut tallies = tallies[k].lock().expect("a member's own tallies");
            let [fx, fy, torque] = &columns;
            let mut fx = fx[k].lock().expect("a member's own elements");
            let mut fy = fy[k].lock().expect("a member's own elements");
            let mut torque = torque[k].lock().expect("a member's own elements");
            fx.fill(0.0);
            fy.fill(0.0);
            if turning {
                torque.fill(0.0);
            }
            let members_blocks = blocks_of_members[k].clone();
            let gathering = &gathering[members_blocks.clone()];
            let lengths = &lengths[members_blocks];
            tallies.resize_with(lengths.len(), Tally::default);
            let mut start = 0;
            for ((&length, &gathers), tally) in
                lengths.iter().zip(gathering).zip(tallies.iter_mut())
            {
                let range = start..start + length;
                tally.clear();
                let mut sink = Sink {
                    forces: &mut forces[range.clone()],
                    boundary,
                    gathers,
                    adder: Adder::new(runs[k].start, &mut fx, &mut fy, &mut torque),
                };
                block(
                    &mut pairs[range.clone()],
                    &mut poses[range],
                    &mut sink,
                    tally,
                );
                start += length;
            }
        });
    }

    /// Each boundary element's force (`fx`, `fy`) and, with `friction`, torque: the sum over
    /// its pairs in pair order of the pair's force, `+F` as its i and `−F` as its j, and of its
    /// torque, from zero, as the one-thread pass adds them. The slots read are then cleared: a
    /// pair that exerts nothing at the next pass leaves its slot zero.
    pub fn gather(&mut self, fx: &mut [f64], fy: &mut [f64], torque: &mut [f64], friction: bool) {
        let (adjacency, forces) = (&self.adjacency, &mut self.forces);
        for (place, &e) in self.boundary_elements.iter().enumerate() {
            let e = e as usize;
            // Without friction no pair turns the element: its torque stays as it was.
            let (mut sx, mut sy) = (0.0, 0.0);
            let mut st = if friction { 0.0 } else { torque[e] };
            for &entry in adjacency.of(place) {
                let [x, y, t_i, t_j] = forces[(entry / 2) as usize];
                let t = if entry % 2 == 0 {
                    sx += x;
                    sy += y;
                    t_i
                } else {
                    sx -= x;
                    sy -= y;
                    t_j
                };
                if friction {
                    st += t;
                }
            }
            fx[e] = sx;
            fy[e] = sy;
            torque[e] = st;
        }
        for place in 0..self.boundary_elements.len() {
            for &entry in adjacency.of(place) {
                forces[(entry / 2) as usize] = [0.0; 4];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::pairs::tests::pair;

    #[test]
    fn the_members_own_every_element_once_in_order_in_whole_blocks() {
        for (elements, size) in [(0, 2), (10, 3), (4096, 2), (5000, 3), (10_500, 2)] {
            let ranges: Vec<_> = (0..size).map(|k| owned(size, elements, k)).collect();
            assert_eq!(ranges[0].start, 0);
            assert_eq!(ranges[size - 1].end, elements);
            for pair in ranges.windows(2) {
                assert_eq!(pair[0].end, pair[1].start);
                assert!(pair[0].end % BLOCK_ELEMENTS == 0 || pair[0].end == elements);
            }
        }
    }

    #[test]
    fn each_listed_element_has_its_pairs_in_pair_order() {
        let pairs = [pair(0, 1), pair(0, 3), pair(1, 2), pair(2, 3)];
        let mut adjacency = Adjacency::default();
        adjacency.rebuild(&pairs, &[0, 1, 2, 3], 4);
        assert_eq!(adjacency.of(0), &[0, 2]);
        assert_eq!(adjacency.of(1), &[1, 4]);
        assert_eq!(adjacency.of(2), &[5, 6]);
        assert_eq!(adjacency.of(3), &[3, 7]);
        adjacency.rebuild(&pairs, &[1, 3], 4);
        assert_eq!(adjacency.of(0), &[1, 4]);
        assert_eq!(adjacency.of(1), &[3, 7]);
    }
}
