//! One step of velocity Verlet on a Verlet skin ([`super::skin`]): the reference engine's step,
//! and the Rapier engine's skin pipeline's.
//!
//! `v ← v + F/m·dt/2`, `x ← x + v·dt` (and the angles by `ω·dt`), a rebuild of the candidates
//! if some element or the piston has used up its half of the margin, the forces at the new
//! positions, `v ← v + F/m·dt/2`, and the drive's work over the step.

use std::time::Instant;

use super::core::Core;
use super::fault::Fault;
use super::skin::Skin;

/// An engine that steps by velocity Verlet on the shared state and rebuilds its candidates when
/// the skin is used up: the reference engine, and the Rapier engine's skin pipeline.
pub(crate) trait SkinStep {
    /// The state, the skin and the element–plane candidates.
    fn parts(&mut self) -> (&mut Core, &Skin, &[(u32, u8)]);

    /// Finds the candidates at the current positions and records them in the skin.
    fn rebuild(&mut self);

    /// One step: half kick and drift, a rebuild if the skin is used up, then the forces at the
    /// new positions, the second half kick and the drive's work.
    fn skin_step(&mut self) -> Result<(), Fault> {
        let (core, skin, _) = self.parts();
        let dt = core.dt();
        let before = core.time();
        let (drop, used_up) = core.kick_and_drift(0.5 * dt, before, skin)?;
        let mut clock = Instant::now();
        if used_up {
            self.rebuild();
            self.parts().0.lap_candidates(&mut clock);
        }
        let (core, _, walls) = self.parts();
        core.finish_step(walls, before, drop)
    }
}
