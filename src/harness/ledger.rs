//! The energy ledger of MODEL §7 (the paper's Fig. 2).
//!
//! `E_k = Σ½mv²`, `E_r = Σ½Iω²`, `E_pis = ½MV²`, `E_p` all stored elastic energy (normal,
//! tangential springs, walls), `E_pl` the plastic dissipation `Σ D(δ_m)` booked as it grows,
//! `E_d` the friction dissipation, and `W_ext = ∫ f(t)·(−V_piston) dt`. The paper's total
//! `E = E_k + E_r + E_p + E_pl + E_d + E_pis` must equal `W_ext` plus the initial energy; the
//! difference is the integration error.

use serde::Serialize;

/// One reading of every energy (J).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Ledger {
    /// Translational kinetic energy of the elements.
    pub kinetic: f64,
    /// Rotational kinetic energy of the elements.
    pub rotational: f64,
    /// Stored elastic energy: normal, tangential springs and walls.
    pub potential: f64,
    /// Plastic dissipation.
    pub plastic: f64,
    /// Friction dissipation.
    pub friction: f64,
    /// Kinetic energy of the piston.
    pub piston: f64,
    /// Work of the piston drive.
    pub external_work: f64,
}

impl Ledger {
    /// The paper's total `E = E_k + E_r + E_p + E_pl + E_d + E_pis`.
    pub fn total(&self) -> f64 {
        self.kinetic + self.rotational + self.potential + self.plastic + self.friction + self.piston
    }

    /// The energy not accounted for: `initial + W_ext − E`.
    pub fn imbalance(&self, initial: f64) -> f64 {
        initial + self.external_work - self.total()
    }
}
