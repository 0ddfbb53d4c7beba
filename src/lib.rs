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
//! * [`run`]: the piston experiment as a library: the run loop, the drive of eq. (10), its
//!   figures, checkpoints and interruption; what it writes are observers;
//! * [`output`]: the run folder's writers, each an observer of the loop;
//! * [`studies`]: what is built on runs: sweeps and trends, the trade-off, the benchmark, the
//!   binary collision, the comparison of the engines;
//! * the command line (`src/main.rs`, one file per subcommand in `src/cli/`) parses, calls the
//!   library and prints.
//!
//! Beside them: [`scene`] reads the experiment files and resolves them, asking [`engine`] for the
//! compiled law and the time step's estimate, and every layer from [`run`] up takes the resolved
//! scene; [`report`] draws SVG charts of plain series for [`output`] and [`studies`]; [`cells`]
//! is the cell list the packings and the reference engine share. The physics, equation by
//! equation, is docs/model.md.

pub mod prelude;

pub mod cells;
pub mod contact;
pub mod engine;
pub mod output;
pub mod report;
pub mod run;
pub mod scene;
pub mod studies;
