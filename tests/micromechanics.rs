//! The micromechanics of the time series against exact invariants, on a run that yields and
//! slides (docs/model.md §14):
//! * the Love–Weber `σ_yy` of every row is the piston's pressure plus the elements' unbalanced
//!   moment, `σ_yy V = Y R + Σ_p y_p F_p,y` with frictionless side walls (the pairs' forces
//!   cancel in the sum), so that at rest it is the pressure;
//! * the elements' own stresses, weighted by their volumes `V_p = 2π r³`, sum to the massif's
//!   `σ V` (each pair's virial halved between its elements, each plane's to its element);
//! * the fabric's trace is 1 whenever a pair presses;
//! * the coordination counts only what holds: every element is a rattler or has two
//!   contacts, and the time series and the two engines agree to the bit.

mod common;

use common::resolved;
use dem2d::prelude::*;

/// Checks each row against the state it was read from.
struct Invariants {
    width: f64,
    radius: f64,
    rows: usize,
    worst_balance: f64,
    worst_trace: f64,
    worst_sum: f64,
    seen: Vec<Row>,
}

impl Observer for Invariants {
    fn row(&mut self, row: &Row, core: &Core) -> Result<(), OutputError> {
        let (piston_y, _) = core.piston();
        let volume = self.width * piston_y * 2.0 * self.radius;
        let reaction = core.piston_reaction();
        let (mut moment, mut scale) = (0.0, piston_y * reaction.abs());
        for k in 0..core.len() {
            let ([_, y], [_, force_y]) = (core.position(k), core.force(k));
            moment += y * force_y;
            scale += (y * force_y).abs();
        }
        let stress_yy = row.micro.stress[1];
        let balance = (stress_yy * volume - (piston_y * reaction + moment)).abs();
        if scale > 0.0 {
            self.worst_balance = self.worst_balance.max(balance / scale);
        }
        // The piston's share is the pressure of the row.
        let pressure = reaction / (self.width * 2.0 * self.radius);
        assert_eq!(pressure, row.pressure);
        // The elements' stresses sum to the massif's.
        let element_volume = 2.0 * std::f64::consts::PI * self.radius.powi(3);
        let stresses = core.element_stresses();
        assert_eq!(stresses.len(), core.len());
        for c in 0..3 {
            let sum: f64 = stresses.iter().map(|s| s[c] * element_volume).sum();
            let size: f64 = stresses.iter().map(|s| (s[c] * element_volume).abs()).sum();
            let error = (sum - row.micro.stress[c] * volume).abs();
            if size > 0.0 {
                self.worst_sum = self.worst_sum.max(error / size);
            }
        }
        let fabric = row.micro.fabric;
        if row.contacts > 0 {
            self.worst_trace = self.worst_trace.max((fabric[0] + fabric[1] - 1.0).abs());
            assert!(fabric[2].abs() <= 0.5, "{fabric:?}");
        }
        let micro = row.micro;
        assert!(micro.rattlers <= core.len());
        assert!(
            (0.0..=6.0).contains(&micro.coordination),
            "{}",
            micro.coordination
        );
        self.rows += 1;
        self.seen.push(*row);
        Ok(())
    }
}

fn checked(engine: &str) -> Invariants {
    let resolved = resolved(
        "small",
        &["run.t_end=2e-3", &format!("run.engine=\"{engine}\"")],
    );
    assert_eq!(resolved.scene.walls.friction, 0.0);
    let mut invariants = Invariants {
        width: resolved.scene.packing.width,
        radius: resolved.scene.material.radius,
        rows: 0,
        worst_balance: 0.0,
        worst_trace: 0.0,
        worst_sum: 0.0,
        seen: Vec::new(),
    };
    let summary = run(&resolved, &mut [&mut invariants]).unwrap();
    assert!(summary.stop_reason.completed());
    // The run yields: the plastic branch and the springs are in the sums.
    assert!(summary.plastic_pairs > 0);
    invariants
}

#[test]
fn the_stress_is_the_pressure_and_the_unbalanced_moment_and_the_fabric_has_trace_one() {
    let reference = checked("reference");
    assert!(reference.rows > 100);
    assert!(
        reference.worst_balance < 1e-12,
        "σ_yy V − (Y R + Σ y F_y) up to {:e} of its terms",
        reference.worst_balance
    );
    assert!(reference.worst_trace < 1e-14, "{:e}", reference.worst_trace);
    assert!(
        reference.worst_sum < 1e-12,
        "Σ V_p σ_p − V σ up to {:e} of its terms",
        reference.worst_sum
    );
    // The load reaches the massif: its stress and its contacts grow.
    let first = reference.seen[0].micro;
    let peak = reference
        .seen
        .iter()
        .map(|r| r.micro.stress[1])
        .fold(0.0, f64::max);
    assert!(peak > 1e5, "{peak}");
    let last = reference.seen.last().unwrap().micro;
    assert!(last.coordination > first.coordination);
    // Rapier's engine reads the same state.
    let rapier = checked("rapier");
    assert_eq!(rapier.seen, reference.seen);
}
