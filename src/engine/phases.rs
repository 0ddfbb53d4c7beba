//! Where an engine's time goes, phase by phase (wall-clock seconds, machine-dependent): what
//! `dem2d bench` reports. The clock is read a few times a step, a cost far below a step's.

use std::time::Instant;

use serde::{Deserialize, Serialize};

/// Seconds spent in each phase of the steps so far.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Phases {
    /// Finding the candidate pairs: the reference's neighbour list, Rapier's collision
    /// detection (and, in Rapier's every-step pipeline, its whole step).
    pub candidates: f64,
    /// Evaluating the contact law on every candidate pair and summing the forces, torques and
    /// energies in pair order.
    pub pairs: f64,
    /// The element–plane contacts.
    pub walls: f64,
    /// The kicks and the drift of velocity Verlet; on the skin, with the checks that ride on
    /// the drift (every element finite, the skin not used up).
    pub integration: f64,
    /// The checks of Rapier's every-step pipeline: finite state, its margin and rotation
    /// limits.
    pub checks: f64,
    /// Of the time above, the jobs the threads shared (`run.threads` above 1): from a job's
    /// start to its last thread's end. Not a phase of its own; the rest of the wall time ran
    /// on one thread (docs/design.md §8). Absent (0) from the summaries of earlier versions.
    #[serde(default)]
    pub shared: f64,
}

impl Phases {
    /// The sum of the phases ([`Phases::shared`] is a part of them).
    pub fn total(&self) -> f64 {
        self.candidates + self.pairs + self.walls + self.integration + self.checks
    }
}

/// Adds the time since `started` to `phase` and restarts the clock.
pub(crate) fn lap(phase: &mut f64, started: &mut Instant) {
    let now = Instant::now();
    *phase += (now - *started).as_secs_f64();
    *started = now;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_summary_of_an_earlier_version_reads_without_the_shared_jobs() {
        let earlier =
            r#"{"candidates":1.0,"pairs":2.0,"walls":0.5,"integration":0.25,"checks":0.0}"#;
        let phases: Phases = serde_json::from_str(earlier).unwrap();
        assert_eq!(phases.shared, 0.0);
        assert_eq!(phases.total(), 3.75);
    }
}
