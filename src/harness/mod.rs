//! The experiments, driven from code: the piston drive, the run loop and its observers, the
//! figures of P(ε), the binary collision and the comparison of the engines.
//!
//! A run is [`run::run`] on a [`crate::scene::Resolved`] scene: it returns the
//! [`run::Summary`] and writes nothing unless it is handed observers ([`observers`]), which is
//! how `dem2d run` writes its run folder.

pub mod average;
pub mod bench;
pub mod chains;
pub mod checkpoint;
pub mod collide;
pub mod compare;
pub mod drive;
pub mod figures;
pub mod folder;
pub mod interrupt;
pub mod observers;
pub mod pair_history;
pub mod record;
pub mod run;
pub mod sweep;
pub mod tradeoff;
pub mod trends;
pub mod vtk;
