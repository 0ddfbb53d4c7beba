//! A piston experiment built and run from code: the scene is made in memory (no file), the run
//! writes nothing (no observers), and the figures come back in its summary.
//!
//! ```sh
//! cargo run --release --example run_from_code
//! ```

use dem2d::engine::EngineKind;
use dem2d::run::run;
use dem2d::scene::{Resolved, Scene};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // The paper's constants but for steel's modulus, 500 elements in a box 0.4 m wide, and the
    // paper's load per width (2e5 N over 2 m): the `small` experiment, written in code.
    let mut scene = Scene::default();
    scene.material.youngs_modulus = 2.0e11;
    scene.contact.p_pl = 1.0e9;
    scene.piston.f0 = 4.0e4;
    scene.packing.count = 500;
    scene.packing.width = 0.4;
    scene.run.engine = EngineKind::Reference;

    let resolved = Resolved::in_memory(&scene)?;
    let summary = run(&resolved, &mut [])?;
    println!(
        "{} elements, {} steps of {:.3e} s on the {} engine: {}",
        summary.elements, summary.steps, summary.dt, summary.engine, summary.stop_reason
    );
    println!(
        "peak pressure {:.4e} Pa at strain {:.5}",
        summary.figures.peak_pressure, summary.figures.strain_at_peak
    );
    println!(
        "E_pl {:.4e} J of W_ext {:.4e} J ({:.1} % of the loaded pairs yielded)",
        summary.ledger.plastic,
        summary.ledger.external_work,
        100.0 * summary.plastic_pair_fraction
    );
    Ok(())
}
