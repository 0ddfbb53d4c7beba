//! Per-element and per-contact dumps for pandas (`record.dump_interval`): two CSV files per
//! frame in `dumps/`, on the frames' cadence ([`super::snapshots`]), and `dumps/index.csv`
//! (`frame, t, elements, contacts`: each frame's time and files), so that
//! `pandas.read_csv("dumps/elements_00003.csv")` is one call.
//!
//! * `elements_NNNNN.csv`: `id, x, y, radius, vx, vy, angle, spin, fx, fy, torque, stress_xx,
//!   stress_yy, stress_xy` (m, m/s, rad, rad/s, N, N·m, Pa; the force and torque the last force
//!   pass gave, and the element's own Love–Weber stress, docs/model.md §14: weighted by
//!   `V_p = 2π r³` the elements' stresses sum to the row's `σ V`);
//! * `contacts_NNNNN.csv`: the pressing pairs, `i, j, normal_force, shear_force, approach,
//!   max_approach, residual_approach, branch` (N, m; δ, δ_m, δ_k of eqs. 1–6, and the branch
//!   by name: apart, reloading, elastic, plastic).
//!
//! CSV, not Parquet: pandas reads it in one call, and the columnar crates (`arrow`,
//! `parquet`) would add more to the build than the rest of the program. Numbers are written
//! in their shortest form that reads back to the bit.

use std::fmt::Write as _;
use std::path::Path;

use super::pair_history::branch_name;
use super::snapshots::{file_name, Snapshot, Snapshots};
use crate::engine::Core;
use crate::run::OutputError;

/// The CSV format of the frames.
pub struct Csv;

/// The dumps: [`Csv`] under the frames' cadence.
pub type Dumps = Snapshots<Csv>;

impl Snapshot for Csv {
    const PARTS: &'static [&'static str] = &["elements", "contacts"];
    const EXTENSION: &'static str = "csv";

    fn files(&self, core: &Core) -> Vec<Vec<u8>> {
        let mut elements = String::from(
            "id,x,y,radius,vx,vy,angle,spin,fx,fy,torque,stress_xx,stress_yy,stress_xy\n",
        );
        for (k, [s_xx, s_yy, s_xy]) in core.element_stresses().into_iter().enumerate() {
            let radius = core.radius_of(k);
            let ([x, y], [vx, vy], [fx, fy]) = (core.position(k), core.velocity(k), core.force(k));
            let _ = writeln!(
                elements,
                "{k},{x},{y},{radius},{vx},{vy},{},{},{fx},{fy},{},{s_xx},{s_yy},{s_xy}",
                core.angle(k),
                core.spin(k),
                core.torque(k)
            );
        }
        let mut contacts = String::from(
            "i,j,normal_force,shear_force,approach,max_approach,residual_approach,branch\n",
        );
        for pair in core.pairs().iter().filter(|p| p.normal_force > 0.0) {
            let (max_approach, residual_approach) = core.law().loading(&pair.state);
            let _ = writeln!(
                contacts,
                "{},{},{},{},{},{max_approach},{residual_approach},{}",
                pair.i,
                pair.j,
                pair.normal_force,
                pair.state.shear_force,
                pair.approach,
                branch_name(pair.branch)
            );
        }
        vec![elements.into_bytes(), contacts.into_bytes()]
    }

    /// `dumps/index.csv`.
    fn index(&self, run_dir: &Path, times: &[f64]) -> Result<(), OutputError> {
        let mut index = String::from("frame,t,elements,contacts\n");
        for (k, time) in times.iter().enumerate() {
            let _ = writeln!(
                index,
                "{k},{time},{},{}",
                file_name::<Self>("elements", k),
                file_name::<Self>("contacts", k)
            );
        }
        let path = run_dir.join("dumps").join("index.csv");
        if times.is_empty() {
            return Ok(());
        }
        std::fs::write(&path, index).map_err(|e| OutputError::new(&path, e))
    }
}
