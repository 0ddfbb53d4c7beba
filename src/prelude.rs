//! What a program that runs scenes needs, in one import: `use dem2d::prelude::*;`.
//!
//! * a scene: [`Scene`] (`Scene::load("paper-flat", &overrides)`, `Scene::from_toml`),
//!   [`Resolved`] (the packing generated, every `auto` resolved), [`experiments`];
//! * a run: [`run`] in memory or [`run_folder`] into a folder as `dem2d run` writes it,
//!   [`resume_folder`], [`Cancel`] to interrupt one from another thread;
//! * what it gives: [`Summary`] (`summary.json`) with its [`StopReason`] and [`Ledger`], and
//!   the rows of `timeseries.csv` in memory, [`Rows`] (each a [`Row`]);
//! * watching it: an [`Observer`] is told of every step and row and may ask the run to stop
//!   ([`Observer::stop`], ending as [`StopReason::Requested`]);
//! * studies: [`sweep`] with its [`Definition`], [`members`] and [`Execution`], giving an
//!   [`Outcome`].
//!
//! Names follow the scene files and the CSV columns: a ledger's fields serialize as
//! `E_k`, `E_pl`, `W_ext`…, the columns of `timeseries.csv` ([`Row::columns`]).
//!
//! ```
//! use dem2d::prelude::*;
//!
//! /// Stops the run once the piston has moved by 0.1 % strain.
//! struct UntilStrain(f64);
//!
//! impl Observer for UntilStrain {
//!     fn row(&mut self, row: &Row, _core: &Core) -> Result<(), OutputError> {
//!         self.0 = row.strain;
//!         Ok(())
//!     }
//!     fn stop(&mut self) -> Option<String> {
//!         (self.0 > 1e-3).then(|| format!("strain {:.2e} reached", self.0))
//!     }
//! }
//!
//! let (scene, path) = Scene::load("small", &[])?;
//! let resolved = Resolved::new(&scene, &path)?;
//! let mut rows = Rows::default();
//! let summary = run(&resolved, &mut [&mut rows, &mut UntilStrain(0.0)])?;
//! assert!(matches!(summary.stop_reason, StopReason::Requested(_)));
//! assert!(rows.0.last().unwrap().strain > 1e-3);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub use crate::engine::ledger::Ledger;
pub use crate::engine::{Core, EngineKind};
pub use crate::output::observers::{resume_folder, run_folder};
pub use crate::output::record::Rows;
pub use crate::run::interrupt::Cancel;
pub use crate::run::row::Row;
pub use crate::run::{
    run, run_from, Context, Observer, OutputError, RunError, StopReason, Summary,
};
pub use crate::scene::{experiments, InputError, Resolved, Scene};
pub use crate::studies::sweep::{members, sweep, Definition, Outcome};
pub use crate::studies::Execution;
