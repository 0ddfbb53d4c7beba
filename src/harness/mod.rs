//! The parts of an experiment that do not depend on the engine: the piston drive, the energy
//! ledger, and the experiments that use them.

pub mod collide;
pub mod ledger;
pub mod piston;
