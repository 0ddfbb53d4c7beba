//! The studies built on runs: sweeps of a key over seeds, with shards and merges ([`sweep`])
//! and the paper's trends ([`trends`]); the speed/accuracy trade-off ([`tradeoff`]); the
//! benchmark ([`bench`]); the binary collision ([`collide`]); the comparison of the engines
//! ([`compare`]).

pub mod bench;
pub mod collide;
pub mod compare;
pub mod sweep;
pub mod tradeoff;
pub mod trends;
