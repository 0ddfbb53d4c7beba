//! One recorded row of a run: the time, the strain and pressures of eq. (10), the ledger and
//! the contacts, the micromechanics; `timeseries.csv` has one per recording interval
//! ([`crate::output::record`], which names the columns).

use serde::ser::{Serialize, SerializeStruct, Serializer};

use crate::engine::ledger::{columns, Extra, Ledger};
use crate::engine::micro::Micromechanics;

/// One row of the time series.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// Time (s).
    pub t: f64,
    /// Strain ε.
    pub strain: f64,
    /// Pressure of the elements on the piston (Pa).
    pub pressure: f64,
    /// Pressure of the drive (Pa).
    pub applied_pressure: f64,
    /// Pressure of the elements on the piston averaged over `run.pressure_window` (Pa).
    pub pressure_avg: f64,
    /// Strain averaged over the same window.
    pub strain_avg: f64,
    /// Height of the piston's face (m).
    pub piston_y: f64,
    /// Piston velocity (m/s).
    pub piston_velocity: f64,
    /// The ledger (J).
    pub ledger: Ledger,
    /// Relative imbalance.
    pub energy_error: f64,
    /// Touching pairs.
    pub contacts: usize,
    /// Pairs on the plastic branch.
    pub plastic_contacts: usize,
    /// Largest δ/r so far.
    pub max_approach_over_r: f64,
    /// Coordination, Love–Weber stress and fabric ([`crate::engine::micro`]).
    pub micro: Micromechanics,
}

/// The columns before the ledger's.
pub const FIRST: [&str; 8] = [
    "t",
    "strain",
    "pressure",
    "applied_pressure",
    "pressure_avg",
    "strain_avg",
    "piston_y",
    "piston_velocity",
];

/// The columns after the ledger's.
pub const LAST: [&str; 4] = [
    "energy_error",
    "contacts",
    "plastic_contacts",
    "max_approach_over_r",
];

/// The micromechanics' columns, after [`LAST`].
pub const MICRO: [&str; 8] = [
    "coordination",
    "rattlers",
    "stress_xx",
    "stress_yy",
    "stress_xy",
    "fabric_xx",
    "fabric_yy",
    "fabric_xy",
];

/// The columns that count pairs or elements, written as whole numbers.
pub const COUNTS: [&str; 3] = ["contacts", "plastic_contacts", "rattlers"];

impl Row {
    /// The row as `timeseries.csv` has it: each column's name and value, in the file's order
    /// ([`FIRST`], the ledger's columns, [`LAST`], [`MICRO`]); the [`COUNTS`] are whole
    /// numbers.
    pub fn columns(&self) -> Vec<(&'static str, f64)> {
        let ledger = columns(Extra::of(&self.ledger));
        let first = [
            self.t,
            self.strain,
            self.pressure,
            self.applied_pressure,
            self.pressure_avg,
            self.strain_avg,
            self.piston_y,
            self.piston_velocity,
        ];
        let last = [
            self.energy_error,
            self.contacts as f64,
            self.plastic_contacts as f64,
            self.max_approach_over_r,
        ];
        let m = &self.micro;
        let micro = [
            m.coordination,
            m.rattlers as f64,
            m.stress[0],
            m.stress[1],
            m.stress[2],
            m.fabric[0],
            m.fabric[1],
            m.fabric[2],
        ];
        FIRST
            .into_iter()
            .zip(first)
            .chain(ledger.iter().map(|c| (c.name, (c.value)(&self.ledger))))
            .chain(LAST.into_iter().zip(last))
            .chain(MICRO.into_iter().zip(micro))
            .collect()
    }
}

impl Serialize for Row {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let columns = self.columns();
        let mut row = serializer.serialize_struct("Row", columns.len())?;
        for (name, value) in columns {
            if COUNTS.contains(&name) {
                row.serialize_field(name, &(value as u64))?;
            } else {
                row.serialize_field(name, &value)?;
            }
        }
        row.end()
    }
}
