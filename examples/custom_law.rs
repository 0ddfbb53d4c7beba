//! A contact law defined outside the crate and run on the piston experiment: a linear elastic
//! spring (Hooke's law, `F = k·x` in the full overlap `x = 2δ`), which no scene key names.
//! docs/design.md §10 ("Adding a law") walks through it; a law of the crate's own adds a
//! `[contact.NAME]` table and one line in `src/contact/laws/mod.rs`.
//!
//! ```sh
//! cargo run --release --example custom_law
//! ```

use dem2d::contact::law::Branch;
use dem2d::contact::law::{ElasticImpact, Equivalent, Normal, NormalLaw, Nothing, Recall};
use dem2d::engine::Law;
use dem2d::run::run;
use dem2d::scene::{Resolved, Scene};

/// A linear spring of stiffness `k` (N/m) against the full overlap.
#[derive(Clone, Copy, Debug)]
struct Hooke {
    stiffness: f64,
}

impl NormalLaw for Hooke {
    const NAME: &'static str = "hooke";
    /// Elastic: a pair remembers nothing.
    type History = Nothing;
    const RECALL: Recall = Recall::Nothing;
    /// The force is a function of the approach alone: frictionless scenes may take the packed
    /// pass, and this law says so itself.
    const PACKED: bool = true;

    /// A spring of the scene's stiffness, whatever the elements' size.
    fn between(&self, _: Equivalent) -> Self {
        *self
    }

    fn normal(&self, approach: f64, _rate: f64, _dt: Option<f64>, _: &mut Nothing) -> Normal {
        let force = self.packed_force(approach);
        Normal {
            force,
            branch: if force > 0.0 {
                Branch::Elastic
            } else {
                Branch::Apart
            },
            dissipation: 0.0,
        }
    }

    fn packed_force(&self, approach: f64) -> f64 {
        // +0 when apart, without a branch.
        2.0 * self.stiffness * approach.max(0.0)
    }

    fn stored_energy(&self, approach: f64, _: &Nothing) -> f64 {
        // ∫F dx = ½k x².
        let overlap = 2.0 * approach.max(0.0);
        0.5 * self.stiffness * overlap * overlap
    }

    fn wall_force(&self, wall_approach: f64) -> f64 {
        self.packed_force(wall_approach)
    }

    fn wall_energy(&self, wall_approach: f64) -> f64 {
        // ∫2kδ_w dδ_w: the element alone moves.
        let depth = wall_approach.max(0.0);
        self.stiffness * depth * depth
    }

    fn stiffness(&self, _force: f64) -> f64 {
        // dF/dδ.
        2.0 * self.stiffness
    }

    fn elastic_impact(&self, mass: f64, normal_speed: f64) -> ElasticImpact {
        let omega = (self.stiffness / (0.5 * mass)).sqrt();
        ElasticImpact {
            max_approach: 0.5 * normal_speed / omega,
            contact_time: std::f64::consts::PI / omega,
            peak_force: self.stiffness * normal_speed / omega,
        }
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (scene, _) = Scene::load("small", &[])?;
    let springs = scene.tangential();
    let law = Law::new(Hooke { stiffness: 5.0e7 }, scene.material.radius, springs);
    let resolved = Resolved::with_law(&scene, law)?;
    let summary = run(&resolved, &mut [])?;
    println!(
        "{} law: {} steps of {:.3e} s ({}), peak pressure {:.4e} Pa at strain {:.5}",
        resolved.law().name(),
        summary.steps,
        summary.dt,
        summary.stop_reason,
        summary.figures.peak_pressure,
        summary.figures.strain_at_peak
    );
    println!(
        "E_pl {:.3e} J (an elastic law dissipates nothing plastically), E_d {:.4e} J of W_ext \
         {:.4e} J, largest energy error {:.2e}",
        summary.ledger.plastic,
        summary.ledger.friction,
        summary.ledger.external_work,
        summary.max_energy_error
    );
    Ok(())
}
