//! The loop every experiment runs: the piston drive of [`super::run_from`] and the binary
//! collision of [`crate::studies::collide`] are two [`Experiment`]s of [`step_loop`].
//!
//! The loop steps the engine and hands each state to the experiment, which records it, checks
//! it and says whether to go on; it reads the caller's [`Cancel`] token before and after every
//! step and tells the experiment, which decides when to obey and what an interruption leaves
//! behind (a last row and a checkpoint, or an error). The engine's faults end the loop through the experiment too, so
//! that every way a run can end is the experiment's to report.

use std::ops::ControlFlow;

use super::interrupt::Cancel;
use crate::engine::{Engine, Fault};

/// What an experiment does around the engine's steps.
pub trait Experiment {
    /// How it ends.
    type End;

    /// Before a step: `Some` to end instead of stepping (its last step taken, a budget spent, or,
    /// `interrupted`, the cancel token set).
    fn before_step(&mut self, engine: &dyn Engine, interrupted: bool) -> Option<Self::End>;

    /// After a step (`stepped`), or once before the first when the run resumes the step its
    /// checkpoint was taken in (not `stepped`): what it records and checks. `interrupted` when
    /// the cancel token is set. `Break` ends the loop.
    fn after_step(
        &mut self,
        engine: &dyn Engine,
        stepped: bool,
        interrupted: bool,
    ) -> ControlFlow<Self::End>;

    /// The engine could not take the step.
    fn fault(&mut self, fault: Fault) -> Self::End;
}

/// Steps `engine` under `experiment` until it ends; with `resumed`, the experiment first looks
/// at the state the engine was restored to, without a step.
pub fn step_loop<X: Experiment>(
    engine: &mut dyn Engine,
    experiment: &mut X,
    cancel: &Cancel,
    resumed: bool,
) -> X::End {
    let mut stepped = !resumed;
    loop {
        if stepped {
            let interrupted = cancel.requested().is_some();
            if let Some(end) = experiment.before_step(engine, interrupted) {
                return end;
            }
            if let Err(fault) = engine.step() {
                return experiment.fault(fault);
            }
        }
        let interrupted = cancel.requested().is_some();
        if let ControlFlow::Break(end) = experiment.after_step(engine, stepped, interrupted) {
            return end;
        }
        stepped = true;
    }
}
