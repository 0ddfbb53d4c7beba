//! The pair store: the candidate pairs with their memory, the dormant pairs that left the
//! candidates with something to remember (a plastic flat, eq. 6), and the pairs' history
//! (which ever touched, which ever yielded, the largest approach).
//!
//! A pair's state lives here, keyed by (i, j), whoever finds the candidates: a pair that leaves
//! the list and comes back finds its memory as it left it.

use std::collections::{BTreeMap, HashSet};

use serde::{Deserialize, Serialize};

use crate::contact::law::Branch;
use crate::contact::pair::{PairState, Pose};
use crate::contact::tangential::Tangential;

/// Elements per block: fixed, since the sums of a block are part of the order of the sums.
pub const BLOCK_ELEMENTS: usize = 256;

/// The block of a pair.
#[inline(always)]
pub fn block_of(pair: &Pair) -> u32 {
    pair.i / BLOCK_ELEMENTS as u32
}

/// The lengths of the runs of `pairs` (sorted by (i, j)) that each lie in one block, in order:
/// found once per list, so that the pass takes whole blocks without testing each pair.
pub fn block_lengths(pairs: &[Pair]) -> Vec<usize> {
    pairs
        .chunk_by(|a, b| block_of(a) == block_of(b))
        .map(<[Pair]>::len)
        .collect()
}

/// A candidate pair with its state and what its last evaluation found.
///
/// Aligned to a cache line, so that no pair of a list straddles two: a pair is 64 bytes, and the
/// allocator alone aligns a list to 16.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[repr(align(64))]
pub struct Pair {
    /// Lower index.
    pub i: u32,
    /// Higher index.
    pub j: u32,
    /// The pair's memory.
    pub state: PairState,
    /// Approach δ at the last evaluation (m).
    pub approach: f64,
    /// `F_n` at the last evaluation (N).
    pub normal_force: f64,
    /// Branch of the normal law at the last evaluation.
    pub branch: Branch,
    /// Whether the pair has carried a real load (F_n above [`super::Settings::loaded_force`])
    /// since it was listed.
    pub loaded: bool,
    /// Whether the pair has gone onto its law's plastic branch since it was listed.
    pub yielded: bool,
}

impl Pair {
    /// Whether the pair presses now, and whether it is on the plastic branch, as counts (0 or 1).
    pub fn contact(&self) -> (usize, usize) {
        (
            usize::from(self.state.touching),
            usize::from(self.branch == Branch::Plastic),
        )
    }
}

/// Candidate pairs, dormant memories and history.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct PairStore {
    pub(super) listed: Vec<Pair>,
    /// The separation pose of each listed pair, in list order: beside the list, since a pass
    /// over the pairs touches it only under a law with memory, when a pair separates or meets
    /// again; a pair of the list is then 64 bytes, where 96 with it.
    poses: Vec<Pose>,
    dormant: BTreeMap<(u32, u32), (PairState, Pose)>,
    pub(super) touched: HashSet<(u32, u32)>,
    pub(super) loaded: HashSet<(u32, u32)>,
    pub(super) yielded: HashSet<(u32, u32)>,
    /// Height (m) of the contact point of each pair when it first yielded, in the order they did.
    pub(super) first_yields: Vec<f64>,
    pub(super) max_approach: f64,
    /// The storage of the list before the last, kept for the next [`PairStore::relist`]: a
    /// fresh list of a few MB each time would be fresh pages, each a page fault.
    #[serde(skip)]
    spare: Vec<Pair>,
    /// The same for the poses.
    #[serde(skip)]
    spare_poses: Vec<Pose>,
    /// The lengths of the blocks of `listed` ([`block_lengths`]), found at each relist; empty
    /// in a store just read back, until [`PairStore::take_listed`] finds them again.
    #[serde(skip)]
    blocks: Vec<usize>,
}

impl PairStore {
    /// The candidate pairs, sorted by (i, j).
    pub fn pairs(&self) -> &[Pair] {
        &self.listed
    }

    /// Takes the candidate pairs out, with their poses and the lengths of their blocks
    /// ([`block_lengths`]), for a pass that needs the rest of the store;
    /// [`PairStore::put_back`] returns them.
    pub(super) fn take_listed(&mut self) -> Listed {
        if self.blocks.is_empty() && !self.listed.is_empty() {
            self.blocks = block_lengths(&self.listed);
        }
        Listed {
            pairs: std::mem::take(&mut self.listed),
            poses: std::mem::take(&mut self.poses),
            blocks: std::mem::take(&mut self.blocks),
        }
    }

    /// Returns what [`PairStore::take_listed`] took.
    pub(super) fn put_back(&mut self, listed: Listed) {
        self.listed = listed.pairs;
        self.poses = listed.poses;
        self.blocks = listed.blocks;
    }

    /// Candidate pair (i, j), i < j, if listed.
    pub fn pair(&self, i: u32, j: u32) -> Option<&Pair> {
        self.listed
            .binary_search_by_key(&(i, j), |p| (p.i, p.j))
            .ok()
            .map(|k| &self.listed[k])
    }

    /// The state of pair (i, j), i < j, wherever it is kept.
    pub fn pair_state(&self, i: u32, j: u32) -> Option<PairState> {
        self.pair(i, j)
            .map(|p| p.state)
            .or_else(|| self.dormant.get(&(i, j)).map(|&(state, _)| state))
    }

    /// Pairs that have ever touched, and those of them that went past `δ_pl`.
    pub fn counts(&self) -> (usize, usize) {
        (self.touched.len(), self.yielded.len())
    }

    /// Height (m) of each pair's contact point when it first went past `δ_pl`.
    pub fn first_yield_heights(&self) -> &[f64] {
        &self.first_yields
    }

    /// Pairs that have ever carried a real load.
    pub fn loaded_count(&self) -> usize {
        self.loaded.len()
    }

    /// Pairs pressing now, and those of them on the plastic branch.
    pub fn contacts(&self) -> (usize, usize) {
        self.listed.iter().fold((0, 0), |(touching, plastic), p| {
            let (pressing, yielding) = p.contact();
            (touching + pressing, plastic + yielding)
        })
    }

    /// Largest approach δ (m) of any pair so far.
    pub fn max_approach(&self) -> f64 {
        self.max_approach
    }

    /// True when the candidates are exactly `candidates` (sorted, i < j).
    pub fn lists(&self, candidates: &[(u32, u32)]) -> bool {
        self.listed.len() == candidates.len()
            && self
                .listed
                .iter()
                .zip(candidates)
                .all(|(p, &(i, j))| p.i == i && p.j == j)
    }

    /// Replaces the candidate pairs by `candidates` (sorted, i < j), carrying every pair's
    /// state over; a pair that leaves with something to remember waits in the dormant map. A
    /// spring released on the way is booked into `friction` (J).
    pub fn relist(&mut self, candidates: &[(u32, u32)], law: &Tangential, friction: &mut f64) {
        let previous = std::mem::take(&mut self.listed);
        let previous_poses = std::mem::take(&mut self.poses);
        let mut listed = std::mem::take(&mut self.spare);
        // Room for an eighth more: a list that grows by a few pairs does not move (1.3 ms for
        // the 23 000 pairs of `dem2d bench`, most of it the new memory's first touch).
        let room = candidates.len() + candidates.len() / 8;
        listed.clear();
        listed.reserve(room);
        let mut poses = std::mem::take(&mut self.spare_poses);
        poses.clear();
        poses.reserve(room);
        // A merge of two sorted lists by index: most candidates were listed before, and are
        // copied once.
        let mut next = 0;
        for &(i, j) in candidates {
            while next < previous.len() && (previous[next].i, previous[next].j) < (i, j) {
                self.retire(previous[next], previous_poses[next], law, friction);
                next += 1;
            }
            if next < previous.len() && (previous[next].i, previous[next].j) == (i, j) {
                listed.push(previous[next]);
                poses.push(previous_poses[next]);
                next += 1;
            } else {
                let (state, pose) = self.dormant.remove(&(i, j)).unwrap_or_default();
                listed.push(Pair {
                    i,
                    j,
                    state,
                    approach: 0.0,
                    normal_force: 0.0,
                    branch: Branch::Apart,
                    loaded: false,
                    yielded: false,
                });
                poses.push(pose);
            }
        }
        for (&p, &pose) in previous[next..].iter().zip(&previous_poses[next..]) {
            self.retire(p, pose, law, friction);
        }
        self.blocks = block_lengths(&listed);
        self.listed = listed;
        self.poses = poses;
        self.spare = previous;
        self.spare_poses = previous_poses;
    }

    /// Gives the pairs `seeds` lists their states: a listed pair at once, another in the
    /// dormant map, which it takes when it is listed. What the store booked of the pairs so
    /// far (touches, loads, yields, the largest approach: an evaluation before the seeds, of
    /// fresh pairs) is forgotten.
    pub fn seed(&mut self, seeds: &[(u32, u32, PairState)]) {
        let mut seeds: BTreeMap<(u32, u32), PairState> =
            seeds.iter().map(|&(i, j, state)| ((i, j), state)).collect();
        for pair in &mut self.listed {
            pair.loaded = false;
            pair.yielded = false;
            if let Some(state) = seeds.remove(&(pair.i, pair.j)) {
                pair.state = state;
            }
        }
        self.touched.clear();
        self.loaded.clear();
        self.yielded.clear();
        self.first_yields.clear();
        self.max_approach = 0.0;
        for (key, state) in seeds {
            self.dormant.insert(key, (state, None));
        }
    }

    fn retire(&mut self, mut pair: Pair, pose: Pose, law: &Tangential, friction: &mut f64) {
        // A pair leaves the candidates only when apart; a spring it still carries (it separated
        // by more than the margin within one step) is released, its energy dissipated.
        *friction += law.spring_energy(pair.state.shear_force);
        pair.state.shear_force = 0.0;
        pair.state.touching = false;
        if !pair.state.is_blank() {
            self.dormant.insert((pair.i, pair.j), (pair.state, pose));
        }
    }
}

/// The candidate pairs taken out of the store for a pass: the pairs, their poses (in list
/// order) and the lengths of their blocks.
pub(super) struct Listed {
    pub pairs: Vec<Pair>,
    pub poses: Vec<Pose>,
    pub blocks: Vec<usize>,
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// A fresh candidate pair (i, j).
    pub(in crate::engine) fn pair(i: u32, j: u32) -> Pair {
        Pair {
            i,
            j,
            state: Default::default(),
            approach: 0.0,
            normal_force: 0.0,
            branch: crate::contact::law::Branch::Apart,
            loaded: false,
            yielded: false,
        }
    }

    #[test]
    fn the_blocks_cut_the_pairs_where_the_block_of_i_changes() {
        let b = BLOCK_ELEMENTS as u32;
        for firsts in [
            vec![],
            vec![0],
            vec![0, 1, 2, b, 3 * b],
            (0..5 * b).collect::<Vec<_>>(),
        ] {
            let pairs: Vec<Pair> = firsts.iter().map(|&i| pair(i, i + 1)).collect();
            let mut expected = Vec::new();
            let mut start = 0;
            for k in 1..=pairs.len() {
                if k == pairs.len() || block_of(&pairs[k]) != block_of(&pairs[start]) {
                    expected.push(start..k);
                    start = k;
                }
            }
            let mut found = Vec::new();
            let mut start = 0;
            for length in block_lengths(&pairs) {
                found.push(start..start + length);
                start += length;
            }
            assert_eq!(found, expected, "{firsts:?}");
        }
    }

    #[test]
    fn a_listed_pair_fills_one_cache_line() {
        // The pose beside the list, not in it: a pass over the pairs reads 64 bytes a pair.
        assert_eq!(std::mem::size_of::<Pair>(), 64);
    }
}
