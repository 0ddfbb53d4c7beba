//! Thornton & Ning (1998), `contact.law = "thornton_ning"`: Hertz's elastic law up to a limiting
//! contact pressure, elastic–perfectly-plastic past it (docs/model.md §10). The plasticity model
//! most DEM codes ship (LIGGGHTS `model thornton_ning`, Yade, MercuryDPM).
//!
//! In the full overlap `x = 2δ`, with `E* = E/(2(1 − ν²))` and `R* = r/2` for two equal spheres,
//! `C* = (4/3)·E*·√R*` and the yield stress `p_y` (`contact.thornton_ning.yield_stress`):
//!
//! * yield overlap `x_y = R*·(π p_y/(2E*))²` and yield force `F_y = C*·x_y^{3/2}`;
//! * virgin loading: `F = C*·x^{3/2}` below `x_y`, `F = F_y + π p_y R*·(x − x_y)` past it (the
//!   slope is Hertz's tangent at `x_y`, so the force is smooth there);
//! * unloading and reloading below the largest overlap `x_m`, where the force was `F_m`:
//!   * `unloading = "thornton_ning"` (the 1998 paper): Hertz's law with the plastic radius
//!     `R_p = (4E*/(3F_m))·((2F_m + F_y)/(2π p_y))^{3/2}`, `F = (4/3)E*√R_p·(x − x_p)^{3/2}`,
//!     `x_p = x_m − (3F_m/(4E*√R_p))^{2/3}`;
//!   * `unloading = "liggghts"` (what LIGGGHTS 3.8 computes without adhesion, read in its
//!     source, `bench/peers/NOTES.md`): the tangent of the original Hertz curve,
//!     `F = F_m − C*·(x_m^{3/2} − x^{3/2})`, `x_p = (x_m^{3/2} − F_m/C*)^{2/3}`;
//! * no force at or below the residual overlap `x_p`; the history is forgotten once the
//!   elements are apart.
//!
//! The plastic work `D(x_m)` booked to `E_pl` is the loading work `W(x_m) = ∫F dx` minus what
//! unloading from `x_m` returns, `U(x_m) = ∫_{x_p}^{x_m} F dx`; a pair on its unloading curve
//! stores `∫_{x_p}^{x} F dx`. A head-on collision at speed V therefore leaves with
//! `e² = U(x_m)/W(x_m)` at `W(x_m) = ½m*V²`, which the tests check; above the yield speed `e`
//! falls as `V^{−1/4}`. Walls and piston stay elastic (Hertz's mirror law, §5).

use serde::{Deserialize, Serialize};

use super::hertz::{effective_modulus, Hertz};
use crate::contact::law::{
    Account, Branch, ElasticImpact, Equivalent, Normal, NormalLaw, NormalState, Recall,
};

/// `[contact.thornton_ning]`: the law's keys.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Keys {
    /// Yield stress `p_y` (Pa): the contact pressure at which the contact yields.
    pub yield_stress: f64,
    /// Which unloading curve: `"thornton_ning"` (the 1998 paper) or `"liggghts"`.
    pub unloading: Unloading,
}

impl Default for Keys {
    fn default() -> Self {
        Keys {
            yield_stress: 1.0e9,
            unloading: Unloading::ThorntonNing,
        }
    }
}

impl super::Keys for Keys {
    type Law = ThorntonNing;

    fn check(&self) -> Result<(), (&'static str, String)> {
        super::require(
            "contact.thornton_ning.yield_stress",
            self.yield_stress > 0.0 && self.yield_stress.is_finite(),
            "a finite pressure > 0 Pa",
            self.yield_stress,
        )
    }

    fn law(&self, elements: &super::Elements) -> ThorntonNing {
        ThorntonNing::new(
            elements.youngs_modulus,
            elements.poisson_ratio,
            elements.radius,
            self.yield_stress,
            self.unloading,
        )
    }
}

/// Which unloading curve (`contact.thornton_ning.unloading`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Unloading {
    /// Hertz's law with the plastic radius `R_p` (Thornton & Ning 1998).
    #[default]
    #[serde(rename = "thornton_ning")]
    ThorntonNing,
    /// The tangent of the original Hertz curve, as LIGGGHTS 3.8 computes it.
    Liggghts,
}

/// The constants of the law, in the full overlap.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThorntonNing {
    /// `E*` (Pa).
    effective_modulus: f64,
    /// `R*` (m).
    effective_radius: f64,
    /// Hertz's law of the elastic range, `C* = (4/3)E*√R*`.
    elastic: Hertz,
    /// `C*` (N/m^{3/2}).
    hertz: f64,
    /// `p_y` (Pa).
    yield_stress: f64,
    /// `x_y` (m).
    yield_overlap: f64,
    /// `F_y` (N).
    yield_force: f64,
    /// `π p_y R*` (N/m).
    plastic_slope: f64,
    unloading: Unloading,
}

/// The unloading curve from a largest overlap `x_m`.
#[derive(Clone, Copy, Debug)]
struct Curve {
    max_overlap: f64,
    max_force: f64,
    residual_overlap: f64,
    /// `(4/3)E*√R_p` of the 1998 curve; `C*` of the elastic one.
    hertz: f64,
}

impl ThorntonNing {
    /// The law of two equal spheres of radius `radius` (m), Young's modulus and Poisson's ratio
    /// `youngs_modulus` (Pa), `poisson_ratio`, yielding at contact pressure `yield_stress` (Pa).
    pub fn new(
        youngs_modulus: f64,
        poisson_ratio: f64,
        radius: f64,
        yield_stress: f64,
        unloading: Unloading,
    ) -> Self {
        ThorntonNing::of_contact(
            effective_modulus(youngs_modulus, poisson_ratio),
            0.5 * radius,
            yield_stress,
            unloading,
        )
    }

    /// The law of a contact of effective modulus `E*` (Pa) and effective radius `R*` (m).
    fn of_contact(
        effective_modulus: f64,
        effective_radius: f64,
        yield_stress: f64,
        unloading: Unloading,
    ) -> Self {
        let elastic = Hertz::of_contact(effective_modulus, effective_radius);
        let hertz = elastic.constant;
        let ratio = std::f64::consts::PI * yield_stress / (2.0 * effective_modulus);
        let yield_overlap = effective_radius * ratio * ratio;
        ThorntonNing {
            elastic,
            effective_modulus,
            effective_radius,
            hertz,
            yield_stress,
            yield_overlap,
            yield_force: hertz * yield_overlap.powf(1.5),
            plastic_slope: std::f64::consts::PI * yield_stress * effective_radius,
            unloading,
        }
    }

    /// The force (N) of virgin loading to the full overlap `x` (m).
    pub fn loading_force(&self, overlap: f64) -> f64 {
        if overlap <= 0.0 {
            0.0
        } else if overlap < self.yield_overlap {
            self.hertz * overlap * overlap.sqrt()
        } else {
            self.yield_force + self.plastic_slope * (overlap - self.yield_overlap)
        }
    }

    /// The work (J) of virgin loading to `x`, `∫_0^x F dx`.
    pub fn loading_work(&self, overlap: f64) -> f64 {
        let x = overlap.max(0.0);
        if x < self.yield_overlap {
            0.4 * self.hertz * x * x * x.sqrt()
        } else {
            let beyond = x - self.yield_overlap;
            0.4 * self.yield_force * self.yield_overlap
                + self.yield_force * beyond
                + 0.5 * self.plastic_slope * beyond * beyond
        }
    }

    /// The unloading curve from the largest overlap `x_m`.
    fn curve(&self, max_overlap: f64) -> Curve {
        let max_force = self.loading_force(max_overlap);
        if max_overlap <= self.yield_overlap {
            return Curve {
                max_overlap,
                max_force,
                residual_overlap: 0.0,
                hertz: self.hertz,
            };
        }
        match self.unloading {
            Unloading::ThorntonNing => {
                let contact = (2.0 * max_force + self.yield_force)
                    / (2.0 * std::f64::consts::PI * self.yield_stress);
                let plastic_radius =
                    4.0 * self.effective_modulus / (3.0 * max_force) * contact.powf(1.5);
                let hertz = 4.0 / 3.0 * self.effective_modulus * plastic_radius.sqrt();
                Curve {
                    max_overlap,
                    max_force,
                    residual_overlap: max_overlap - (max_force / hertz).powf(2.0 / 3.0),
                    hertz,
                }
            }
            Unloading::Liggghts => {
                let level = max_overlap.powf(1.5) - max_force / self.hertz;
                Curve {
                    max_overlap,
                    max_force,
                    residual_overlap: level.max(0.0).powf(2.0 / 3.0),
                    hertz: self.hertz,
                }
            }
        }
    }

    /// The force (N) on `curve` at `x` (between `x_p` and `x_m`).
    fn unloading_force(&self, curve: &Curve, overlap: f64) -> f64 {
        match self.unloading {
            _ if overlap <= curve.residual_overlap => 0.0,
            Unloading::Liggghts if curve.max_overlap > self.yield_overlap => (curve.max_force
                - self.hertz * (curve.max_overlap.powf(1.5) - overlap.powf(1.5)))
            .max(0.0),
            _ => {
                let elastic = overlap - curve.residual_overlap;
                curve.hertz * elastic * elastic.sqrt()
            }
        }
    }

    /// The energy (J) unloading along `curve` returns from `x` down to `x_p`.
    fn unloading_energy(&self, curve: &Curve, overlap: f64) -> f64 {
        if overlap <= curve.residual_overlap {
            return 0.0;
        }
        match self.unloading {
            Unloading::Liggghts if curve.max_overlap > self.yield_overlap => {
                let (x, p) = (overlap, curve.residual_overlap);
                (curve.max_force - self.hertz * curve.max_overlap.powf(1.5)) * (x - p)
                    + 0.4 * self.hertz * (x.powf(2.5) - p.powf(2.5))
            }
            _ => {
                let elastic = overlap - curve.residual_overlap;
                0.4 * curve.hertz * elastic * elastic * elastic.sqrt()
            }
        }
    }

    /// The plastic work (J) of loading to `x_m`: `W(x_m) − U(x_m)`, 0 below yield.
    pub fn plastic_work(&self, max_overlap: f64) -> f64 {
        self.plastic_work_on(&self.curve(max_overlap))
    }

    /// [`ThorntonNing::plastic_work`] of the unloading curve `curve`, already found.
    fn plastic_work_on(&self, curve: &Curve) -> f64 {
        if curve.max_overlap <= self.yield_overlap {
            return 0.0;
        }
        self.loading_work(curve.max_overlap) - self.unloading_energy(curve, curve.max_overlap)
    }
}

impl NormalLaw for ThorntonNing {
    const NAME: &'static str = "thornton_ning";
    type History = NormalState;
    const RECALL: Recall = Recall::UntilApart;
    const YIELDS: bool = true;
    const ACCOUNT: Option<Account> = Some(Account::Plastic);

    fn between(&self, equivalent: Equivalent) -> Self {
        ThorntonNing::of_contact(
            self.effective_modulus,
            0.5 * equivalent.radius,
            self.yield_stress,
            self.unloading,
        )
    }

    fn normal(&self, approach: f64, _: f64, _: Option<f64>, history: &mut NormalState) -> Normal {
        let overlap = 2.0 * approach;
        let max_overlap = 2.0 * history.max_approach;
        if overlap > max_overlap {
            let curve = self.curve(overlap);
            let dissipation = self.plastic_work_on(&curve) - self.plastic_work(max_overlap);
            *history = NormalState {
                max_approach: approach,
                residual_approach: 0.5 * curve.residual_overlap,
            };
            return Normal {
                force: curve.max_force,
                branch: if overlap < self.yield_overlap {
                    Branch::Elastic
                } else {
                    Branch::Plastic
                },
                dissipation,
            };
        }
        if approach <= history.residual_approach {
            return Normal::APART;
        }
        let curve = self.curve(max_overlap);
        let force = self.unloading_force(&curve, overlap);
        Normal {
            force,
            branch: if force > 0.0 {
                Branch::Reloading
            } else {
                Branch::Apart
            },
            dissipation: 0.0,
        }
    }

    fn stored_energy(&self, approach: f64, history: &NormalState) -> f64 {
        let overlap = 2.0 * approach;
        let max_overlap = (2.0 * history.max_approach).max(overlap);
        self.unloading_energy(&self.curve(max_overlap), overlap)
    }

    fn wall_force(&self, wall_approach: f64) -> f64 {
        // The mirror law: the element against its image, elastic.
        self.elastic.wall_force(wall_approach)
    }

    fn wall_energy(&self, wall_approach: f64) -> f64 {
        self.elastic.wall_energy(wall_approach)
    }

    fn stiffness(&self, force: f64) -> f64 {
        // dF/dδ = 2 dF/dx. Hertz's tangent at this force; unloading from a plastic peak of this
        // force is stiffer: (3/2)·F_m/(x_m − x_p) on the 1998 curve, (3/2)C*√x_m on LIGGGHTS's.
        let hertz_tangent = self.elastic.stiffness(force);
        if force <= self.yield_force {
            return hertz_tangent;
        }
        let max_overlap = self.yield_overlap + (force - self.yield_force) / self.plastic_slope;
        let curve = self.curve(max_overlap);
        let unloading = match self.unloading {
            Unloading::ThorntonNing => 1.5 * force / (max_overlap - curve.residual_overlap),
            Unloading::Liggghts => 1.5 * self.hertz * max_overlap.sqrt(),
        };
        hertz_tangent.max(2.0 * unloading)
    }

    fn yield_force(&self) -> f64 {
        self.yield_force
    }

    fn elastic_impact(&self, mass: f64, normal_speed: f64) -> ElasticImpact {
        self.elastic.impact(mass, normal_speed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn steel(unloading: Unloading) -> ThorntonNing {
        ThorntonNing::new(2.0e11, 0.29, 0.01, 1.0e9, unloading)
    }

    #[test]
    fn yield_point_of_the_peers_notes() {
        // bench/peers/NOTES.md: x_y = 1.03492e-6 m, F_y = 10.8376 N for steel at p_y = 1e9 Pa.
        let law = steel(Unloading::ThorntonNing);
        assert!((law.yield_overlap / 1.03492e-6 - 1.0).abs() < 1e-5);
        assert!((law.yield_force / 10.8376 - 1.0).abs() < 1e-5);
    }

    #[test]
    fn the_force_is_continuous_and_smooth_at_yield_and_continuous_at_the_peak() {
        for unloading in [Unloading::ThorntonNing, Unloading::Liggghts] {
            let law = steel(unloading);
            let y = law.yield_overlap;
            let (below, above) = (
                law.loading_force(y * (1.0 - 1e-9)),
                law.loading_force(y * (1.0 + 1e-9)),
            );
            assert!((below / above - 1.0).abs() < 1e-8);
            let h = 1e-6 * y;
            let left = (law.loading_force(y - h) - law.loading_force(y - 2.0 * h)) / h;
            let right = (law.loading_force(y + 2.0 * h) - law.loading_force(y + h)) / h;
            assert!((left / right - 1.0).abs() < 1e-4, "{left} vs {right}");
            let peak = 7.0 * y;
            let curve = law.curve(peak);
            let just_below = law.unloading_force(&curve, peak * (1.0 - 1e-12));
            assert!((just_below / law.loading_force(peak) - 1.0).abs() < 1e-9);
            assert_eq!(law.unloading_force(&curve, curve.residual_overlap), 0.0);
            assert!(curve.residual_overlap > 0.0 && curve.residual_overlap < peak);
        }
    }

    #[test]
    fn the_plastic_radius_is_the_hertz_radius_at_yield() {
        let law = steel(Unloading::ThorntonNing);
        let curve = law.curve(law.yield_overlap * (1.0 + 1e-9));
        assert!((curve.hertz / law.hertz - 1.0).abs() < 1e-8);
        assert!(curve.residual_overlap < 1e-8 * law.yield_overlap);
    }

    #[test]
    fn the_stored_energy_is_the_work_of_the_unloading_force() {
        for unloading in [Unloading::ThorntonNing, Unloading::Liggghts] {
            let law = steel(unloading);
            let history = NormalState {
                max_approach: 0.5 * 5.0 * law.yield_overlap,
                residual_approach: 0.5 * law.curve(5.0 * law.yield_overlap).residual_overlap,
            };
            let approach = 0.5 * (history.max_approach + history.residual_approach);
            let h = 1e-6 * approach;
            let slope = (law.stored_energy(approach + h, &history)
                - law.stored_energy(approach - h, &history))
                / (2.0 * h);
            let mut probe = history;
            let force = law.normal(approach, 0.0, None, &mut probe).force;
            assert!((slope / (2.0 * force) - 1.0).abs() < 1e-6, "{unloading:?}");
        }
    }

    #[test]
    fn loading_work_is_the_integral_of_the_loading_force() {
        let law = steel(Unloading::ThorntonNing);
        let top = 6.0 * law.yield_overlap;
        let n = 200_000;
        let h = top / n as f64;
        let inner: f64 = (1..n).map(|k| law.loading_force(k as f64 * h)).sum();
        let trapezoid = h * (inner + 0.5 * law.loading_force(top));
        assert!((law.loading_work(top) / trapezoid - 1.0).abs() < 1e-8);
        assert!(law.plastic_work(top) > 0.0);
        assert_eq!(law.plastic_work(0.5 * law.yield_overlap), 0.0);
    }
}
