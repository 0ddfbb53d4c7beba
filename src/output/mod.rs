//! What a run writes into its folder, each an [`crate::run::Observer`]: the scene and the
//! summary, the time series ([`record`]), the figures and the progress ([`observers`], which
//! composes a run folder), a pair's history ([`pair_history`]), the force chains ([`chains`]),
//! a packing drawn as its discs ([`packing`]), the VTK frames ([`vtk`]) and the CSV dumps ([`dumps`]) on one cadence ([`snapshots`]); the checkpoint file, the loop's checkpoint sink ([`checkpoints`]);
//! and the rules of a run folder ([`folder`]: its lock, atomic writes).

pub mod chains;
pub mod checkpoints;
pub mod dumps;
pub mod folder;
pub mod observers;
pub mod packing;
pub mod pair_history;
pub mod record;
pub mod snapshots;
pub mod vtk;
pub mod wave;
