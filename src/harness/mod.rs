//! The parts of an experiment that do not depend on the engine: the piston drive, the energy
//! ledger, and the experiments that use them.

pub mod collide;
pub mod compare;
pub mod figures;
pub mod ledger;
pub mod piston;
pub mod record;
pub mod run;
pub mod timestep;
