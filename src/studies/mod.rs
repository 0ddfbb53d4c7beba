//! The studies built on runs: sweeps of a key over seeds, with shards and merges ([`sweep`])
//! and the paper's trends ([`trends`]); the speed/accuracy trade-off ([`tradeoff`]); the
//! benchmark ([`bench`]); the binary collision ([`collide`]); the comparison of the engines
//! ([`compare`]); the statistics they read runs with ([`statistics`]).

pub mod bench;
pub mod collide;
pub mod compare;
pub mod statistics;
pub mod sweep;
pub mod tradeoff;
pub mod trends;

use crate::run::interrupt::Cancel;

/// How a study carries out its runs.
#[derive(Clone, Debug)]
pub struct Execution {
    /// Runs at a time.
    pub jobs: usize,
    /// A progress bar on stderr, when it is a terminal.
    pub show_progress: bool,
    /// What interrupts the runs: a run that sees it set stops as interrupted, and no further
    /// run starts.
    pub cancel: Cancel,
}
