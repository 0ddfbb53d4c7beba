//! The contact law of Danylenko & Mykulyak (2009), engine-free and in f64.
//!
//! Geometry (eq. 1): for elements i and j of radius `r` at distance `d`, the unit normal is
//! `n = (x_i − x_j)/d` (from j to i), the tangent `t = (−n_y, n_x)`, and the paper's approach is the
//! half overlap `δ = r − d/2`. The force on i is `F_n·n + F_s·t`, on j its opposite.
//!
//! * [`normal`]: the elastic-plastic Hertz law, eqs. (2)–(6);
//! * [`tangential`]: the incremental spring with Coulomb cap, eqs. (7)–(9);
//! * [`memory`]: what a pair remembers across separation and the eq. (6) rotation test;
//! * [`wall`]: the mirror law of an element against a wall or the piston (eq. 10's box);
//! * [`energy`]: the per-contact energies of the ledger (the paper's Fig. 2);
//! * [`pair`]: one pair evaluated end to end;
//! * [`model`]: the [`model::ContactModel`] the engines call, compiled once per combination of
//!   the features a scene turns on.
//!
//! [`ContactLaw`] holds the constants and the quantities derived from them once.

pub mod energy;
pub mod memory;
pub mod model;
pub mod normal;
pub mod pair;
pub mod tangential;
pub mod wall;

use serde::{Deserialize, Serialize};

/// Which constant multiplies `δ^{3/2}` (docs/model.md §2, note C).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HertzConstant {
    /// `C = (√2/3)·E/(1−ν²)·√r`, applied to the half overlap exactly as printed.
    Paper,
    /// `2√2·C`: the textbook Hertz force of two spheres written in the half overlap.
    Textbook,
}

impl HertzConstant {
    /// The Hertz constant `C` (N/m^{3/2}) of two equal elements of radius `r` (eq. 2).
    pub fn value(self, youngs_modulus: f64, poisson_ratio: f64, radius: f64) -> f64 {
        let paper = std::f64::consts::SQRT_2 / 3.0 * youngs_modulus
            / (1.0 - poisson_ratio * poisson_ratio)
            * radius.sqrt();
        match self {
            HertzConstant::Paper => paper,
            HertzConstant::Textbook => 2.0 * std::f64::consts::SQRT_2 * paper,
        }
    }
}

/// The constants of one contact law and what follows from them.
///
/// `plastic_limit = f64::INFINITY` is the exact elastic Hertz law: the yield approach is then
/// infinite, no branch of [`normal`] past `δ_pl` is ever taken and no pair needs plastic memory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactLaw {
    /// Element radius `r` (m).
    pub radius: f64,
    /// Hertz constant `C` (N/m^{3/2}).
    pub hertz: f64,
    /// Plasticity limit `P_pl` (Pa), possibly infinite.
    pub plastic_limit: f64,
    /// Tangential spring stiffness `C_s` (N/m).
    pub shear_stiffness: f64,
    /// Coulomb friction coefficient `C_k` between elements.
    pub friction: f64,
    /// Coulomb friction coefficient against walls and piston.
    pub wall_friction: f64,
    /// Whether a pair remembers its plastic flat across separation (eq. 6).
    pub memory: bool,
}

impl ContactLaw {
    /// Slope `2π r P_pl` (N/m) of the plastic branch (eq. 3, note A); infinite when elastic.
    pub fn plastic_slope(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.radius * self.plastic_limit
    }

    /// Yield approach `δ_pl = (2π r P_pl / C)²` (m), where the plastic branch begins.
    pub fn yield_approach(&self) -> f64 {
        (self.plastic_slope() / self.hertz).powi(2)
    }

    /// Yield force `F_pl = C·δ_pl^{3/2} = (2π r P_pl)³/C²` (N), docs/model.md §8.
    pub fn yield_force(&self) -> f64 {
        self.plastic_slope().powi(3) / (self.hertz * self.hertz)
    }

    /// True when the law can yield, i.e. `P_pl` is finite.
    pub fn is_plastic(&self) -> bool {
        self.plastic_limit.is_finite()
    }

    /// True when pairs carry a tangential spring (both a stiffness and a friction coefficient).
    pub fn has_friction(&self) -> bool {
        self.friction > 0.0 && self.shear_stiffness > 0.0
    }

    /// True when element–wall contacts carry a tangential spring.
    pub fn has_wall_friction(&self) -> bool {
        self.wall_friction > 0.0 && self.shear_stiffness > 0.0
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The paper's constants (E = 2e10 Pa printed) with a given plasticity limit.
    pub fn paper_law(plastic_limit: f64) -> ContactLaw {
        ContactLaw {
            radius: 0.01,
            hertz: HertzConstant::Paper.value(2.0e10, 0.29, 0.01),
            plastic_limit,
            shear_stiffness: 2.7e6,
            friction: 0.1,
            wall_friction: 0.0,
            memory: true,
        }
    }

    #[test]
    fn paper_hertz_constant_matches_model_scale() {
        // docs/model.md §8: C ≈ 1.029e9 N/m^{3/2} with the printed constants.
        let c = HertzConstant::Paper.value(2.0e10, 0.29, 0.01);
        assert!((c / 1.029e9 - 1.0).abs() < 1e-3, "C = {c}");
        let textbook = HertzConstant::Textbook.value(2.0e10, 0.29, 0.01);
        assert!((textbook / c - 2.0 * 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn yield_force_is_hertz_at_yield_approach() {
        let law = paper_law(1e9);
        let via_hertz = law.hertz * law.yield_approach().powf(1.5);
        assert!((law.yield_force() / via_hertz - 1.0).abs() < 1e-12);
        // docs/model.md §8: about 2.3e5 N at P_pl = 1e9 with E = 2e10.
        assert!((law.yield_force() / 2.3e5 - 1.0).abs() < 0.02);
    }

    #[test]
    fn elastic_law_never_yields() {
        let law = paper_law(f64::INFINITY);
        assert!(!law.is_plastic());
        assert_eq!(law.yield_approach(), f64::INFINITY);
    }
}
