//! dem2d: 2D discrete-element simulation of structured geophysical media whose elements interact
//! by the elastic-plastic Hertz law with friction of Danylenko & Mykulyak (2009).
//!
//! The layers, each depending only on those before it (docs/design.md §1):
//!
//! * [`contact`]: the laws, engine-free: a law is one type implementing
//!   [`contact::law::NormalLaw`]; the paper's eqs. (1)–(9) and three peers' laws, the spring,
//!   the wall contact, and the [`contact::model::ContactModel`] variants a scene selects;
//! * [`engine`]: the two engines (Rapier-backed and hand-written) over one shared state, force
//!   pass and energy ledger;
//! * [`harness`]: the experiments driven from code: the piston drive of eq. (10), the run loop
//!   and its observers, binary collisions, the comparison of the engines;
//! * the command line (`src/main.rs`) parses, calls the harness and prints.
//!
//! [`scene`] (the experiment files and their resolution) and [`report`] (SVG charts of plain
//! series) are data to the others; [`cells`] is the cell list the packings and the reference
//! engine share. The physics, equation by equation, is docs/model.md.

pub mod cells;
pub mod contact;
pub mod engine;
pub mod harness;
pub mod report;
pub mod scene;
